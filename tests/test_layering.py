"""Dependencies point one way: pages -> selfcause -> kernels; the library never imports dash."""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _imports(path: pathlib.Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            prefix = "." * node.level + (node.module or "")
            names.add(prefix)
            names.update(f"{prefix}.{alias.name}" for alias in node.names)
    return names


def test_the_library_never_imports_dash():
    for path in (ROOT / "selfcause").glob("*.py"):
        assert not any(n == "dash" or n.startswith("dash.") for n in _imports(path)), path.name


def test_pages_never_reach_into_the_kernels():
    for path in [*(ROOT / "pages").glob("*.py"), ROOT / "app.py"]:
        if path.exists():
            bad = [n for n in _imports(path) if "kernels" in n or "vmath" in n]
            assert not bad, (path.name, bad)


def test_importing_selfcause_and_its_help_stay_light():
    """`selfcause --help` must not pay for numba, pandas or dash."""
    code = ("import sys, selfcause, selfcause.cli; selfcause.cli.build_parser(); "
            "print(','.join(m for m in ('numba', 'pandas', 'dash') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""
