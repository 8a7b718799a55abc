"""The example notebook runs top to bottom in a real Jupyter kernel and shows what its text says."""

from __future__ import annotations

import os
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK = ROOT / "examples" / "raincloud-and-lesion.ipynb"

pytestmark = pytest.mark.slow


def _text(cell) -> str:
    parts = []
    for output in cell.get("outputs", []):
        if output.get("output_type") == "stream":
            parts.append(output["text"])
        elif "data" in output and "text/plain" in output["data"]:
            parts.append(output["data"]["text/plain"])
    return "".join(parts)


@pytest.fixture(scope="module")
def executed():
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code"), \
        "commit the notebook without outputs"
    # The kernel imports this checkout's selfcause, whichever is installed.
    env_path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    os.environ["PYTHONPATH"], before = env_path, os.environ.get("PYTHONPATH")
    try:
        NotebookClient(notebook, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    finally:
        if before is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = before
    return [cell for cell in notebook.cells if cell.cell_type == "code"]


def test_the_notebook_is_a_dozen_cells_and_runs_without_errors(executed):
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    assert 10 <= len(notebook.cells) <= 14
    for cell in executed:
        assert not [o for o in cell.outputs if o.output_type == "error"], cell.source


def test_genomes_populations_and_runs_show_one_line_and_a_small_table(executed):
    genome_out = executed[0].outputs[-1]["data"]
    line = genome_out["text/plain"]
    assert line.startswith("Genome('ancestor-0', τ ")
    assert "\n" not in line
    assert len(line) < 120
    assert "<table>" in genome_out["text/html"]
    assert genome_out["text/html"].count("<tr>") == 11
    assert _text(executed[1]).startswith("Population(50 genomes, 'sigmoid-")
    run_out = executed[2].outputs[-1]["data"]
    assert run_out["text/plain"].startswith("Trajectories(12 lights x 5001 samples, sigmoid λ=0.5 T=50")
    assert run_out["text/html"].count("<tr>") == 13


def test_the_raincloud_and_the_arena_and_time_series_are_plotly_figures(executed):
    for index in (3, 6, 7):
        data = executed[index].outputs[-1]["data"]
        assert "application/vnd.plotly.v1+json" in data, executed[index].source
    raincloud = executed[3].outputs[-1]["data"]["application/vnd.plotly.v1+json"]
    names = {trace.get("name") for trace in raincloud["data"]}
    assert {"ancestor", "sigmoid"} <= names
    assert "ancestor: left motor median -0.9" in _text(executed[4])


def test_removing_the_left_interference_of_the_squared_solution_loses_half_the_lights(executed):
    text = _text(executed[5])
    assert "intact: 12 of 12 lights reached" in text
    assert "no left interference: 6 of 12 lights reached" in text
