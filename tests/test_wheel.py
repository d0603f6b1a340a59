"""The package as a user installs it: a wheel, outside the repository, runs the packaged examples."""
import json
from pathlib import Path
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_installed_outside_the_repository_runs_the_examples(tmp_path):
    dist, target, work, source = (tmp_path / n for n in ("dist", "site", "elsewhere", "source"))
    work.mkdir()
    # build from a copy of what the wheel is made of, so that the build leaves nothing in the checkout
    shutil.copytree(ROOT / "wingaero", source / "wingaero", ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(dist), str(source)],
                   check=True, timeout=600)
    wheel = next(dist.glob("wingaero-*.whl"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target),
                    str(wheel)], check=True, timeout=600)
    # the wheel's copy comes first on the path, ahead of the checkout's editable install
    env = {"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"}

    def run(*args):
        return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=work, env=env, timeout=300)

    where = run("-c", "import wingaero; print(wingaero.__file__)")
    assert where.stdout.strip().startswith(str(target)), where.stdout + where.stderr
    listing = run("-m", "wingaero", "analyze", "--list")
    assert listing.returncode == 0 and "goland" in listing.stdout, listing.stderr
    res = run("-m", "wingaero", "analyze", "goland", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["flutter_mode"] == 2
    paper = run("-c", "from wingaero.paper import load_paper_case; print(load_paper_case().semispan)")
    assert paper.returncode == 0 and float(paper.stdout) > 0, paper.stderr
