"""The `selfcause` command as users and other tools call it."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import random_genome
from reference import clock_lights as reference_clock_lights
from reference import reference_trajectory

from selfcause.cli import main
from selfcause.genomes.files import load_population
from selfcause.model.sim import evaluate

COLUMNS = ["t", "x", "y", "alpha", "env_left", "env_right", "psi_left", "psi_right", "input_left",
           "input_right", "motor_left", "motor_right", *[f"n{i}" for i in range(10)]]


def run_cli(*args):
    """The installed console script, as another tool would call it."""
    return subprocess.run(["selfcause", *map(str, args)], capture_output=True, text=True, timeout=120)


def _fails_with_one_line(capsys, args, *words):
    status = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def test_help_reads_well():
    top = run_cli("--help")
    assert top.returncode == 0
    assert "simulate" in top.stdout
    assert "evaluate" in top.stdout
    for command, flags in [("simulate", ["--genome", "--index", "--light", "--clock", "--interference",
                                         "--lam", "--duration", "--lesion", "--probe", "--no-light",
                                         "--out"]),
                           ("evaluate", ["--population", "--light", "--clock", "--out"])]:
        result = run_cli(command, "--help")
        assert result.returncode == 0
        for flag in flags:
            assert flag in result.stdout


def test_simulate_agrees_with_the_reference_column_by_column(tmp_path, genome_file):
    out = tmp_path / "run.csv"
    result = run_cli("simulate", "--genome", genome_file, "--light", "-1.5,2", "--light", "2,-1",
                     "--interference", "sigmoid", "--lam", "0.5", "--duration", "5",
                     "--lesion", "interference-left", "--out", out)
    assert result.returncode == 0, result.stderr
    frame = pd.read_csv(out)
    genome = random_genome(7)
    for label, light in [(1, (-1.5, 2.0)), (2, (2.0, -1.0))]:
        ours = frame[frame["light"] == label]
        assert (ours["light_x"].iloc[0], ours["light_y"].iloc[0]) == light
        ref = reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(),
                                   light, "sigmoid", 0.5, 5.0, lesions=("interference-left",))
        for name in COLUMNS:
            np.testing.assert_allclose(ours[name].to_numpy(), ref[name], rtol=0, atol=1e-7, err_msg=name)


def test_simulate_clock_to_parquet_with_probe_and_no_light(tmp_path, population_file, capsys):
    out = tmp_path / "run.parquet"
    status = main(["simulate", "--genome", str(population_file), "--index", "2", "--clock",
                   "--interference", "squared", "--lam", "0.5", "--duration", "2", "--no-light",
                   "--probe", "right,spike-and-plateau,0.5,0.2,1", "--out", str(out)])
    assert status == 0
    assert capsys.readouterr().err == (f"selfcause simulate: wrote {out} (2412 rows: 12 lights x 201 "
                                       f"samples, T = 2, squared lam = 0.5)\n")
    frame = pd.read_parquet(out)
    assert sorted(frame["light"].unique()) == list(range(1, 13))
    ref_lights = {h: (x, y) for h, x, y in reference_clock_lights()}
    row = frame[frame["light"] == 3].iloc[0]
    assert (row["light_x"], row["light_y"]) == pytest.approx(ref_lights[3])
    assert (frame["env_left"] == 0).all()
    assert frame["probe_right"].max() == 1.0


def test_evaluate_writes_one_fitness_per_genome_in_file_order(tmp_path, population_file):
    out = tmp_path / "fitness.json"
    result = run_cli("evaluate", "--population", population_file, "--clock", "--interference", "squared",
                     "--lam", "0.5", "--duration", "4", "--out", out)
    assert result.returncode == 0, result.stderr
    best = min(json.loads(out.read_text())["fitness"])
    assert result.stderr == (f"selfcause evaluate: wrote {out} (5 genomes x 12 lights, T = 4, "
                             f"squared lam = 0.5; best {best:.4g})\n")
    report = json.loads(out.read_text())
    expected = evaluate(load_population(population_file), "clock", interference="squared", lam=0.5,
                        duration=4)
    np.testing.assert_allclose(report["fitness"], expected, rtol=1e-12)
    assert len(report["fitness"]) == 5


def test_negative_coordinates_as_users_type_them(tmp_path, genome_file, capsys):
    out = tmp_path / "neg.csv"
    assert main(["simulate", "--genome", str(genome_file), "--light", "-1.5,-2", "--interference", "none",
                 "--lam", "0", "--duration", "0.1", "--out", str(out)]) == 0
    frame = pd.read_csv(out)
    assert (frame["light_x"] == -1.5).all()
    assert (frame["light_y"] == -2).all()


def _sim_args(genome_file, out, **overrides):
    args = {"--genome": genome_file, "--clock": None, "--interference": "none", "--lam": "0.5",
            "--duration": "1", "--out": out}
    args.update(overrides)
    flat = ["simulate"]
    for key, value in args.items():
        if value is False:
            continue
        flat.append(key)
        if value is not None:
            flat.append(value)
    return flat


@pytest.mark.parametrize(("overrides", "words"), [
    ({"--interference": "cubic"}, ["--interference", "cubic"]),
    ({"--lam": "1.5"}, ["lam"]),
    ({"--lam": "-0.5"}, ["lam"]),
    ({"--lam": "half"}, ["--lam"]),
    ({"--duration": "0"}, ["duration"]),
    ({"--duration": "1e9"}, ["duration"]),
    ({"--clock": False, "--light": "1,nan"}, ["light"]),
    ({"--clock": False, "--light": "1"}, ["light"]),
    ({"--clock": False}, ["--light", "--clock"]),
    ({"--lesion": "brain-left"}, ["lesion", "brain-left"]),
    ({"--lesion": "neuron:12=mean"}, ["lesion", "0..9"]),
    ({"--lesion": "neuron:3=1.5"}, ["lesion", "[0, 1]"]),
    ({"--replay": "left,echo"}, ["replay"]),
    ({"--replay": "left,yoked:13"}, ["yoked", "13"]),
    ({"--replay": "middle,own"}, ["replay side"]),
    ({"--probe": "left,zap,1,1,1"}, ["probe kind"]),
    ({"--index": "9"}, ["index"]),
    ({"--out": "run.txt"}, ["--out", ".csv"]),
])
def test_bad_simulate_input_is_one_line_and_status_2(tmp_path, genome_file, capsys, overrides, words):
    out = tmp_path / "run.csv"
    overrides = {k: (str(tmp_path / v) if k == "--out" else v) for k, v in overrides.items()}
    _fails_with_one_line(capsys, _sim_args(genome_file, out, **overrides), *words)
    assert not out.exists()


@pytest.mark.parametrize(("content", "words"), [
    ('{"format": "selfcause.genome/1", "tau": [1, 2', ["JSON"]),
    ('{"format": "other/1"}', ["format"]),
    ('{"format": "selfcause.genome/1", "tau": [1], "bias": [], "weights": []}', ["tau"]),
])
def test_bad_genome_files_are_one_line_and_status_2(tmp_path, capsys, content, words):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    _fails_with_one_line(capsys, _sim_args(bad, tmp_path / "o.csv"), "bad.json", *words)
    _fails_with_one_line(capsys, ["evaluate", "--population", bad, "--clock", "--interference", "none",
                                  "--lam", "0", "--duration", "1", "--out", tmp_path / "o.json"],
                         "bad.json", *words)
    assert list(tmp_path.iterdir()) == [bad]


def test_missing_file_and_missing_folder(tmp_path, genome_file, capsys):
    _fails_with_one_line(capsys, _sim_args(tmp_path / "absent.json", tmp_path / "o.csv"), "absent.json")
    _fails_with_one_line(capsys, _sim_args(genome_file, tmp_path / "no" / "o.csv"), "--out")


def test_a_failed_run_leaves_an_existing_output_alone(tmp_path, genome_file, capsys):
    out = tmp_path / "keep.csv"
    out.write_text("precious\n")
    _fails_with_one_line(capsys, _sim_args(genome_file, out, **{"--lam": "2"}), "lam")
    assert out.read_text() == "precious\n"


def test_usage_errors_through_the_real_script_have_no_traceback(tmp_path):
    for args in (["simulate"], ["bogus"], ["evaluate", "--population"], []):
        result = run_cli(*args)
        assert result.returncode == 2
        assert len(result.stderr.strip().splitlines()) <= 1 or not args
        assert "Traceback" not in result.stderr


def test_module_entry_point_runs():
    for module in ("selfcause.cli", "selfcause"):
        result = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
                                text=True, timeout=60)
        assert result.returncode == 0, module
        assert "simulate" in result.stdout, module
    bad = subprocess.run([sys.executable, "-m", "selfcause", "simulate"], capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 2
    assert bad.stderr.startswith("selfcause simulate: error:")


def test_serve_takes_host_and_port_from_dashs_environment_variables_when_no_flag_is_given(monkeypatch):
    import app

    parser = app.build_parser("selfcause serve")
    monkeypatch.delenv("HOST", raising=False)
    monkeypatch.delenv("PORT", raising=False)
    assert app.address(parser.parse_args([]), parser) == ("127.0.0.1", 8050)
    monkeypatch.setenv("HOST", "127.0.0.2")
    monkeypatch.setenv("PORT", "8123")
    assert app.address(parser.parse_args([]), parser) == ("127.0.0.2", 8123)
    assert app.address(parser.parse_args(["--host", "127.0.0.3", "--port", "9000"]), parser) == \
        ("127.0.0.3", 9000)
    monkeypatch.setenv("PORT", "eighty")
    with pytest.raises(SystemExit) as stop:
        app.address(parser.parse_args([]), parser)
    assert stop.value.code == 2


def test_serve_starts_the_app_from_any_folder(tmp_path):
    import socket
    import time
    import urllib.request

    help_text = run_cli("serve", "--help")
    assert help_text.returncode == 0
    assert "--port" in help_text.stdout
    assert "--host" in help_text.stdout
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with (tmp_path / "serve.log").open("wb") as log:
        proc = subprocess.Popen(["selfcause", "serve", "--port", str(port), "--no-worker"], cwd=tmp_path,
                                stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/explore", timeout=2) as response:
                    assert response.status == 200
                    break
            except OSError:
                log_text = (tmp_path / "serve.log").read_text()
                assert proc.poll() is None, log_text
                assert time.monotonic() < deadline, log_text
                time.sleep(0.3)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
