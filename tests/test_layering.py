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
    for path in (ROOT / "selfcause").rglob("*.py"):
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


def _cli_imports(path: pathlib.Path) -> set[str]:
    """The modules of selfcause/cli that ``path`` (a module of it) imports, the package as __init__."""
    inside = set()
    for name in _imports(path):
        if name.startswith("selfcause.cli"):
            name = "." + name[len("selfcause.cli"):]
        if name.startswith(".") and not name.startswith(".."):
            inside.add(name[1:].split(".")[0] or "__init__")
    return inside


def test_the_cli_package_has_no_import_circle():
    """Commands import the shared modules (common, progress), never each other or the package; the
    package imports the commands. So no circle, whatever the order of imports."""
    cli = ROOT / "selfcause" / "cli"
    modules = {path.stem: path for path in cli.glob("*.py")}
    assert {"__init__", "common", "progress"} <= set(modules)
    assert not list((ROOT / "selfcause").glob("cli_*.py")), "subcommands live in selfcause/cli/"
    graph = {name: (_cli_imports(path) & set(modules)) - {name} for name, path in modules.items()}
    shared = {"common", "progress"}
    for name, found in graph.items():
        if name == "__main__":
            continue
        if name in shared:
            assert not found - shared, (name, found)
        elif name != "__init__":
            assert found <= shared, (name, found - shared)

    def visit(name, path):
        assert name not in path, " -> ".join([*path, name])
        for nxt in graph[name]:
            visit(nxt, [*path, name])

    for name in graph:
        if name != "__main__":
            visit(name, [])
