"""What the sweep tests share: the small grid they sweep, the `selfcause evolve` runs it must equal,
the commands, the TLS files of a cluster started by a test, and waiting on a running sweep."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path
from typing import NamedTuple

from selfcause.genomes.files import load_population, save_population
from selfcause.genomes.types import Population

RUN_FILES = ("population.json", "history.csv", "best.json", "checkpoint.json")
KINDS, LAM, T, G, SEEDS = ("none", "sigmoid"), "0.5", "4", 500, (1, 2)
NAMES = [f"{kind}-lam0.5-T4-s{seed}" for seed in SEEDS for kind in KINDS]
TIMEOUT = 240


def make_start(tmp_path_factory) -> str:
    """A 10-member start population (the ancestor's first ten), so each run takes a second or two."""
    ancestor = load_population(Path(__file__).parent.parent / "data" / "populations" / "ancestor.json")
    path = tmp_path_factory.mktemp("start") / "ancestor10.json"
    save_population(path, Population(ancestor.genomes[:10], {"name": "ancestor10"}))
    return str(path)


def evolve_command(kind, seed, out, start=None, duration=T, generations=G, lam=LAM):
    command = ["selfcause", "evolve", "--interference", kind, "--lam", lam, "--duration", duration,
               "--generations", str(generations), "--seed", str(seed), "--out", str(out)]
    return command + (["--from", start] if start else [])


def make_references(start, tmp_path_factory) -> Path:
    """The four runs of the test grid made by `selfcause evolve` itself, two at a time.

    One Numba thread each, so two at once do not oversubscribe two cores (a run's files do not
    depend on its thread count: the sweep's single-threaded runs are compared with these)."""
    root = tmp_path_factory.mktemp("evolve")
    commands = [evolve_command(kind, seed, root / f"{kind}-lam0.5-T4-s{seed}", start)
                for seed in SEEDS for kind in KINDS]
    for pair in (commands[:2], commands[2:]):
        processes = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                      env={**os.environ, "NUMBA_NUM_THREADS": "1"}) for c in pair]
        for p in processes:
            _, stderr = p.communicate(timeout=TIMEOUT)
            assert p.returncode == 0, stderr
    return root


def sweep_command(out, start, *extra, kinds="none,sigmoid", seeds="1,2"):
    return ["selfcause", "sweep", "--interference", kinds, "--lam", LAM, "--duration", T,
            "--generations", str(G), "--seeds", seeds, "--from", start, "--out", str(out), *extra]


def listing(folder):
    return sorted(p.name for p in Path(folder).iterdir())


def assert_same_runs(sweep_dir, references, names=NAMES):
    for name in names:
        ours, theirs = Path(sweep_dir) / "runs" / name, Path(references) / name
        assert listing(ours) == listing(theirs) == sorted(RUN_FILES), name
        for file in RUN_FILES:
            assert (ours / file).read_bytes() == (theirs / file).read_bytes(), \
                f"{name}/{file} differs from selfcause evolve's"


def history_rows(sweep_dir, name) -> int:
    try:
        with (Path(sweep_dir) / "runs" / name / "history.csv").open() as fh:
            return sum(1 for _ in fh) - 1
    except OSError:
        return 0


def wait_until(predicate, what, timeout=TIMEOUT, process=None):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        if process is not None and process.poll() is not None:
            raise AssertionError(f"the sweep ended ({process.returncode}) before {what}")
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


class TLSFiles(NamedTuple):
    """A certificate and key made for one test's cluster: its Security, and the flags that hand the
    same files to `selfcause sweep --scheduler`."""

    security: object
    flags: tuple[str, ...]


def make_tls_files(folder: Path) -> TLSFiles:
    """A fresh self-signed certificate and key in ``folder`` (PEM), trusted as their own authority,
    and the cluster's Security from them (what `dask scheduler --tls-*` would use)."""
    from distributed.security import Security

    from selfcause.sweeps.cluster import tls_security

    made = Security.temporary()
    folder.mkdir(parents=True, exist_ok=True)
    cert, key = folder / "cert.pem", folder / "key.pem"
    cert.write_text(made.tls_ca_file)
    key.write_text(made.tls_client_key)
    key.chmod(0o600)
    return TLSFiles(tls_security(cert, cert, key),
                    ("--tls-ca-file", str(cert), "--tls-cert", str(cert), "--tls-key", str(key)))
