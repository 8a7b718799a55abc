"""What the command line says: the closest flag or command to a misspelled one, its version, a busy
port before anything else, what robustness wrote, and floats as the shortest text that reads back."""

from __future__ import annotations

import csv
import io
import socket
import subprocess
import sys
from pathlib import Path

import pytest

import selfcause
from selfcause.cli import main

ROOT = Path(__file__).resolve().parent.parent
SQUARED = str(ROOT / "data" / "populations" / "squared.json")


def selfcause_cli(*args, timeout=300):
    """``python -m selfcause ARGS`` as a user runs it."""
    return subprocess.run([sys.executable, "-m", "selfcause", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


def one_error_line(capsys, args) -> str:
    assert main(list(args)) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize(("args", "line"), [
    (["simulate", "--lamda", "0.5"], "selfcause simulate: error: unknown flag --lamda; did you mean --lam?"),
    (["simulate", "--genome", SQUARED, "--clock", "--interference", "squared", "--lam", "0.5", "--duraton",
      "5", "--out", "x.csv"], "selfcause simulate: error: unknown flag --duraton; did you mean --duration?"),
    (["jobs", "submit", "--sede", "3"], "selfcause jobs: error: unknown flag --sede; did you mean --seed?"),
    (["robustness", "--intereference=own"],
     "selfcause robustness: error: unknown flag --intereference; did you mean --interference?"),
    (["census", "--frobnicate"],
     "selfcause census: error: unknown flag --frobnicate; see selfcause census --help"),
    (["simulat", "--clock"], "selfcause: error: unknown command simulat; did you mean simulate?"),
    (["jobs", "lsit"], "selfcause jobs: error: unknown command lsit; did you mean list?"),
    (["evolv"], "selfcause: error: unknown command evolv; did you mean evolve?"),
], ids=["flag", "flag-among-good-ones", "subcommand-flag", "flag=value", "no-close-flag", "command",
        "subcommand", "command-alone"])
def test_a_misspelled_flag_or_command_is_named_with_the_closest_one(capsys, args, line):
    assert one_error_line(capsys, args) == line


def test_abbreviated_flags_still_work_as_argparse_takes_them(tmp_path, capsys):
    out = tmp_path / "rb.json"
    assert main(["robustness", "--genom", SQUARED, "--interf", "own", "--dur", "2", "--out", str(out)]) == 0
    assert out.exists()


def test_serve_names_a_misspelled_flag_too():
    result = selfcause_cli("serve", "--prot", "9000", "--no-worker")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "selfcause serve: error: unknown flag --prot; did you mean --port?"]


def test_version_prints_the_package_version():
    result = selfcause_cli("--version")
    assert result.returncode == 0
    assert result.stdout == f"selfcause {selfcause.__version__}\n"


def test_serve_on_a_busy_port_fails_in_one_line_without_saying_open():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = selfcause_cli("serve", "--port", port, "--no-worker", timeout=600)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"selfcause serve: error: port {port} on 127.0.0.1 is in use (another app?); "
        "choose another with --port"]
    assert "open http" not in result.stdout
    assert "compiling" not in result.stdout  # refused before any work


def test_robustness_says_on_stderr_what_it_wrote(tmp_path, capsys):
    out = tmp_path / "rb.csv"
    assert main(["robustness", "--genome", SQUARED, "--interference", "own", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (f"selfcause robustness: wrote {out} (21 rows: 1 genome x 21 lam values, "
                            "12 clock lights, T = 20)\n")


def shortest_and_exact(text: str, value: float) -> bool:
    """Whether ``text`` reads back as ``value`` exactly and is Python's shortest spelling of it."""
    return float(text) == value and text == repr(value)


def test_robustness_csv_writes_lam_as_0_8_and_every_float_exactly(tmp_path):
    csv_out, json_out = tmp_path / "rb.csv", tmp_path / "rb.json"
    for out in (csv_out, json_out):
        assert main(["robustness", "--genome", SQUARED, "--interference", "own", "--out", str(out)]) == 0
    import json

    rows = json.loads(json_out.read_text())["rows"]
    written = list(csv.DictReader(io.StringIO(csv_out.read_text())))
    assert [r["lam"] for r in written][16] == "0.8"
    for text_row, row in zip(written, rows, strict=True):
        for key in ("lam", "fitness", "duration"):
            assert shortest_and_exact(text_row[key], row[key]), (key, text_row[key], row[key])


def test_simulate_csv_writes_times_as_0_07_not_0_070000000000000007(tmp_path):
    out = tmp_path / "run.csv"
    assert main(["simulate", "--genome", SQUARED, "--light", "1,2", "--interference", "squared", "--lam",
                 "0.8", "--duration", "0.1", "--out", str(out)]) == 0
    import pandas as pd

    from selfcause import load_genome, simulate

    run = simulate(load_genome(SQUARED), [(1.0, 2.0)], interference="squared", lam=0.8, duration=0.1)
    frame = run.to_frame()
    written = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [r["t"] for r in written][7] == "0.07"
    floats = [c for c in frame.columns if pd.api.types.is_float_dtype(frame[c])]
    for i, text_row in enumerate(written):
        for column in floats:
            assert shortest_and_exact(text_row[column], float(frame[column].iloc[i])), (column, i)


def test_a_sweep_summary_writes_lam_as_0_8(tmp_path):
    from selfcause.sweeps.runner import SUMMARY_COLUMNS, write_summary

    row = dict.fromkeys(SUMMARY_COLUMNS, "")
    row.update(run="sigmoid-lam0.8-T10-s1", interference="sigmoid", lam=0.8, duration=10.0, seed=1,
               generations=5, generations_done=5, best_fitness=1 / 3, median_fitness=2 / 3, status="done",
               seconds=0.1)
    write_summary(str(tmp_path), [row])
    (written,) = csv.DictReader(io.StringIO((tmp_path / "summary.csv").read_text()))
    assert written["lam"] == "0.8"
    assert shortest_and_exact(written["best_fitness"], 1 / 3)


def test_a_page_download_keeps_every_digit_and_no_more():
    import pandas as pd
    from pages_app import _app

    _app()
    from pages._protocol import send_frame

    frame = pd.DataFrame({"lam": [0.8], "fitness": [1 / 3], "t": [0.07]})
    (written,) = csv.DictReader(io.StringIO(send_frame(frame, "x", parquet=False)["content"]))
    for column in frame.columns:
        assert shortest_and_exact(written[column], float(frame[column].iloc[0])), column
