"""env.sh, which the README's two commands source: it keeps a Python that may install as it is, and
otherwise makes and uses the clone's own .venv, leaving the system's Python alone (PEP 668).

The "system" Python here is built for the test from this interpreter's base, as Debian ships it:
its own prefix (a copy of the interpreter, its standard library linked in) marked EXTERNALLY-MANAGED,
``python3`` but no ``python``; with or without ensurepip (Debian's python3-venv) and pip
(python3-pip). Everything runs offline in real shells (bash and dash).
"""

from __future__ import annotations

import base64
import hashlib
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHELL_TOOLS = ("sh", "bash", "dash", "rm", "id", "dirname", "grep", "chmod", "cat", "env", "mkdir", "ls")
VERSION = f"{sys.version_info.major}.{sys.version_info.minor}"


def system_python(root: Path, *, ensurepip: bool = True, pip: bool = False,
                  python_command: bool = False) -> Path:
    """A Python installed as a distribution's is: its own prefix ``root``, externally managed; returns
    its bin folder (``python3``, and ``python`` when asked)."""
    base_stdlib = Path(os.__file__).parent
    binary = (Path(sys.base_prefix) / "bin" / f"python{VERSION}").resolve()
    (root / "bin").mkdir(parents=True)
    shutil.copy2(binary, root / "bin" / "python3")  # a copy, not a link: its prefix is root
    for library in (Path(sys.base_prefix) / "lib").glob("libpython*"):
        (root / "lib").mkdir(exist_ok=True)
        (root / "lib" / library.name).symlink_to(library)
    stdlib = root / "lib" / f"python{VERSION}"
    stdlib.mkdir(parents=True)
    for entry in base_stdlib.iterdir():
        if entry.name in ("site-packages", "dist-packages", "EXTERNALLY-MANAGED"):
            continue
        if entry.name == "ensurepip" and not ensurepip:
            continue
        (stdlib / entry.name).symlink_to(entry)
    (stdlib / "EXTERNALLY-MANAGED").write_text("[externally-managed]\nError=use apt\n")
    site = site_packages(root / "bin")
    site.mkdir(parents=True)
    if pip:
        import pip as real_pip

        (site / "pip").symlink_to(Path(real_pip.__file__).parent)
    if python_command:
        (root / "bin" / "python").symlink_to("python3")
    return root / "bin"


def site_packages(bin_folder: Path) -> Path:
    """Where that Python's own site finds packages (Debian's: local/lib/python3.X/dist-packages)."""
    ask = "import site; print(site.getsitepackages()[0])"
    done = subprocess.run([bin_folder / "python3", "-I", "-c", ask], capture_output=True, text=True,
                          timeout=60, check=True)
    return Path(done.stdout.strip())


def tools(folder: Path) -> Path:
    """A folder with only the few commands a shell script needs (no python, pip or apt-get)."""
    folder.mkdir()
    for name in SHELL_TOOLS:
        found = shutil.which(name, path="/usr/bin:/bin")
        if found:
            (folder / name).symlink_to(found)
    return folder


def clone(folder: Path) -> Path:
    """What env.sh looks for in the folder it is sourced in."""
    folder.mkdir()
    for name in ("env.sh", "pyproject.toml", "app.py"):
        shutil.copy(ROOT / name, folder / name)
    return folder


def tiny_wheel(folder: Path) -> Path:
    """A one-module wheel (tinypkg 1.0), to install without an index."""
    folder.mkdir()
    wheel = folder / "tinypkg-1.0-py3-none-any.whl"
    files = {"tinypkg.py": "ANSWER = 42\n",
             "tinypkg-1.0.dist-info/METADATA": "Metadata-Version: 2.1\nName: tinypkg\nVersion: 1.0\n",
             "tinypkg-1.0.dist-info/WHEEL": "Wheel-Version: 1.0\nGenerator: test\nRoot-Is-Purelib: true\n"
                                            "Tag: py3-none-any\n"}
    record = []
    for name, text in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(text.encode()).digest()).rstrip(b"=").decode()
        record.append(f"{name},sha256={digest},{len(text.encode())}")
    files["tinypkg-1.0.dist-info/RECORD"] = "\n".join([*record, "tinypkg-1.0.dist-info/RECORD,,"]) + "\n"
    with zipfile.ZipFile(wheel, "w") as archive:
        for name, text in files.items():
            archive.writestr(name, text)
    return folder


SHOW = ('. ./env.sh && echo "python=$(command -v python)" && echo "pip=$(command -v pip)" && '
        'python -c "import sys; print(\'prefix=\' + sys.prefix)"')


def source(shell: str, where: Path, path: list[Path], script: str = SHOW) -> subprocess.CompletedProcess:
    env = {"PATH": os.pathsep.join(map(str, path)), "HOME": str(where.parent), "PIP_NO_INDEX": "1",
           "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    return subprocess.run([shell, "-c", script], cwd=where, env=env, capture_output=True, text=True,
                          timeout=600)


def values(done: subprocess.CompletedProcess) -> dict:
    return dict(line.split("=", 1) for line in done.stdout.splitlines() if "=" in line)


@pytest.mark.parametrize("shell", ["bash", "dash"])
def test_a_python_that_may_install_is_used_as_it_is(tmp_path, shell):
    here = clone(tmp_path / "clone")
    done = source(shell, here, [Path(sys.executable).parent, tools(tmp_path / "tools")])
    assert done.returncode == 0, done.stderr
    assert not (here / ".venv").exists()
    assert values(done)["prefix"] == sys.prefix
    assert done.stderr == ""


@pytest.mark.slow  # each makes a virtual environment (about 5 s)
@pytest.mark.parametrize("shell", ["bash", "dash"])
@pytest.mark.parametrize("python_command", [False, True], ids=["python3 only", "python too"])
def test_an_externally_managed_python_gets_the_clones_own_venv(tmp_path, shell, python_command):
    system = system_python(tmp_path / "usr", python_command=python_command, pip=python_command)
    here = clone(tmp_path / "clone")
    path = [system, tools(tmp_path / "tools")]
    wheels = tiny_wheel(tmp_path / "wheels")
    done = source(shell, here, path, SHOW + f' && pip install -q --find-links "{wheels}" tinypkg')
    assert done.returncode == 0, done.stderr
    shown = values(done)
    assert shown["python"] == str(here / ".venv" / "bin" / "python")
    assert shown["pip"] == str(here / ".venv" / "bin" / "pip")
    assert shown["prefix"] == str(here / ".venv")
    assert "making .venv" in done.stderr
    venv_python = here / ".venv" / "bin" / "python"
    installed = subprocess.run([venv_python, "-c", "import tinypkg; print(tinypkg.ANSWER)"],
                               capture_output=True, text=True, timeout=60)
    assert installed.stdout.strip() == "42"
    # the system's Python got nothing
    assert [p.name for p in site_packages(system).iterdir()] == (["pip"] if python_command else [])
    again = source(shell, here, path)  # a new shell: the venv is found, not made again
    assert again.returncode == 0, again.stderr
    assert values(again)["prefix"] == str(here / ".venv")
    assert "making" not in again.stderr
    assert "using" in again.stderr


def test_without_ensurepip_the_systems_pip_installs_into_the_venv(tmp_path):
    system = system_python(tmp_path / "usr", ensurepip=False, pip=True)
    here = clone(tmp_path / "clone")
    wheels = tiny_wheel(tmp_path / "wheels")
    done = source("bash", here, [system, tools(tmp_path / "tools")],
                  SHOW + f' && pip install -q --find-links "{wheels}" tinypkg')
    assert done.returncode == 0, done.stderr
    assert values(done)["prefix"] == str(here / ".venv")
    assert not (here / ".venv" / "lib" / f"python{VERSION}" / "site-packages" / "pip").exists()
    found = sorted(p.name for p in (here / ".venv" / "lib" / f"python{VERSION}" / "site-packages").iterdir())
    assert "tinypkg.py" in found
    assert [p.name for p in site_packages(system).iterdir()] == ["pip"]  # the system's Python got nothing


def test_without_ensurepip_or_pip_it_names_the_package_to_install_and_leaves_nothing(tmp_path):
    system = system_python(tmp_path / "usr", ensurepip=False)
    here = clone(tmp_path / "clone")
    done = source("bash", here, [system, tools(tmp_path / "tools")])
    assert done.returncode == 1
    problem = [line for line in done.stderr.splitlines() if "cannot make" in line]
    assert len(problem) == 1
    assert "apt-get install python3-venv" in problem[0]
    assert not (here / ".venv").exists()


def test_outside_the_clone_it_says_where_to_source_it(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    shutil.copy(ROOT / "env.sh", elsewhere / "env.sh")
    done = source("bash", elsewhere, [Path(sys.executable).parent, tools(tmp_path / "tools")])
    assert done.returncode == 2
    assert "top folder" in done.stderr

