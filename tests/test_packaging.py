"""Citing, licensing and packaging: what a researcher, a packager or a journal checks."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import selfcause
from selfcause.core import paths

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
CFF_SCHEMA = Path(__file__).resolve().parent / "cff" / "schema-1.2.0.json"
"""The CFF 1.2.0 schema as the Citation File Format publishes it (source, licence: tests/cff/README.md)."""


def _cff_problems(path: Path) -> list[str]:
    """Every way a CITATION.cff breaks the CFF 1.2.0 schema, one line each (none: it is valid).

    As cffconvert --validate and the format's own tests read it: YAML loaded safely with dates
    kept as text (the schema wants strings), then the schema's draft-07 validator with its formats.
    """
    from importlib.metadata import version

    import jsonschema
    import yaml

    assert tuple(int(part) for part in version("jsonschema").split(".")[:2]) >= (4, 18), (
        "the test extras' jsonschema (4.18 or later) validates CITATION.cff: "
        "pip install -e '.[test]' -c .ci/constraints.txt")

    class Loader(yaml.SafeLoader):
        """Safe YAML, with timestamps left as the text they are."""

    Loader.add_constructor("tag:yaml.org,2002:timestamp", yaml.SafeLoader.construct_yaml_str)
    schema = json.loads(CFF_SCHEMA.read_text(encoding="utf-8"))
    validator = jsonschema.validators.validator_for(schema)
    validator.check_schema(schema)
    document = yaml.load(path.read_text(encoding="utf-8"), Loader=Loader)  # a SafeLoader: no object tags
    errors = validator(schema, format_checker=validator.FORMAT_CHECKER).iter_errors(document)
    return sorted(f"{'/'.join(map(str, e.absolute_path)) or 'top level'}: {e.message}" for e in errors)


def test_citation_cff_is_valid_and_names_the_paper_it_implements():
    assert _cff_problems(ROOT / "CITATION.cff") == []
    text = (ROOT / "CITATION.cff").read_text()
    assert "type: software" in text
    assert "license: MIT" in text
    assert "doi: 10.3389/fcomp.2022.896465" in text
    assert "Embodiment enables non-predictive ways of coping with self-caused sensory stimuli" in text
    assert "family-names: Garner" in text
    assert "family-names: Egbert" in text


def _broken(tmp_path: Path, old: str, new: str) -> Path:
    text = (ROOT / "CITATION.cff").read_text()
    assert old in text
    broken = tmp_path / "CITATION.cff"
    broken.write_text(text.replace(old, new, 1))
    return broken


def test_the_citation_check_rejects_a_broken_file(tmp_path):
    unknown_key = _broken(tmp_path, "cff-version: 1.2.0", "cff-version: 1.2.0\ncolour: blue")
    assert _cff_problems(unknown_key) == ["top level: Additional properties are not allowed ('colour' was "
                                          "unexpected)"]
    no_message = _broken(tmp_path, "message: >-", "mesage: >-")
    assert "top level: 'message' is a required property" in _cff_problems(no_message)
    not_spdx = _broken(tmp_path, "license: MIT", "license: my own")
    assert _cff_problems(not_spdx) == ["license: 'my own' is not valid under any of the given schemas"]
    bad_doi = _broken(tmp_path, "doi: 10.3389/fcomp.2022.896465", "doi: fcomp.2022.896465")
    assert any(p.startswith("references/0/doi: ") for p in _cff_problems(bad_doi))
    bad_date = _broken(tmp_path, "license: MIT", "license: MIT\ndate-released: 2022-13-45")
    assert any(p.startswith("date-released: ") for p in _cff_problems(bad_date))


def test_the_test_extras_hold_nothing_below_what_jupyter_needs():
    """jsonschema >= 4.18 (nbformat, jupyter_events and the OpenAPI tools need 4.x); cffconvert 2.0,
    which pinned jsonschema 3.2, is gone."""
    tests = PYPROJECT["project"]["optional-dependencies"]["test"]
    assert "jsonschema>=4.18" in tests
    assert not any(r.startswith("cffconvert") for r in tests)
    pins = dict(line.split("==") for line in (ROOT / ".ci" / "constraints.txt").read_text().splitlines()
                if line.strip() and not line.startswith("#"))
    assert "cffconvert" not in pins
    major, minor = (int(part) for part in pins["jsonschema"].split(".")[:2])
    assert (major, minor) >= (4, 18)


DEBIAN_12_PYTHON = "3.11.2"
"""The oldest Python the README's commands meet as a system's python3 (Debian 12's; a venv is made
from it), so the oldest every pinned version must install on."""


def test_every_pin_installed_here_installs_on_debian_12s_python():
    from importlib import metadata

    from packaging.specifiers import SpecifierSet

    pins = dict(line.split("==") for line in (ROOT / ".ci" / "constraints.txt").read_text().splitlines()
                if line.strip() and not line.startswith("#"))
    checked = []
    for name, version in pins.items():
        try:
            found = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            continue
        if found.version == version:  # its metadata is the pinned version's
            needs = found.metadata.get("Requires-Python") or ""
            assert SpecifierSet(needs).contains(DEBIAN_12_PYTHON), f"{name}=={version} needs Python {needs}"
            checked.append(name)
    assert len(checked) > len(pins) // 2, "most pins should be installed here at their version"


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
    dynamic = PYPROJECT["tool"]["setuptools"]["dynamic"]
    assert dynamic["version"] == {"attr": "selfcause.core.version.__version__"}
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
                   "nbformat", "ipykernel", "jsonschema", "pyyaml"):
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
                                   "/rainclouds", "/strategies", "/beyond", "/lesson"]))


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
