"""A user's interference function ψ(m): parsed, never evaluated as Python, and tabulated for the kernels.

The expression is read with Python's ``ast`` and walked by a strict whitelist:
numbers, the motor value ``m``, + − × ÷ and ``**`` (with a constant exponent of at
most MAX_EXPONENT), unary minus and the functions abs exp log sqrt tanh sin cos min
max clip(x, lo, hi). Anything else (names, attributes, calls of other things,
subscripts, lambdas, comprehensions, strings, ...) is refused with one line that
quotes the offending part. The tree is evaluated by :func:`evaluate`, our own walker
over numpy arrays, whose exp, log, tanh, sin, cos and ** are selfcause.kernels.elementary's (the same
bits on every CPU, unlike numpy's SIMD versions; + − × ÷, abs, sqrt, min, max and clip are
exact IEEE operations). Its values must be finite and within [0, 1] for m in [−1, 1].

The cost of an expression is bounded: at most MAX_LENGTH characters, MAX_PARTS parts (numbers,
m, operations, calls) and MAX_DEPTH levels of nesting, no number beyond the largest double.

The kernels stay compiled once: ψ is tabulated on a uniform grid over [−1, 1] and
interpolated linearly (kernels.table_psi). The grid is refined (doubling) until the
interpolation is within TOLERANCE of the direct evaluation at three points inside
every grid interval; a function too steep for the finest grid is refused. The finest grid
has MAX_INTERVALS intervals, fewer for a long expression (intervals × parts at most
MAX_GRID_PARTS), and the grid is walked CHUNK points at a time, so a tabulation's time and
memory are bounded whatever the expression.
"""

from __future__ import annotations

import ast
import functools
import math
import sys

import numpy as np

TOLERANCE = 1e-6
"""Largest allowed |interpolated ψ − ψ| (checked at 3 points inside every grid interval)."""
MIN_INTERVALS = 2 ** 10
MAX_INTERVALS = 2 ** 21
"""Finest grid tried (2^21 + 1 values, 16 MB)."""
MAX_EXPONENT = 64
"""Largest |exponent| of ** (a constant): no huge powers."""
MAX_LENGTH = 400
"""Longest expression accepted (characters; the README's examples have 9 to 45)."""
MAX_PARTS = 200
"""Most parts (numbers, m, operations and calls: the nodes the walker evaluates) accepted."""
MAX_DEPTH = 100
"""Deepest nesting accepted (m alone is 1, tanh(20*(abs(m) - 0.3)) is 5; a + b + c nests too: 3)."""
MAX_GRID_PARTS = 2 ** 25
"""Grid intervals times parts of the finest grid tried: 2^21 intervals for up to 16 parts, 2^17 for
200 (so a tabulation evaluates at most 8 × 2^25 parts at points, over all its grids)."""
CHUNK = 2 ** 15
"""Points per walk of the tree: the memory of one tabulation is its table plus depth × CHUNK numbers."""
FUNCTIONS = {"abs": 1, "exp": 1, "log": 1, "sqrt": 1, "tanh": 1, "sin": 1, "cos": 1, "min": 2, "max": 2,
             "clip": 3}
"""name: number of arguments (min and max: at least 2)."""
_ELEMENTARY = ("exp", "log", "tanh", "sin", "cos")
"""The functions selfcause.kernels.elementary computes (the others are exact in numpy)."""
ALLOWED = "numbers, m, + - * / **, abs exp log sqrt tanh sin cos min max clip"
_BINARY = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide, ast.Pow: None}


class PsiError(ValueError):
    """A refused expression: one line that names the offending part."""


def _part(text: str, node: ast.AST) -> str:
    segment = ast.get_source_segment(text, node) or type(node).__name__
    return segment if len(segment) <= 40 else segment[:37] + "..."


def _refuse(text: str, node: ast.AST, why: str) -> PsiError:
    return PsiError(f"psi: {why} in {_part(text, node)!r} (allowed: {ALLOWED})")


def _constant_value(node: ast.AST) -> float | None:
    """The value of a number or a negated number, else None."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner = _constant_value(node.operand)
        return None if inner is None else (-inner if isinstance(node.op, ast.USub) else inner)
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return float(node.value)
    return None


def _children(node: ast.AST) -> list:
    """The expressions inside node (a call's arguments, not the name it calls)."""
    if isinstance(node, ast.Call):
        return [*node.args, *(k.value for k in node.keywords)]
    return [child for child in ast.iter_child_nodes(node) if isinstance(child, ast.expr)]


def _measure(node: ast.AST) -> tuple[int, int]:
    """(parts, depth) of an expression, without recursion (it may be deeper than Python allows)."""
    parts, depth, stack = 0, 0, [(node, 1)]
    while stack:
        node, level = stack.pop()
        parts += 1
        depth = max(depth, level)
        stack.extend((child, level + 1) for child in _children(node))
    return parts, depth


def _check(text: str, node: ast.AST) -> None:
    if isinstance(node, ast.Constant):
        if type(node.value) not in (int, float):
            raise _refuse(text, node, "only numbers are allowed as constants")
        try:
            finite = math.isfinite(float(node.value))
        except OverflowError:  # an integer beyond the largest double
            finite = False
        if not finite:  # 1e400 reads as inf
            raise PsiError(f"psi: number too large: {_part(text, node)} (at most {sys.float_info.max:.4g})")
        return
    if isinstance(node, ast.Name):
        if node.id != "m":
            raise _refuse(text, node, f"unknown name {node.id!r}; the only variable is m")
        return
    if isinstance(node, ast.UnaryOp):
        if not isinstance(node.op, (ast.USub, ast.UAdd)):
            raise _refuse(text, node, "only unary minus is allowed")
        _check(text, node.operand)
        return
    if isinstance(node, ast.BinOp):
        if type(node.op) not in _BINARY:
            raise _refuse(text, node, "only + - * / ** are allowed")
        if isinstance(node.op, ast.Pow):
            _check(text, node.right)  # first: a number too large is refused as such
            exponent = _constant_value(node.right)
            if exponent is None:
                raise _refuse(text, node, "the exponent of ** must be a number")
            if abs(exponent) > MAX_EXPONENT:
                raise _refuse(text, node, f"exponents beyond ±{MAX_EXPONENT} are refused (huge powers)")
        _check(text, node.left)
        _check(text, node.right)
        return
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            raise _refuse(text, node, "only calls of abs exp log sqrt tanh sin cos min max clip are allowed")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise _refuse(text, node, "functions take plain arguments (no keywords, no *)")
        name = node.func.id
        arity = FUNCTIONS[name]
        if (name in ("min", "max") and len(node.args) < 2) or (name not in ("min", "max")
                                                                and len(node.args) != arity):
            want = ("at least 2 arguments" if name in ("min", "max")
                    else f"{arity} argument" + "s" * (arity > 1))
            raise _refuse(text, node, f"{name} takes {want}")
        for arg in node.args:
            _check(text, arg)
        return
    what = {ast.Attribute: "attribute access is not allowed", ast.Subscript: "subscripts are not allowed",
            ast.Lambda: "lambdas are not allowed", ast.ListComp: "comprehensions are not allowed",
            ast.GeneratorExp: "comprehensions are not allowed", ast.SetComp: "comprehensions are not allowed",
            ast.DictComp: "comprehensions are not allowed", ast.Compare: "comparisons are not allowed",
            ast.BoolOp: "and/or are not allowed", ast.IfExp: "if/else is not allowed"}
    raise _refuse(text, node, what.get(type(node), f"{type(node).__name__} is not allowed"))


EMPTY = "psi: enter an expression of m, e.g. 0.5*(1 + tanh(20*(abs(m) - 0.3)))"


@functools.lru_cache(maxsize=64)
def parse(text: str) -> ast.Expression:
    """The checked syntax tree of an expression (PsiError if it is not allowed)."""
    if not isinstance(text, str) or not text.strip():
        raise PsiError(EMPTY)
    source = text.strip()
    if len(source) > MAX_LENGTH:
        raise PsiError(f"psi: expression too long ({len(source)} characters; at most {MAX_LENGTH})")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise PsiError(f"psi: not a valid expression ({exc.msg} at character {exc.offset or 0})") from None
    except (RecursionError, MemoryError, ValueError):
        raise PsiError(f"psi: expression nested too deeply (at most {MAX_DEPTH} levels)") from None
    parts, depth = _measure(tree.body)
    if parts > MAX_PARTS:
        raise PsiError(f"psi: expression too large ({parts} parts; at most {MAX_PARTS})")
    if depth > MAX_DEPTH:
        raise PsiError(f"psi: expression nested too deeply ({depth} levels; at most {MAX_DEPTH})")
    _check(source, tree.body)
    return tree


def _eval(node: ast.AST, m: np.ndarray, text: str) -> np.ndarray:
    from selfcause.kernels import elementary

    if isinstance(node, ast.Constant):
        return np.full_like(m, float(node.value))
    if isinstance(node, ast.Name):  # only m passes the check
        return m
    if isinstance(node, ast.UnaryOp):
        value = _eval(node.operand, m, text)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp):
        left = _eval(node.left, m, text)
        if isinstance(node.op, ast.Pow):
            return elementary.power(left, _constant_value(node.right))
        return _BINARY[type(node.op)](left, _eval(node.right, m, text))
    name = node.func.id
    args = [_eval(a, m, text) for a in node.args]
    if name == "min":
        return functools.reduce(np.minimum, args)
    if name == "max":
        return functools.reduce(np.maximum, args)
    if name == "clip":
        return np.minimum(np.maximum(args[0], args[1]), args[2])
    if name in ("sin", "cos"):
        beyond = np.abs(args[0]) > elementary.SINCOS_MAX
        if beyond.any():
            raise PsiError(f"psi: {name} of {args[0][beyond][0]:.6g} in {_part(text, node)!r} (at m = "
                           f"{m[beyond][0]:.6g}): sin and cos take arguments within "
                           f"±{elementary.SINCOS_MAX:g}")
    if name in _ELEMENTARY:
        return elementary.apply(name, args[0])
    return np.abs(args[0]) if name == "abs" else np.sqrt(args[0])


def _walk(tree: ast.Expression, m: np.ndarray, text: str) -> np.ndarray:
    """ψ at the points m (1-D float64), CHUNK points at a time (elementwise: the chunks do not matter)."""
    out = np.empty_like(m)
    with np.errstate(all="ignore"):
        for start in range(0, m.size, CHUNK):
            out[start:start + CHUNK] = _eval(tree.body, m[start:start + CHUNK], text)
    return out


def evaluate(text: str, m) -> np.ndarray:
    """ψ(m) of a checked expression at the values m (float64), by our own tree walker."""
    tree = parse(text)
    m = np.asarray(m, dtype=np.float64)
    return _walk(tree, np.ascontiguousarray(m).reshape(-1), text.strip()).reshape(m.shape)


def interpolate(table: np.ndarray, m) -> np.ndarray:
    """The kernels' linear interpolation (kernels.table_psi), in numpy, operation for operation."""
    m = np.asarray(m, dtype=np.float64)
    last = table.shape[0] - 1
    u = (m + 1.0) * (0.5 * last)
    j = np.minimum(np.maximum(u.astype(np.int64), 0), last - 1)
    f = u - j
    return table[j] + f * (table[j + 1] - table[j])


def _check_range(text: str, values: np.ndarray, m: np.ndarray) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        raise PsiError(f"psi: {text.strip()[:40]!r} is not finite at m = {m[bad][0]:.6g} (it must be finite "
                       "for every m in [-1, 1])")
    out = (values < 0.0) | (values > 1.0)
    if out.any():
        raise PsiError(f"psi: {text.strip()[:40]!r} is {values[out][0]:.6g} at m = {m[out][0]:.6g}; it must "
                       "stay within [0, 1] for every m in [-1, 1]")


def finest_intervals(parts: int) -> int:
    """The finest grid tried for an expression of this many parts (MAX_GRID_PARTS bounds its cost)."""
    intervals = MAX_INTERVALS
    while intervals > MIN_INTERVALS and intervals * parts > MAX_GRID_PARTS:
        intervals //= 2
    return intervals


def _grid(intervals: int) -> np.ndarray:
    """m_j = −1 + j·(2/M), j = 0..M, and m_M = 1 exactly (what np.linspace(−1, 1, M + 1) computes)."""
    grid = np.arange(intervals + 1, dtype=np.float64) * (2.0 / intervals) + -1.0
    grid[-1] = 1.0
    return grid


def _within_tolerance(tree: ast.Expression, text: str, table: np.ndarray, grid: np.ndarray) -> bool:
    """Whether the interpolated table is within TOLERANCE of ψ at 3 points inside every interval (the
    points checked a chunk at a time; the first chunk beyond it answers)."""
    offsets = (grid[1] - grid[0]) * np.array([0.25, 0.5, 0.75])
    intervals, step = grid.size - 1, CHUNK // 3
    for start in range(0, intervals, step):
        inside = (grid[start:min(intervals, start + step), None] + offsets).ravel()
        direct = _walk(tree, inside, text)
        _check_range(text, direct, inside)
        if not np.max(np.abs(interpolate(table, inside) - direct)) < TOLERANCE:
            return False
    return True


@functools.lru_cache(maxsize=16)
def tabulate(text: str) -> np.ndarray:
    """ψ on the coarsest uniform grid over [−1, 1] whose interpolation is within TOLERANCE (cached: do
    not write to it)."""
    tree = parse(text)
    text = text.strip()
    parts = _measure(tree.body)[0]
    finest = finest_intervals(parts)
    intervals = MIN_INTERVALS
    while True:
        grid = _grid(intervals)
        table = _walk(tree, grid, text)
        _check_range(text, table, grid)
        if _within_tolerance(tree, text, table, grid):
            return table  # writable: Numba compiles read-only arrays as another signature
        if intervals >= finest:
            grid_words = ("intervals" if finest == MAX_INTERVALS else
                          f"intervals (the finest grid for an expression of {parts} parts)")
            raise PsiError(f"psi: {text[:40]!r} changes too fast to tabulate within {TOLERANCE:g} on "
                           f"{finest} {grid_words}; make it smoother"
                           + (" or shorter" if finest < MAX_INTERVALS else ""))
        intervals *= 2


@functools.lru_cache(maxsize=256)
def _verdict(text: str) -> str:
    """'' if the expression is allowed and tabulates, else its refusal: remembered, so an expression
    refused after its whole tabulation costs it once, and a valid one stays known when its table has
    left tabulate's smaller cache."""
    try:
        tabulate(text)
    except PsiError as exc:
        return str(exc)
    return ""


def check(text: str) -> str:
    """The expression, stripped, if it is allowed and tabulates (PsiError otherwise)."""
    if not isinstance(text, str):
        raise PsiError(EMPTY)
    refusal = _verdict(text.strip())
    if refusal:
        raise PsiError(refusal)
    return text.strip()
