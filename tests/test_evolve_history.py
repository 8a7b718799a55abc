"""history.csv is appended to, the checkpoint stays small, and every resume still gives the same files.

A finished run's population.json, best.json and history.csv must stay byte for byte what the
checkpoint-rewriting code wrote (a census is being computed with it); runs checkpointed in the old
``selfcause.checkpoint/1`` format (the whole history inside) must still resume exactly.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest
from evolve_helpers import OUTPUTS, read, same_outputs

from selfcause.evolution import evolve as evolve_module
from selfcause.evolution.evolve import EvolveConfig, RunFolderError, condition_score, evolve, read_checkpoint
from selfcause.evolution.ga import HISTORY_FIELDS, StopEvolution, step

CONFIG = EvolveConfig(interference="squared", lam=0.5, duration=2.0, generations=160, seed=11,
                      population_size=10)


def straight(tmp_path):
    folder = tmp_path / "straight"
    if not folder.exists():
        evolve(CONFIG, folder, checkpoint_every=50)
    return folder


def old_history_csv(history) -> bytes:
    """history.csv as the whole-history writer made it (the format the census depends on)."""
    lines = [",".join(HISTORY_FIELDS)]
    lines += [",".join([str(s.generation)] + [repr(float(v)) for v in s[1:]]) for s in history]
    return ("\n".join(lines) + "\n").encode()


def write_old_checkpoint(folder, generations: int) -> None:
    """A run stopped at ``generations`` as the selfcause.checkpoint/1 code left it: the settings, the
    GA state and the whole history in checkpoint.json, and history.csv rewritten from it."""
    record, start = evolve_module._prepare(CONFIG)
    state = evolve_module._initial_state(record, start)
    score = condition_score(CONFIG.condition())
    history = [step(state, score, record["mutation"]) for _ in range(generations)]
    checkpoint = {"format": "selfcause.checkpoint/1", "config": record, "state": state.to_json_dict(),
                  "history": [list(s) for s in history]}
    folder.mkdir(parents=True)
    (folder / "checkpoint.json").write_bytes(
        (json.dumps(checkpoint, allow_nan=False, separators=(",", ":")) + "\n").encode())
    (folder / "history.csv").write_bytes(old_history_csv(history))


def test_history_csv_of_a_finished_run_is_what_the_whole_history_writer_wrote(tmp_path):
    result = evolve(CONFIG, tmp_path / "run", checkpoint_every=7)
    assert read(tmp_path / "run", "history.csv") == old_history_csv(result.history)
    assert len(result.history) == 160


def test_the_checkpoint_does_not_grow_with_the_run(tmp_path):
    sizes = {}

    def watch(stats, _state):  # the hook runs before its own generation's checkpoint: see the last one
        if stats.generation - 1 in (20, 40, 150):
            sizes[stats.generation - 1] = (tmp_path / "run" / "checkpoint.json").stat().st_size

    evolve(CONFIG, tmp_path / "run", hook=watch, checkpoint_every=10)
    sizes[160] = (tmp_path / "run" / "checkpoint.json").stat().st_size
    assert max(sizes.values()) < 1.2 * min(sizes.values()), sizes  # state only, no history


def test_an_old_format_checkpoint_resumes_to_the_files_of_an_uninterrupted_run(tmp_path):
    write_old_checkpoint(tmp_path / "old", 70)
    _record, state, history = read_checkpoint(tmp_path / "old")
    assert state.generation == 70
    assert len(history) == 70
    evolve(CONFIG, tmp_path / "old", resume=True, checkpoint_every=50)
    assert same_outputs(straight(tmp_path), tmp_path / "old")


def test_a_job_worker_resumes_an_old_format_checkpoint(tmp_path):
    from jobs_helpers import start_worker, state_of

    from selfcause.queue.jobs import JobStore
    from selfcause.queue.records import JobSpec

    home = tmp_path / "home"
    store = JobStore(home)
    job_id = store.submit(JobSpec(CONFIG.interference, CONFIG.lam, CONFIG.duration, CONFIG.generations,
                                  CONFIG.seed, CONFIG.population_size))
    store.close()
    write_old_checkpoint(home / "jobs" / "runs" / job_id / "ga", 70)
    assert start_worker(home, "--once").wait(timeout=120) == 0
    assert state_of(home, job_id)["state"] == "done"
    assert same_outputs(straight(tmp_path), home / "jobs" / "runs" / job_id / "ga")


CRASH_BEFORE_CHECKPOINT = textwrap.dedent("""
    import os, sys
    from selfcause.evolution import run_folder
    from selfcause.evolution.evolve import EvolveConfig, evolve
    config = EvolveConfig(interference="squared", lam=0.5, duration=2.0, generations=160, seed=11,
                          population_size=10)
    real_write = run_folder._write_atomic
    def write(path, data):
        if os.path.basename(path) == "checkpoint.json" and b'"generation":100,' in data:
            with open(os.path.join(sys.argv[1], "history.csv"), "ab") as fh:
                fh.write(b"101,0.5,0.")  # and the next append was cut short, too
            os._exit(9)  # history appended up to 100, the checkpoint still says 50
        real_write(path, data)
    run_folder._write_atomic = write
    evolve(config, sys.argv[1], checkpoint_every=50)
""")


def test_a_crash_between_the_history_append_and_the_checkpoint_resumes_exactly(tmp_path):
    folder = tmp_path / "crashed"
    crashed = subprocess.run([sys.executable, "-c", CRASH_BEFORE_CHECKPOINT, str(folder)], timeout=120)
    assert crashed.returncode == 9
    assert read_checkpoint(folder)[1].generation == 50
    assert read(folder, "history.csv").count(b"\n") > 51  # more rows than the checkpoint knows
    evolve(CONFIG, folder, resume=True, checkpoint_every=50)
    assert same_outputs(straight(tmp_path), folder)


def test_a_history_shorter_than_its_checkpoint_is_refused_with_one_line(tmp_path):
    folder = tmp_path / "run"

    def stop(stats, _state):
        if stats.generation == 60:
            raise StopEvolution

    evolve(CONFIG, folder, hook=stop, checkpoint_every=50)
    lines = read(folder, "history.csv").splitlines(keepends=True)
    (folder / "history.csv").write_bytes(b"".join(lines[:30]))
    with pytest.raises(RunFolderError, match=r"history.csv.*29 generations.*60"):
        evolve(CONFIG, folder, resume=True)
    assert not (folder / "population.json").exists()


def test_resuming_a_finished_run_rewrites_the_same_files(tmp_path):
    folder = straight(tmp_path)
    before = {name: read(folder, name) for name in OUTPUTS}
    evolve(CONFIG, folder, resume=True)
    assert {name: read(folder, name) for name in OUTPUTS} == before
