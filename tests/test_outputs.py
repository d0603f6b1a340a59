"""One rule for every file a command writes: a missing folder is an error naming it (exit 2, one line),
and nothing is created; and the flutter mode in motion (--animate)."""
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(*args):
    return subprocess.run([sys.executable, "-m", "wingaero", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("args, option, name", [
    (["analyze", "goland", "--plot"], "--plot", "x.png"),
    (["analyze", "goland", "--animate"], "--animate", "x.gif"),
    (["sweep", "goland", "--vary", "flow.density=1,1.1", "--jobs", "1", "-o"], "-o", "x.nc"),
    (["tailor", "paper-wing", "--design", "section.plies.0.angle=-90:90", "--jobs", "1", "-o"], "-o", "x.nc"),
    (["envelope", "goland", "--altitude", "0:1000:1000", "--jobs", "1", "-o"], "-o", "x.nc"),
    (["envelope", "goland", "--altitude", "0:1000:1000", "--jobs", "1", "--plot"], "--plot", "x.png")])
def test_a_missing_folder_is_named_exit_2(tmp_path, args, option, name):
    missing = tmp_path / "missing" / "deeper"
    res = run(*args, str(missing / name))
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert option in res.stderr and f"the folder {missing} does not exist" in res.stderr
    assert not (tmp_path / "missing").exists()


def test_a_file_where_the_folder_should_be(tmp_path):
    (tmp_path / "file").write_text("")
    res = run("analyze", "goland", "--plot", str(tmp_path / "file" / "x.png"))
    assert res.returncode == 2 and "is not a folder" in res.stderr


def _gif_frames(data):
    """The image blocks of a GIF (GIF89a: header, logical screen, global colour table, then blocks)."""
    assert data[:6] == b"GIF89a"
    i = 13 + (3 << ((data[10] & 7) + 1) if data[10] & 0x80 else 0)
    frames = []
    while data[i] != 0x3B:  # trailer
        if data[i] == 0x21:  # extension: label, then sub-blocks
            i += 2
            while data[i]:
                i += data[i] + 1
            i += 1
        else:  # 0x2C image descriptor, optional local colour table, LZW minimum code size, sub-blocks
            assert data[i] == 0x2C
            start, flags = i, data[i + 9]
            i += 10 + (3 << ((flags & 7) + 1) if flags & 0x80 else 0) + 1
            while data[i]:
                i += data[i] + 1
            i += 1
            frames.append(data[start:i])
    return frames


def test_animate_writes_a_multi_frame_gif(tmp_path):
    gif = tmp_path / "goland.gif"
    res = run("analyze", "goland", "--animate", str(gif))
    assert res.returncode == 0, res.stderr
    frames = _gif_frames(gif.read_bytes())
    assert len(frames) == 24 and len(set(frames)) > 12  # one cycle in 24 frames, and the wing moves


def test_animate_without_flutter_says_so(tmp_path):
    case = tmp_path / "slow.toml"
    case.write_text((ROOT / "data/cases/goland.toml").read_text().replace("max_speed = 400.0", "max_speed = 100.0"))
    res = run("analyze", str(case), "--animate", str(tmp_path / "x.gif"))
    assert res.returncode == 1 and "no flutter below 100 m/s" in res.stderr and res.stderr.count("\n") == 1
    assert not (tmp_path / "x.gif").exists()
    bad = run("analyze", "goland", "--animate", str(tmp_path / "x.avi"))
    assert bad.returncode == 2 and "--animate" in bad.stderr


def test_the_flutter_shape_is_the_certified_neutral_mode():
    """Goland's flutter mode: the twist of its first-torsion branch leads, with plunge in (nearly) quadrature."""
    from wingaero.analysis import analyze, flutter_shape_dataset
    from wingaero.cases import load_case
    case = load_case("goland")
    ds = flutter_shape_dataset(case, analyze(case).wing)
    assert ds.attrs["flutter_mode_label"] == "1st torsion"
    assert float(ds.theta_real[-1]) == pytest.approx(1.0) and float(ds.theta_imag[-1]) == pytest.approx(0.0, abs=1e-12)
    assert abs(float(ds.h_imag[-1])) > abs(float(ds.h_real[-1]))  # plunge a quarter period from twist, mostly
