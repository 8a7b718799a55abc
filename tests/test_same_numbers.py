"""The same numbers on every CPU: the pinned cases, a custom ψ and the kernels' inputs, computed in
child processes that hide CPU features, give the digests of this (default) process.

numpy picks SIMD code by CPU at run time (its exp, tanh, power... differ in the last bits between,
say, AVX2 and AVX-512), Numba compiles for the host CPU, and glibc's libm picks an FMA variant of
exp, sin, cos... on CPUs with FMA. Each child hides one of those (numpy's dispatch levels by
NPY_DISABLE_CPU_FEATURES, read from numpy itself; Numba's by NUMBA_CPU_NAME=generic; glibc's FMA
by GLIBC_TUNABLES) and checks that it took effect. One child per setting runs every case
(tests/_same_numbers.py) and prints JSON.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest
from _same_numbers import LIBM_PROBE, digests, environment

pytestmark = pytest.mark.slow

HELPER = Path(__file__).resolve().parent / "_same_numbers.py"
ROOT = HELPER.parent.parent
HIDE_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA"


def numpy_levels() -> list[str]:
    """NPY_DISABLE_CPU_FEATURES values: for each dispatch level above the baseline that this CPU
    has, that level and every one above it (so the child runs the level below)."""
    from numpy._core import _multiarray_umath as umath

    dispatch = list(umath.__cpu_dispatch__)
    return [" ".join(dispatch[i:]) for i, level in enumerate(dispatch) if umath.__cpu_features__.get(level)]


def settings() -> dict[str, dict]:
    out = {f"numpy without {value}": {"NPY_DISABLE_CPU_FEATURES": value} for value in numpy_levels()}
    out["numba generic"] = {"NUMBA_CPU_NAME": "generic"}
    out["glibc without FMA"] = {"GLIBC_TUNABLES": HIDE_FMA}
    return out


@pytest.fixture(scope="module")
def children():
    """{setting: (its environment variables, its JSON)}, the children run side by side."""
    running = {}
    for name, env in settings().items():
        path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
        child_env = {**os.environ, "PYTHONPATH": path, **env}
        running[name] = (env, subprocess.Popen([sys.executable, str(HELPER)], cwd=ROOT, env=child_env,
                                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    out = {}
    for name, (env, child) in running.items():
        stdout, stderr = child.communicate(timeout=1800)
        assert child.returncode == 0, (name, stderr[-3000:])
        out[name] = (env, json.loads(stdout))
    return out


@pytest.fixture(scope="module")
def here():
    return digests(), environment()


def _differences(ours: dict, theirs: dict, prefixes=("",)) -> dict:
    return {k: (v, theirs.get(k)) for k, v in ours.items() if k.startswith(prefixes) and theirs.get(k) != v}


def test_numpy_dispatch_levels_change_no_digest(children, here):
    ours, _ = here
    names = [n for n in children if n.startswith("numpy")]
    for name in names:
        env, child = children[name]
        hidden = env["NPY_DISABLE_CPU_FEATURES"].split()
        assert not set(hidden) & set(child["environment"]["numpy_features"]), (name, "numpy ignored it")
        assert _differences(ours, child["digests"]) == {}, name


def test_a_generic_numba_cpu_changes_no_digest(children, here):
    ours, _ = here
    _, child = children["numba generic"]
    assert child["environment"]["numba_cpu"] == "generic"
    assert _differences(ours, child["digests"]) == {}


def test_glibc_without_fma_changes_no_input_of_a_kernel_nor_any_score(children, here):
    """selfcause's own functions (ψ tables, probe waveforms) and the scoring kernel call no C library
    function whose result depends on FMA. (simulate()'s record kernel and the evolutions' lights
    do: glibc's exp, sin and cos; README's "Speed" says so.)"""
    ours, ours_env = here
    _, child = children["glibc without FMA"]
    fma = "FMA3" in ours_env["numpy_features"] and platform.libc_ver()[0] == "glibc"
    if fma:  # glibc took the setting: its exp rounds this argument otherwise
        assert child["environment"]["libm_exp"] != ours_env["libm_exp"], ("ignored", HIDE_FMA, LIBM_PROBE)
    assert _differences(ours, child["digests"], ("input:", "batch:")) == {}
