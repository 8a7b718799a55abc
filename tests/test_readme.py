"""The README's first commands are what CI runs, and the examples it shows exist."""

from __future__ import annotations

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _first_block_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```bash\n(.*?)```", text, re.S).group(1)
    return [line for line in block.splitlines() if line.strip() and not line.startswith("#")]


def test_readme_opens_with_two_commands_and_ci_runs_the_second():
    commands = _first_block_commands()
    assert len(commands) == 2
    ci = [line for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if line.strip() and not line.startswith(("#", "set ", "cd "))]
    assert ci == [commands[1]]
    assert "pytest" in commands[1]
    assert ".[test]" in commands[1]
    # both pick their Python with env.sh first: the user's own, or the clone's .venv (PEP 668)
    assert commands[0] == ". ./env.sh && pip install -e . && python app.py"
    assert ". ./env.sh && pip install -q -e \".[test]\"" in commands[1]
    assert (ROOT / "env.sh").is_file()
    assert "/.venv/" in (ROOT / ".gitignore").read_text().splitlines()


def _python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_the_library_snippet_runs_and_its_comments_hold(tmp_path, monkeypatch):
    # the library section's snippet (the SLURM example needs a cluster and is not run here)
    (snippet,) = [block for block in _python_blocks() if "dask_jobqueue" not in block]
    monkeypatch.chdir(tmp_path)  # it must not depend on the working directory
    namespace: dict = {}
    exec(compile(snippet, "README.md", "exec"), namespace)  # the project's own README
    assert repr(namespace["ancestor"]) in snippet  # the printed line shown is the real one
    assert repr(namespace["run"]).startswith("Trajectories(12 lights x 5001 samples, squared λ=0.5 T=50")
    assert int((namespace["lesioned"].final_distance < 0.5).sum()) == 6
    assert namespace["run"].column("motor_left").shape == (12, 5001)
