"""Citing, licensing and packaging: what a researcher, a packager or a journal checks."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import selfcause
from selfcause import paths

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
CFFCONVERT = shutil.which("cffconvert")


def _validate_cff(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([CFFCONVERT, "--validate", "-i", str(path)], capture_output=True, text=True,
                          timeout=60)


def test_citation_cff_is_valid_and_names_the_paper_it_implements():
    checked = _validate_cff(ROOT / "CITATION.cff")
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "valid" in checked.stdout
    text = (ROOT / "CITATION.cff").read_text()
    assert "type: software" in text
    assert "license: MIT" in text
    assert "doi: 10.3389/fcomp.2022.896465" in text
    assert "Embodiment enables non-predictive ways of coping with self-caused sensory stimuli" in text
    assert "family-names: Garner" in text
    assert "family-names: Egbert" in text


def test_the_citation_check_rejects_a_broken_file(tmp_path):
    broken = tmp_path / "CITATION.cff"
    broken.write_text((ROOT / "CITATION.cff").read_text().replace("cff-version: 1.2.0", "cff-version: 1.2.0\n"
                                                                  "colour: blue"))
    assert _validate_cff(broken).returncode != 0


def test_mit_licence_in_spdx_form_with_its_file():
    project = PYPROJECT["project"]
    assert project["license"] == "MIT"
    assert project["license-files"] == ["LICENSE"]
    licence = (ROOT / "LICENSE").read_text()
    assert licence.startswith("MIT License")
    assert "WITHOUT WARRANTY OF ANY KIND" in licence
    assert "License ::" not in " ".join(project["classifiers"])  # SPDX expressions replace them


def test_one_version_number_defined_once():
    project = PYPROJECT["project"]
    assert "version" not in project
    assert "version" in project["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "selfcause.__version__"}
    assert "\nversion:" not in (ROOT / "CITATION.cff").read_text()
    assert selfcause.__version__.count(".") == 2


def test_project_urls_and_classifiers():
    project = PYPROJECT["project"]
    assert project["urls"]["Paper"] == "https://doi.org/10.3389/fcomp.2022.896465"
    assert "Intended Audience :: Science/Research" in project["classifiers"]
    assert "Programming Language :: Python :: 3.11" in project["classifiers"]


def test_dependencies_declare_what_is_imported():
    names = {d.split(">")[0].split("=")[0].split("[")[0].strip().lower()
             for d in PYPROJECT["project"]["dependencies"]}
    assert {"numpy", "numba", "llvmlite", "pandas", "pyarrow", "dash", "plotly", "diskcache",
            "platformdirs"} <= names
    tests = " ".join(PYPROJECT["project"]["optional-dependencies"]["test"])
    assert "dash[testing]" not in tests
    for needed in ("pytest", "selenium", "percy-python-selenium", "beautifulsoup4", "ruff", "nbclient",
                   "nbformat", "ipykernel", "cffconvert"):
        assert needed in tests, needed


def test_the_wheel_maps_the_top_level_folders_into_the_package():
    tool = PYPROJECT["tool"]["setuptools"]
    assert tool["package-dir"] == {"selfcause": "selfcause", "selfcause.web": ".",
                                   "selfcause.web.pages": "pages", "selfcause.web.assets": "assets",
                                   "selfcause.data": "data"}
    assert tool["include-package-data"] is False  # "." is a package dir: take only what is listed


def test_a_checkout_uses_its_own_folders_and_the_environment_overrides_them(monkeypatch, tmp_path):
    monkeypatch.delenv("SELFCAUSE_DATA", raising=False)
    monkeypatch.delenv("SELFCAUSE_HOME", raising=False)
    assert paths.source_checkout() == ROOT
    assert paths.app_dir() == ROOT
    assert paths.shipped_data_dir() == ROOT / "data" / "populations"
    assert paths.home_dir() == ROOT / "var"
    monkeypatch.setenv("SELFCAUSE_DATA", str(tmp_path / "data"))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))
    assert paths.shipped_data_dir() == tmp_path / "data"
    assert paths.home_dir() == tmp_path / "home"


def test_app_server_is_a_wsgi_app_serving_the_pages(tmp_path):
    """What `gunicorn app:server` loads: built on first access, every page registered."""
    script = ("import app\n"
              "client = app.server.test_client()\n"
              "for path in ('/', '/explore', '/assets/style.css'):\n"
              "    response = client.get(path)\n"
              "    print(path, response.status_code)\n"
              "print(sorted(p['path'] for p in __import__('dash').page_registry.values()))\n")
    env = {**__import__("os").environ, "SELFCAUSE_HOME": str(tmp_path / "home")}
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                            cwd=ROOT, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    lines = result.stdout.splitlines()
    assert lines[:3] == ["/ 200", "/explore 200", "/assets/style.css 200"]
    assert lines[3] == str(sorted(["/", "/evolve", "/explore", "/lesions", "/library", "/paper", "/probes",
                                   "/rainclouds", "/strategies", "/beyond"]))


def test_ci_installs_every_declared_dependency_at_a_tested_version():
    pins = {}
    for line in (ROOT / ".ci" / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            pins[name.lower().replace("_", "-")] = version
    declared = PYPROJECT["project"]["dependencies"] + PYPROJECT["project"]["optional-dependencies"]["test"]
    for requirement in declared:
        name = requirement.split(">")[0].split("=")[0].split("[")[0].strip().lower()
        assert name in pins, f"{name} is declared but .ci/constraints.txt pins no version of it"
    assert "setuptools" not in pins  # [build-system] picks the build backend
    ci = (ROOT / ".ci" / "run").read_text()
    assert "-c .ci/constraints.txt" in ci
    assert "ruff check ." in ci
