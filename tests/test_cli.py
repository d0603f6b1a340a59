"""The case-file command line: a stable interface (issue: core, 'Case files and command line')."""
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
GOLAND = (ROOT / "data" / "cases" / "goland.toml").read_text()


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "wingaero", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_goland_json_keys_and_values():
    res = run("analyze", str(ROOT / "data/cases/goland.toml"), "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert len(out["natural_frequencies_hz"]) >= 5
    assert out["natural_frequencies_hz"] == sorted(out["natural_frequencies_hz"])
    assert out["natural_frequencies_hz"][0] == pytest.approx(48.15 / (2 * 3.141592653589793), rel=1e-3)
    assert out["divergence_speed_m_s"] == pytest.approx(252.28, rel=1e-4)
    # Goland's 136.98 m/s and 70.03 rad/s: the model's exact solution is 2.2e-4 and 1.7e-4 below them
    # (input rounding of the published data); 3e-4 is that measured difference with a margin
    assert out["flutter_speed_m_s"] == pytest.approx(136.98, rel=3e-4)
    assert out["flutter_frequency_hz"] * 2 * 3.141592653589793 == pytest.approx(70.03, rel=3e-4)
    assert out["flutter_mode"] == 2
    # certified: every reported number carries its estimated error, all within the default tolerance
    err = out["discretization_error"]
    assert set(err) >= {"natural_frequencies_hz", "divergence_speed_m_s", "flutter_speed_m_s", "flutter_frequency_hz"}
    assert len(err["natural_frequencies_hz"]) == len(out["natural_frequencies_hz"])
    assert max(err["natural_frequencies_hz"]) <= 1e-6 and err["flutter_speed_m_s"] <= 1e-6
    assert out["discretization"]["converged"] and out["divergence_search_limit_m_s"] == 400.0


def test_fixed_terms_report_their_own_error(tmp_path):
    """Two terms cannot resolve Goland's wing: the estimate says so and a warning is printed."""
    case = tmp_path / "coarse.toml"
    case.write_text(GOLAND.replace("[solution]", "[solution]\nterms = 2"))
    res = run("analyze", str(case), "--json")
    out = json.loads(res.stdout)
    assert out["discretization"]["terms"] == 2 and not out["discretization"]["converged"]
    assert out["discretization_error"]["flutter_speed_m_s"] > 1e-4
    lines = [line for line in res.stderr.strip().splitlines() if "Mach" not in line]  # Goland's divergence: Mach 0.74
    assert "solution.tolerance" in res.stderr and len(lines) == 1


def test_divergence_above_the_search_limit_is_none(tmp_path):
    case = tmp_path / "limit.toml"
    case.write_text(GOLAND.replace("max_speed = 400.0", "max_speed = 200.0"))
    out = json.loads(run("analyze", str(case), "--json").stdout)
    assert out["divergence_speed_m_s"] is None and out["divergence_search_limit_m_s"] == 200.0
    assert out["flutter_speed_m_s"] == pytest.approx(136.95, rel=1e-4)


def test_laminate_case_runs():
    res = run("analyze", str(ROOT / "data/cases/graphite-epoxy-plate.toml"))
    assert res.returncode == 0, res.stderr
    assert "natural frequencies" in res.stdout


def test_vacuum_reports_no_flutter_and_no_divergence(tmp_path):
    case = tmp_path / "vacuum.toml"
    case.write_text(GOLAND.replace("density = 1.225", "density = 0.0"))
    out = json.loads(run("analyze", str(case), "--json").stdout)
    assert out["divergence_speed_m_s"] is None and out["flutter_speed_m_s"] is None
    assert out["flutter_mode"] is None


# the command's side of a bad case (exit 2, one line, nothing on stdout), for one error of each kind:
# a range, an unknown key, a choice, a nested table; tests/test_cases.py checks every key's message
BAD = [
    ("bending_stiffness = 9.77e6", "bending_stiffness = -9.77e6", "section.bending_stiffness"),
    ("[flow]", "[flow]\nmach = 0.5", "flow.mach"),
    ('model = "beam"', 'model = "shell"', "section.model"),
    ("[solution]", '[[configurations]]\nname = "a"\n[[configurations.stores]]\nposition = 2.0\nmass = 1.0\n[solution]',
     "configurations[1].stores[1].position"),
]


@pytest.mark.parametrize("old,new,key", BAD, ids=[b[2] + ":" + b[1].split("\n")[-1][:20] for b in BAD])
def test_bad_case_exits_2_with_one_line_naming_the_key(tmp_path, old, new, key):
    assert old in GOLAND
    case = tmp_path / "bad.toml"
    case.write_text(GOLAND.replace(old, new, 1))
    res = run("analyze", str(case), "--json")
    assert res.returncode == 2
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], res.stderr
    assert "Traceback" not in res.stderr


def test_missing_file_and_bad_toml(tmp_path):
    res = run("analyze", str(tmp_path / "nope.toml"))
    assert res.returncode == 2 and "no such file" in res.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry\nsemispan = ")
    res = run("analyze", str(bad))
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1


def test_missing_section_is_named(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text("[geometry]\nsemispan = 1.0\nchord = 0.2\n")
    res = run("analyze", str(case))
    assert res.returncode == 2 and "section" in res.stderr


PLATE = (ROOT / "data" / "cases" / "graphite-epoxy-plate.toml").read_text()


def test_a_wandering_divergence_root_is_never_printed(tmp_path):
    """Wash-out fibres (-30 deg): the shear model's discrete divergence root moves with the terms
    (6e3 m/s at 4 terms, 7e4 at 24); even with the search limit at 1e5 m/s it is reported as none."""
    case = tmp_path / "washout.toml"
    case.write_text(PLATE.replace("angle = 30.0", "angle = -30.0").replace("max_speed = 1000.0", "max_speed = 100000.0"))
    res = run("analyze", str(case), "--json")
    out = json.loads(res.stdout)
    assert out["divergence_speed_m_s"] is None and out["divergence_dynamic_pressure_pa"] is None
    assert "moves with the discretization" in res.stderr
    assert out["flutter_speed_m_s"] == pytest.approx(195.17, rel=1e-4)


@pytest.mark.parametrize("kind", ["directory", "empty", "not utf-8", "huge", "missing"])
def test_every_path_problem_exits_2_with_one_line(tmp_path, kind):
    path = tmp_path / "case.toml"
    if kind == "directory":
        path.mkdir()
    elif kind == "empty":
        path.write_text("  \n")
    elif kind == "not utf-8":
        path.write_bytes(b"title = \"\xff\xfe\"\n")
    elif kind == "huge":
        path.write_text("# padding\n" * 200_000)
    res = run("analyze", str(path))
    assert res.returncode == 2 and res.stdout == ""
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr
    assert str(path) in res.stderr


def test_configurations_carry_the_top_level_stores_and_report_each():
    """[[configurations]]: the top-level keys are the case's own wing; each configuration adds its stores
    to the top-level ones; mass_ratio is a store's mass over the clean wing's."""
    from wingaero.analysis import analyze
    from wingaero.cases import load_case, parse_case
    import tomllib
    data = tomllib.loads(GOLAND + """
[[stores]]
position = 1.0
mass_ratio = 0.1
cg_offset = 0.1
[[configurations]]
name = "as is"
[[configurations]]
name = "with a pylon store"
  [[configurations.stores]]
  position = 0.6
  mass_ratio = 0.2
""")
    case = parse_case(data)
    wing = load_case(ROOT / "data/cases/goland.toml").wing
    assert case.wing.stores[0].mass == pytest.approx(0.1 * wing.mass, rel=1e-15)
    names = dict(case.configurations)
    assert len(names["with a pylon store"].stores) == 2 and names["as is"].stores == case.wing.stores
    out = analyze(case, frequencies=3).to_json()
    assert set(out["configurations"]) == {"as is", "with a pylon store"}
    assert out["configurations"]["as is"] == {k: v for k, v in out.items() if k not in ("title", "configurations")}
    pylon = out["configurations"]["with a pylon store"]
    assert pylon["natural_frequencies_hz"][0] < out["natural_frequencies_hz"][0]  # more mass, same stiffness
    assert pylon["discretization"]["element_breaks"] == [0.0, 0.6, 1.0]


def test_the_paper_wing_is_an_ordinary_case_file():
    """paper-wing.toml is read by analyze and by wingaero.paper alike: its fields are the PaperCase defaults."""
    from wingaero.paper import CONFIGURATIONS, PaperCase, load_paper_case
    res = run("analyze", "paper-wing", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert list(out["configurations"]) == list(CONFIGURATIONS)
    assert load_paper_case() == PaperCase()
    # each configuration is the wing wingaero.paper builds at phi = 0, and analyze's numbers are its own
    from wingaero.cases import load_case
    for name, wing in load_case("paper-wing").configurations:
        assert wing == PaperCase().wing(0.0, configuration=name)
    from wingaero.convergence import certified_analysis
    r = certified_analysis(PaperCase().wing(0.0, configuration="tip store"), PaperCase().flow, 500.0, ("flutter",))
    # two certified answers (different reported sets refine differently): within twice the tolerance
    assert out["configurations"]["tip store"]["flutter_speed_m_s"] == pytest.approx(r.flutter.speed,
                                                                                      rel=2e-6)


def test_plot_draws_the_vg_diagram_and_the_modes(tmp_path):
    picture = tmp_path / "goland.png"
    res = run("analyze", "goland", "--plot", str(picture))
    assert res.returncode == 0, res.stderr
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 20_000
    bad = run("analyze", "goland", "--plot", str(tmp_path / "goland.txt"))
    assert bad.returncode == 2 and "--plot" in bad.stderr and not (tmp_path / "goland.txt").exists()


def test_figure_datasets_mark_the_certified_flutter_point():
    """The V-g diagram drawn by --plot crosses zero where analyze puts the flutter point (p-k on the same
    matrices: a consistency check of the picture, not an independent solution)."""
    from wingaero.analysis import analyze, figure_datasets
    from wingaero.cases import load_case
    case = load_case("goland")
    res = analyze(case, 3).wing
    vg, shapes = figure_datasets(case, res)
    g = vg.damping.sel(mode=res.flutter.mode)
    v = res.flutter.speed
    assert float(g.sel(speed=slice(None, 0.99 * v)).max()) < 0 < float(g.sel(speed=slice(1.01 * v, None)).min())
    np.testing.assert_allclose(shapes.frequency.values, res.certified.natural_frequencies[:3], rtol=1e-12)


@pytest.mark.parametrize("given, expected", [(None, "1"), ("2", "2")])
def test_command_runs_one_blas_thread_unless_told(given, expected):
    """main sets it, before numpy is first imported (numpy reads it once); importing the module sets nothing."""
    import os
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if given:
        env["OPENBLAS_NUM_THREADS"] = given
    code = ("import os, sys, wingaero.cli; assert 'numpy' not in sys.modules, 'numpy imported with the module'; "
            "before = os.environ.get('OPENBLAS_NUM_THREADS'); wingaero.cli.main(['analyze', '--list']); "
            "print(before, os.environ['OPENBLAS_NUM_THREADS'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.splitlines()[-1] == f"{given} {expected}"


def _cpu_seconds(pid):
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process's CPU time from /proc")
@pytest.mark.parametrize("existing", [False, True])
def test_ctrl_c_during_a_sweep_says_what_was_kept_and_exits_130(tmp_path, existing):
    """SIGINT once the sweep computes (its CPU time past the 2-2.5 s its imports and checks take, measured): status
    130, one line on stderr, no traceback, and the output file as it was (absent, or the previous one intact)."""
    out = tmp_path / "out.nc"
    if existing:
        out.write_bytes(b"the previous sweep")
    # as from a terminal: a test run started in the background (`make test &`) ignores SIGINT, and so would the child
    proc = subprocess.Popen([sys.executable, "-m", "wingaero", "sweep", "goland", "--vary", "flow.density=0.5:1.2:0.001",
                             "-o", str(out), "--jobs", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        while _cpu_seconds(proc.pid) < 4.0:
            assert proc.poll() is None and time.monotonic() < deadline, "the sweep ended or never started computing"
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert stderr == (f"wingaero: interrupted: {out} left as it was\n" if existing else "wingaero: interrupted: nothing written\n")
    assert stdout == ""
    assert (out.read_bytes() == b"the previous sweep") if existing else not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == (["out.nc"] if existing else [])  # no temporary file left
