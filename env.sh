# The Python the README's commands use, chosen without touching the system's: source it from the
# clone's top folder (`. ./env.sh`, in sh, bash or zsh), then `python` and `pip` are that Python's.
#
# 1. If `python` (3.11 or later) with its own `pip` may install packages (a virtual environment,
#    pyenv, conda: not an "externally managed" system Python, PEP 668), it is used as it is.
# 2. Otherwise the clone's own virtual environment `.venv/` (git-ignored) is used, made first from
#    `python3` (or $SELFCAUSE_PYTHON) if it is not there yet:
#    - with `python3 -m venv .venv` (Debian and Ubuntu need the python3-venv package for that);
#    - without python3-venv but with python3's own pip (22.3 or later, Debian 12's python3-pip):
#      `python3 -m venv --without-pip .venv`, and `.venv/bin/pip` runs that pip for the venv
#      (`python3 -m pip --python .venv/bin/python`);
#    - without either, as root with apt-get (as the README's test command installs Chromium):
#      `apt-get install python3-venv`, then `python3 -m venv .venv`; otherwise it says which
#      package to install, in one line, and fails.
# Nothing is installed outside the clone except that one Debian package. Executed instead of
# sourced (`sh env.sh`), it would change nothing for the shell that ran it.

_selfcause_env_python_ok() {  # $1: a python 3.11 or later that may install packages (PEP 668)?
    command -v "$1" >/dev/null 2>&1 && "$1" -c '
import os, sys, sysconfig
managed = sys.prefix == sys.base_prefix and os.path.isfile(
    os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED"))
sys.exit(1 if managed or sys.version_info < (3, 11) else 0)' >/dev/null 2>&1
}

_selfcause_env_usable() {  # is `python` on PATH one, with `pip` on PATH its own pip?
    _selfcause_env_python_ok python && _selfcause_pip=$(python -m pip --version 2>/dev/null) \
        && [ "$(pip --version 2>/dev/null)" = "$_selfcause_pip" ]
}

_selfcause_env_python3() {  # the python3 (3.11 or later) to make .venv from, on stdout
    for _selfcause_py in $(echo "${SELFCAUSE_PYTHON:-python3 python3.13 python3.12 python3.11}"); do
        if command -v "$_selfcause_py" >/dev/null 2>&1 \
                && "$_selfcause_py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
            command -v "$_selfcause_py"
            return 0
        fi
    done
    return 1
}

_selfcause_env_make() {  # make .venv from python3 $1 (see the rules above)
    echo "env.sh: no python here with its pip may install packages (PEP 668); making .venv with $1" >&2
    if "$1" -m venv .venv >/dev/null 2>&1; then
        return 0
    fi
    rm -rf .venv  # a venv without pip (no ensurepip): made again below, or not at all
    if "$1" -m pip --help 2>/dev/null | grep -q -e '--python' && "$1" -m venv --without-pip .venv; then
        printf '#!/bin/sh\n# the pip of %s, installing into this venv (it has no pip of its own)\nexec '"'"'%s'"'"' -m pip --python "$(dirname "$0")/python" "$@"\n' \
            "$1" "$1" > .venv/bin/pip && chmod +x .venv/bin/pip && return 0
        rm -rf .venv
        return 1
    fi
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "env.sh: installing Debian's python3-venv (apt-get) to make .venv" >&2
        (apt-get update -qq && apt-get install -y -qq python3-venv) >&2 && "$1" -m venv .venv && return 0
        rm -rf .venv
    fi
    echo "env.sh: $1 cannot make a virtual environment: install python3-venv (Debian, Ubuntu: sudo apt-get install python3-venv), then run this again" >&2
    return 1
}

_selfcause_env() {
    if [ ! -f pyproject.toml ] || [ ! -f app.py ] || [ ! -f env.sh ]; then
        echo "env.sh: source it in the selfcause clone's top folder: . ./env.sh" >&2
        return 2
    fi
    if _selfcause_env_usable python; then
        return 0
    fi
    if [ ! -e .venv ]; then
        _selfcause_py3=$(_selfcause_env_python3) || {
            echo "env.sh: selfcause needs Python 3.11 or later; no python3 here is (name one in SELFCAUSE_PYTHON)" >&2
            return 1
        }
        _selfcause_env_make "$_selfcause_py3" || return 1
    fi
    if ! _selfcause_env_python_ok .venv/bin/python || ! .venv/bin/pip --version >/dev/null 2>&1; then
        echo "env.sh: $(pwd)/.venv is not a usable environment (made by an interrupted env.sh?): remove it and run this again" >&2
        return 1
    fi
    VIRTUAL_ENV="$(pwd)/.venv"
    PATH="$VIRTUAL_ENV/bin:$PATH"
    export VIRTUAL_ENV PATH
    unset PYTHONHOME
    hash -r 2>/dev/null
    echo "env.sh: using $VIRTUAL_ENV ($(python --version 2>&1))" >&2
}

_selfcause_env
_selfcause_env_status=$?
unset -f _selfcause_env _selfcause_env_python_ok _selfcause_env_usable _selfcause_env_python3 _selfcause_env_make
unset _selfcause_py _selfcause_py3 _selfcause_pip
return $_selfcause_env_status 2>/dev/null || exit $_selfcause_env_status
