"""A wheel built from this tree works anywhere: installed into a fresh virtual environment outside
the clone, `selfcause simulate` runs on the shipped ancestor and `selfcause serve` serves the
Explore page (over HTTP, and in Chromium with the ancestor's 12 trajectories).

The environment reuses this interpreter's installed dependencies (numba, dash, ...) through a
``.pth`` line naming their folder, so nothing is downloaded; a ``.pth`` line adds a folder to
``sys.path`` without running that folder's own ``.pth`` files, so the editable install of this
clone (a finder hook in one of them) stays out, and the test proves the clone's selfcause cannot
be imported there before the wheel is installed.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import urllib.request
from pathlib import Path

import pytest
from running_app import ROOT, serving

from .helpers import trajectories, wait_for

pytestmark = [pytest.mark.browser, pytest.mark.slow]

# What a source distribution of the project holds; the wheel is built from a copy of just that.
_NOT_SOURCE = shutil.ignore_patterns(".git", "var", ".venv", "build", "dist", "*.egg-info", "__pycache__",
                                     ".pytest_cache", ".ruff_cache", "*.nbi", "*.nbc")


def _run(args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(args, capture_output=True, text=True, timeout=600, **kwargs)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """{"python", "selfcause", "env", "site", "outside"}: a fresh venv with only the wheel installed."""
    work = tmp_path_factory.mktemp("wheel")
    source = work / "source"
    shutil.copytree(ROOT, source, ignore=_NOT_SOURCE)
    built = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(work / "dist"),
                  str(source)])
    assert built.returncode == 0, built.stderr[-3000:]
    (wheel,) = (work / "dist").glob("selfcause-*.whl")

    venv = work / "venv"
    made = _run([sys.executable, "-m", "venv", str(venv)])
    assert made.returncode == 0, made.stderr
    python = venv / "bin" / "python"
    site = Path(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
                .stdout.strip())
    (site / "_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")

    outside = work / "elsewhere"  # the working directory of every command: not the clone
    outside.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "SELFCAUSE_DATA")}
    env.update(SELFCAUSE_HOME=str(work / "home"), HOME=str(work / "user"), PYTHONUNBUFFERED="1")
    env.pop("XDG_DATA_HOME", None)

    before = _run([str(python), "-c", "import selfcause"], cwd=outside, env=env)
    assert before.returncode != 0, \
        "the clone's selfcause is importable in the fresh environment: the test would prove nothing"
    assert "No module named 'selfcause'" in before.stderr, \
        "the clone's selfcause is importable in the fresh environment: the test would prove nothing"

    pip = _run([str(python), "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", str(wheel)],
               cwd=outside, env=env)
    assert pip.returncode == 0, pip.stderr[-3000:]
    return {"python": python, "selfcause": venv / "bin" / "selfcause", "env": env, "site": site,
            "outside": outside, "work": work}


def test_the_installed_package_lives_in_the_venv_and_carries_app_pages_assets_and_data(installed):
    script = ("import selfcause, selfcause.core.paths as p, importlib.metadata as m; "
              "print(selfcause.__file__); print(p.source_checkout()); print(p.app_dir()); "
              "print(p.shipped_data_dir()); print(m.version('selfcause') == selfcause.__version__)")
    env = {k: v for k, v in installed["env"].items() if k != "SELFCAUSE_HOME"}
    out = _run([str(installed["python"]), "-c", script], cwd=installed["outside"], env=env)
    assert out.returncode == 0, out.stderr
    package_file, checkout, app_dir, data_dir, same_version = out.stdout.split("\n")[:5]
    site = installed["site"]
    assert Path(package_file) == site / "selfcause" / "__init__.py"
    assert checkout == "None"
    assert Path(app_dir) == site / "selfcause" / "web"
    assert {p.name for p in Path(app_dir).iterdir()} - {"__pycache__"} == {"app.py", "pages", "assets"}
    assert (Path(app_dir) / "pages" / "explore.py").is_file()
    assert (Path(app_dir) / "assets" / "style.css").is_file()
    assert Path(data_dir) == site / "selfcause" / "data" / "populations"
    assert (Path(data_dir) / "ancestor.json").is_file()
    assert same_version == "True"
    # Without $SELFCAUSE_HOME, user state goes to the per-user data folder (platformdirs), not site-packages.
    home = _run([str(installed["python"]), "-c", "import selfcause.core.paths as p; print(p.home_dir())"],
                cwd=installed["outside"], env=env)
    assert Path(home.stdout.strip()) == Path(env["HOME"]) / ".local" / "share" / "selfcause"


def test_simulate_runs_on_the_shipped_ancestor(installed):
    ancestor = installed["site"] / "selfcause" / "data" / "populations" / "ancestor.json"
    out = installed["outside"] / "ancestor.csv"
    run = _run([str(installed["selfcause"]), "simulate", "--genome", str(ancestor), "--clock",
                "--interference", "none", "--lam", "0", "--duration", "10", "--out", str(out)],
               cwd=installed["outside"], env=installed["env"])
    assert run.returncode == 0, run.stderr
    lines = out.read_text().splitlines()
    assert lines[0].startswith("light,light_x,light_y,t,x,y,alpha")
    assert len(lines) == 1 + 12 * 1001
    assert "12 lights" in run.stderr
    assert str(out) in run.stderr


def test_serve_shows_the_explore_page_with_the_ancestors_12_trajectories(installed, browser):
    serve = [installed["selfcause"], "serve"]  # a fresh install compiles Numba's kernels once: 180 s
    with serving(serve, installed["work"] / "serve.log", cwd=installed["outside"], env=installed["env"],
                 page="/explore", startup=180) as (url, _app):
        with urllib.request.urlopen(url + "/explore", timeout=10) as response:
            page = response.read().decode()
        assert '<meta property="og:title" content="selfcause: Explore">' in page  # the Explore page's own
        with urllib.request.urlopen(url + "/assets/style.css", timeout=10) as response:
            assert response.status == 200
            assert b".navbar" in response.read()
        browser.driver.get(url + "/explore")
        lines = wait_for(lambda: len(trajectories(browser)) == 12 and trajectories(browser), timeout=60,
                         what="the ancestor's 12 trajectories")
        assert all(line["n"] >= 20 for line in lines)  # thinned for drawing: tens of points, not a stub
    log = (installed["work"] / "serve.log").read_text()
    assert "Traceback" not in log, log[-3000:]
