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


# --- the house: subpackages in layers ---------------------------------------------------------------

LAYERS = ("core", "kernels", "genomes", "model", "evolution", "analysis", "census", "figures", "library",
          "sweeps", "study", "queue", "lesson")
"""selfcause's subpackages from the bottom up: each may import only those before it (and itself).
Above them all: the top-level modules (notebook, host_allowlist) and then the cli."""

TOP = ("version",)  # nothing: the root package's only eager import is core.version
PACKAGE = ROOT / "selfcause"


def _module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(path): path for path in PACKAGE.rglob("*.py")}


def _resolved_imports(name: str, path: pathlib.Path) -> set[str]:
    """The selfcause modules ``name`` imports, anywhere in it (inside a function, under TYPE_CHECKING):
    a lazy import is a dependency all the same."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [f"{module}.{alias.name}" for alias in node.names] + [module]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
                break
    return found


def _layer(name: str) -> int:
    """The rank of a module's layer: its subpackage's index, the top-level modules above every
    subpackage, the cli above them, the root package (which only names things) at the very top."""
    parts = name.split(".")
    if len(parts) == 1:
        return len(LAYERS) + 2
    if parts[1] in LAYERS:
        return LAYERS.index(parts[1])
    return len(LAYERS) + (1 if parts[1] in ("cli", "__main__") else 0)


GRAPH = {name: _resolved_imports(name, path) for name, path in MODULES.items()}


def test_every_subpackage_is_a_layer_with_a_one_line_docstring():
    packages = sorted(p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists())
    assert set(packages) == {*LAYERS, "cli"}, packages
    for name in packages:
        doc = ast.get_docstring(ast.parse((PACKAGE / name / "__init__.py").read_text()))
        assert doc, name
        assert doc.splitlines()[0].endswith("."), name


def test_no_layer_imports_a_layer_above_it():
    upward = [f"{name} -> {dep}" for name, deps in GRAPH.items() for dep in deps
              if dep != "selfcause.core.version" and _layer(dep) > _layer(name)]
    assert not upward, upward


def test_no_import_circle_lazy_imports_included():
    state: dict[str, int] = {}  # 1 on the path, 2 done

    def visit(name: str, path: list[str]) -> None:
        if state.get(name) == 2:
            return
        assert state.get(name) != 1, " -> ".join([*path[path.index(name):], name])
        state[name] = 1
        for dep in sorted(GRAPH[name]):
            if dep != "selfcause":  # the root package only names things, lazily
                visit(dep, [*path, name])
        state[name] = 2

    for name in sorted(GRAPH):
        visit(name, [])


def test_the_rooms_stay_small():
    """At most 10 modules at the top level (besides __init__ and __main__), 12 in a subpackage, and
    no module over 400 lines in selfcause/ or pages/."""
    top = [p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__")]
    assert len(top) <= 10, top
    for package in PACKAGE.iterdir():
        if (package / "__init__.py").exists():
            inside = [p for p in package.glob("*.py") if p.stem not in ("__init__", "__main__")]
            assert len(inside) <= 12, (package.name, len(inside))
    long = {str(p.relative_to(ROOT)): n for p in [*PACKAGE.rglob("*.py"), *(ROOT / "pages").glob("*.py")]
            if (n := len(p.read_text().splitlines())) > 400}
    assert not long, long
