"""A small, safe formula language for scenario files.

Scenario files give disturbances, constraint bounds and initial deflections as formula strings,
for example ``0.2 + 0.01*sin(0.1*pi*t) + 0.02*sin(0.2*pi*t)``, ``0.02*sin(0.5*pi*x*t)`` or
``0.1*(exp(0.2*x) - 1)``.  This module turns such a string into a :class:`Formula` that
evaluates with numpy, vectorised over ``t`` and ``x``.

The text is parsed by Python's own parser, ``ast.parse(text, mode="eval")``, which builds a
syntax tree and executes nothing; nothing is ever passed to ``eval``, ``exec`` or ``compile``.
The tree is then checked against a whitelist: numbers (plain decimals such as ``3``, ``0.25``,
``.5``, ``1e-3``; finite), the variables the caller allows (a subset of ``t`` and ``x``), ``pi``,
the operators ``+ - * / **`` (binary and unary ``+ -``) and the functions ``sin cos exp tanh
sqrt abs`` called with exactly one argument.  Anything else is refused.  Precedence and
associativity are Python's (``-2**2 == -4``, ``2**3**2 == 512``).  Inputs are limited to
:data:`MAX_LENGTH` characters and :data:`MAX_DEPTH` levels of nesting (parentheses, calls,
unary signs and powers).

Every problem is reported as a one-line :class:`FormulaError` that names the formula and the
column, e.g.::

    formula 'd0': unknown name '__import__' at column 1 (allowed: t, pi, sin, cos, exp,
    tanh, sqrt, abs)

Examples
--------
>>> import numpy as np
>>> d = parse_formula("0.02*sin(0.5*pi*x*t)", variables=("t", "x"), name="d")
>>> d(t=1.0, x=np.array([0.0, 1.0])).round(6).tolist()
[0.0, 0.02]
"""

from __future__ import annotations

import ast
import math
import operator
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["MAX_DEPTH", "MAX_LENGTH", "FUNCTIONS", "VARIABLES", "Formula", "FormulaError", "constant",
           "parse_formula"]

#: Longest accepted formula, in characters.
MAX_LENGTH = 1000
#: Deepest accepted nesting of parentheses, calls, unary signs and powers.
MAX_DEPTH = 50
#: Variable names a formula may use (each caller allows a subset).
VARIABLES: tuple[str, ...] = ("t", "x")
#: The functions of one argument, in the order listed in error messages.
FUNCTIONS: dict[str, Callable[[Any], Any]] = {"sin": np.sin, "cos": np.cos, "exp": np.exp, "tanh": np.tanh,
                                               "sqrt": np.sqrt, "abs": np.abs}
_CONSTANTS: dict[str, float] = {"pi": math.pi}

#: An evaluator built at parse time: ``f(t, x)`` with float64 arrays (or None if unused).
Evaluator = Callable[[Any, Any], Any]


class FormulaError(ValueError):
    """A formula that cannot be parsed or that evaluates to a non-finite value.

    Attributes
    ----------
    name : str
        The label of the formula (e.g. the scenario key).
    column : int or None
        1-based column of the problem in the source text, if it has one.
    """

    def __init__(self, message: str, *, name: str = "formula", column: int | None = None):
        super().__init__(message)
        self.name, self.column = name, column


# ------------------------------------------------------------- whitelist over Python's syntax tree

_NUMBER = re.compile(r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NUMBER_LIKE = re.compile(r"(?<![\w.])(?:[0-9]|\.[0-9])(?:[eE][+-](?=[0-9])|[\w.])*")
_TOKEN = re.compile(r"(?P<name>[A-Za-z_]\w*)|(?P<number>\.?[0-9][\w.]*)")
_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow}
_HINTS = {".": "attribute access is not allowed", "[": "subscripts are not allowed",
          ",": "functions take exactly one argument", "'": "strings are not allowed",
          '"': "strings are not allowed", "=": "assignments and keyword arguments are not allowed",
          "^": "use '**' for powers"}
_OPERAND = "expected a number, a name or '('"
_OPERATOR = "expected an operator or the end of formula"
_DEEP = f"nesting deeper than {MAX_DEPTH} levels"


class _Reject(Exception):  # noqa: N818  (internal, never escapes parse_formula)
    """A problem at a 1-based column (turned into a :class:`FormulaError`)."""

    def __init__(self, col: int, problem: str, hint: str | None = None) -> None:
        super().__init__(col, problem, hint)
        self.col, self.problem, self.hint = col, problem, hint


def _token(text: str, i: int, names: str = "") -> _Reject:
    """The one message builder: what stands at index ``i`` where the grammar does not allow it."""
    before = text[:i].rstrip()
    operand = not before or not (before[-1].isalnum() or before[-1] in "._)")
    hint = _OPERAND if operand else _OPERATOR
    m = _TOKEN.match(text, i)
    if m and m.group("name"):
        return _Reject(i + 1, f"unknown name {m.group()!r}", names) if operand else \
            _Reject(i + 1, f"unexpected name {m.group()!r}", _OPERATOR)
    if m:
        return _Reject(i + 1, f"unexpected number {m.group()!r}", hint)
    ch = text[i]
    if ch in "+-*/()":
        return _Reject(i + 1, f"unexpected {ch!r}", hint)
    shown = repr(ch) if ch.isprintable() else f"{ch!r} (U+{ord(ch):04X})"
    return _Reject(i + 1, f"unexpected character {shown}" + (f" ({_HINTS[ch]})" if ch in _HINTS else ""))


def _parse_tree(text: str, names: str = "") -> ast.expr:
    """Python's syntax tree of ``text`` (``ast.parse``: builds a tree, executes nothing), after checks
    of the raw text: characters, number literals, parentheses (balance and depth)."""
    for i, ch in enumerate(text):
        if not (ch.isascii() and (ch.isprintable() or ch in " \t\r\n")):
            raise _token(text, i)
    for m in _NUMBER_LIKE.finditer(text):
        if not _NUMBER.fullmatch(m.group()):
            raise _Reject(m.start() + 1, f"malformed number {m.group()!r}")
    opened: list[int] = []
    for i, ch in enumerate(text):
        if ch == "(" and len(opened) + 1 >= MAX_DEPTH:
            raise _Reject(i + 1, _DEEP)
        if ch == ")" and not opened:
            raise _Reject(i + 1, "unmatched ')'")
        opened += [i] if ch == "(" else []
        del opened[len(opened) - (ch == ")"):]
    if opened:
        raise _Reject(len(text) + 1, "missing ')'", f"to close the '(' at column {opened[-1] + 1}")
    if not text.strip():
        raise _Reject(len(text) + 1, "empty formula")
    lead = len(text) - len(text.lstrip())
    try:  # one line (tabs and newlines are blanks), without the leading blanks
        tree = ast.parse(text.translate(str.maketrans("\t\r\n", "   "))[lead:], mode="eval").body
    except SyntaxError as exc:
        off = exc.offset + lead if exc.offset else 0
        if not 1 <= off <= len(text):
            raise _Reject(len(text) + 1, "unexpected end of formula", _OPERAND) from None
        fn = re.search(r"[A-Za-z_]\w*$", text[: off - 1].rstrip())
        if fn and fn.group() in FUNCTIONS:
            raise _Reject(off, f"function {fn.group()!r} must be followed by '('") from None
        raise _token(text, off - 1, names) from None
    for node in ast.walk(tree):  # columns in ``text``
        if hasattr(node, "col_offset"):
            node.col_offset, node.end_col_offset = node.col_offset + lead, node.end_col_offset + lead
    return tree


def _check(node: ast.AST, text: str, allowed: frozenset[str], names: str, level: int = 0) -> list[_Reject]:
    """Every problem of the tree outside the whitelist (the caller reports the leftmost)."""
    if level >= MAX_DEPTH:
        return [_Reject(node.col_offset + 1, _DEEP)]
    after = lambda child, ch=None: (text.index(ch, child.end_col_offset) if ch else  # noqa: E731
                                    re.compile(r"[\s)]*").match(text, child.end_col_offset).end())
    if isinstance(node, ast.Constant):
        seg = text[node.col_offset:node.end_col_offset]
        if not _NUMBER.fullmatch(seg):
            return [_token(text, node.col_offset, names)]
        ok = math.isfinite(float(seg))
        return [] if ok else [_Reject(node.col_offset + 1, f"number {seg!r} is out of range")]
    if isinstance(node, ast.Name):
        if node.id in FUNCTIONS:
            return [_Reject(node.end_col_offset + 1, f"function {node.id!r} must be followed by '('", names)]
        if node.id in allowed or node.id in _CONSTANTS:
            return []
        what = f"variable {node.id!r} is not allowed in this formula" if node.id in VARIABLES else \
            f"unknown name {node.id!r}"
        return [_Reject(node.col_offset + 1, what, names)]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.UAdd | ast.USub):
        return _check(node.operand, text, allowed, names, level + 1)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return (_check(node.left, text, allowed, names, level)
                + _check(node.right, text, allowed, names, level + isinstance(node.op, ast.Pow)))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        if node.keywords:
            return [_token(text, text.index("=", node.keywords[0].col_offset))]
        if len(node.args) != 1:
            return [_token(text, after(node.args[0], ",") if node.args else node.end_col_offset - 1)]
        return _check(node.args[0], text, allowed, names, level + 1)
    if isinstance(node, ast.Call | ast.Attribute | ast.Subscript):  # report the '(' '.' '[' and the left part
        child = node.func if isinstance(node, ast.Call) else node.value
        ch = "(" if isinstance(node, ast.Call) else "." if isinstance(node, ast.Attribute) else "["
        r = _token(text, after(child, ch))
        if ch == "(" and isinstance(child, ast.Name):
            r.hint = f"{child.id!r} is not a function"
        return [r] + _check(child, text, allowed, names, level)
    if isinstance(node, ast.Tuple):
        return [_token(text, after(node.elts[0], ",") if node.elts else node.end_col_offset - 1)]
    if isinstance(node, ast.BinOp | ast.Compare | ast.BoolOp | ast.IfExp | ast.NamedExpr):  # what follows
        left = (node.values[0] if isinstance(node, ast.BoolOp) else node.body if isinstance(node, ast.IfExp)
                else node.target if isinstance(node, ast.NamedExpr) else node.left)  # the left part
        floor = isinstance(node, ast.BinOp) and isinstance(node.op, ast.FloorDiv)  # '//': the second '/'
        return [_token(text, after(left) + floor, names)]
    return [_token(text, node.col_offset, names)]  # lambda, lists, sets, dicts, comprehensions, ...


def _compile(node: ast.expr, text: str) -> tuple[Evaluator, frozenset[str]]:
    """A closure ``f(t, x)`` for a checked tree, and the variables used.  A subtree without variables
    is evaluated once here (the same numpy float64 operations, so not a bit changes)."""
    if isinstance(node, ast.Name) and node.id in VARIABLES:
        return ((lambda t, x: t) if node.id == "t" else (lambda t, x: x)), frozenset({node.id})
    if isinstance(node, ast.Name | ast.Constant):
        value = np.float64(_CONSTANTS[node.id] if isinstance(node, ast.Name) else
                           float(text[node.col_offset:node.end_col_offset]))
        return (lambda t, x: value), frozenset()
    if isinstance(node, ast.UnaryOp):
        f, used = _compile(node.operand, text)
        ev = f if isinstance(node.op, ast.UAdd) else (lambda t, x: -f(t, x))
    elif isinstance(node, ast.Call):
        fn, (f, used) = FUNCTIONS[node.func.id], _compile(node.args[0], text)
        ev = lambda t, x: fn(f(t, x))  # noqa: E731
    else:
        op, (f, u), (g, used) = _BINARY[type(node.op)], _compile(node.left, text), _compile(node.right, text)
        used |= u
        ev = lambda t, x: op(f(t, x), g(t, x))  # noqa: E731
    if used:
        return ev, used
    with np.errstate(all="ignore"):
        value = ev(None, None)
    return (lambda t, x: value), used


# ------------------------------------------------------------------------------ Formula


def _check_variables(variables: Iterable[str]) -> frozenset[str]:
    if isinstance(variables, str):  # a lone string is one name, not its characters
        variables = (variables,)
    out = frozenset(variables)
    unknown = sorted(v for v in out if v not in VARIABLES)
    if unknown:
        raise ValueError(f"unknown formula variable(s) {unknown}; choose from {list(VARIABLES)}")
    return out


@dataclass(frozen=True)
class Formula:
    """A parsed formula, evaluated with numpy by closures built once at parse time.

    Create one with :func:`parse_formula` (or :func:`constant`).

    Attributes
    ----------
    source : str
        The formula text, as given.
    variables : frozenset of str
        The variables the formula may use, and that every call must supply.
    name : str
        Label used in error messages (e.g. the scenario key ``"d0"``).
    tree : ast.expr
        Python's syntax tree of the formula (checked against the whitelist).
    variables_used : frozenset of str
        The variables the formula actually uses (a subset of ``variables``).
    """

    source: str
    variables: frozenset[str]
    name: str
    tree: ast.expr = field(repr=False, compare=False)
    variables_used: frozenset[str] = field(init=False, repr=False, compare=False)
    _evaluate: Evaluator = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        evaluate, used = _compile(self.tree, self.source)
        if not used <= self.variables:
            raise ValueError(f"tree uses {sorted(used)} but only {sorted(self.variables)} allowed")
        object.__setattr__(self, "variables_used", used)
        object.__setattr__(self, "_evaluate", evaluate)

    def __str__(self) -> str:
        return self.source

    def __reduce__(self) -> tuple[Any, ...]:
        # Closures do not pickle; re-parse instead (e.g. for multiprocessing sweeps).
        return (parse_formula, (self.source, tuple(sorted(self.variables)), self.name))

    @property
    def is_constant(self) -> bool:
        """True if the formula uses no variable."""
        return not self.variables_used

    def _arg(self, var: str, value: Any) -> np.float64 | np.ndarray | None:
        if var in self.variables:
            if value is None:
                raise TypeError(f"formula {self.name!r} needs a value for {var!r}")
            if isinstance(value, float | int):  # fast path: a numpy scalar, not a 0-d array
                # (np.float64, not float: Python floats raise on 1/0 and go complex on
                # (-8)**(1/3), numpy scalars give inf/nan, which are then reported.)
                return np.float64(value)
            return np.asarray(value, dtype=np.float64)
        if value is not None:
            raise TypeError(f"formula {self.name!r} does not take {var!r} "
                            f"(variables: {', '.join(sorted(self.variables)) or 'none'})")
        return None

    def __call__(self, *, t: Any = None, x: Any = None) -> np.ndarray:
        """Evaluate at ``t`` and/or ``x`` (each a scalar or array; they broadcast).

        Parameters
        ----------
        t, x : float or array_like
            Values of the variables; exactly the variables in :attr:`variables`
            must be given.

        Returns
        -------
        ndarray of float64
            A new array with the broadcast shape of the inputs (0-d for scalars),
            even when the formula does not use every variable.

        Raises
        ------
        FormulaError
            If the inputs do not broadcast, or the result has a NaN or infinity;
            the message names the first offending point.
        TypeError
            If a variable is missing or not allowed.
        """
        tv, xv = self._arg("t", t), self._arg("x", x)
        t_arr, x_arr = isinstance(tv, np.ndarray), isinstance(xv, np.ndarray)
        if not (t_arr or x_arr):  # scalars (or unused): float arithmetic, cheap checks
            with np.errstate(all="ignore"):
                value = self._evaluate(tv, xv)
            if not math.isfinite(value):
                self._raise_non_finite(np.asarray(value, dtype=np.float64), (), tv, xv)
            return np.asarray(value, dtype=np.float64)
        if not (t_arr and x_arr):
            shape = (tv if t_arr else xv).shape
        else:
            try:
                shape = np.broadcast_shapes(tv.shape, xv.shape)
            except ValueError:
                raise FormulaError(f"formula {self.name!r}: cannot broadcast t (shape {tv.shape}) "
                                   f"with x (shape {xv.shape})", name=self.name) from None
        with np.errstate(all="ignore"):
            out = np.asarray(self._evaluate(tv, xv), dtype=np.float64)
        if not np.isfinite(out).all():
            self._raise_non_finite(out, shape, tv, xv)
        if out.shape != shape or out is tv or out is xv:
            out = np.array(np.broadcast_to(out, shape))
        return out

    def _raise_non_finite(self, out: np.ndarray, shape: tuple[int, ...], tv: Any, xv: Any) -> None:
        full = np.broadcast_to(out, shape)
        flat = int(np.flatnonzero(~np.isfinite(full))[0])
        idx = np.unravel_index(flat, shape) if shape else ()
        where = [f"{var}={float(np.broadcast_to(val, shape)[idx])!r}" for var, val in (("t", tv), ("x", xv))
                 if val is not None]
        at = f" at {', '.join(where)}" if where else ""
        if shape:
            at += f" (index {tuple(int(i) for i in idx)})"
        raise FormulaError(f"formula {self.name!r}: '{self.source}' evaluates to {float(full[idx])}{at}",
                           name=self.name)


def parse_formula(text: str, variables: Iterable[str], name: str = "formula") -> Formula:
    """Parse ``text`` into a :class:`Formula` over the given variables.

    Parameters
    ----------
    text : str
        The formula, e.g. ``"0.1*(exp(0.2*x) - 1)"``.
    variables : iterable of str
        The variables the formula may use: a subset of ``{"t", "x"}``.  A single
        string is taken as one variable name.
    name : str, optional
        Label for error messages, typically the scenario key.

    Returns
    -------
    Formula

    Raises
    ------
    FormulaError
        If the text is not a string, too long, too deeply nested, or not in the
        grammar; or if a formula with no variable evaluates to NaN or infinity.
    ValueError
        If ``variables`` names something other than ``t`` and ``x``.
    """
    allowed = _check_variables(variables)
    if not isinstance(text, str):
        raise FormulaError(f"formula {name!r} must be a string, got {type(text).__name__}", name=name)
    if len(text) > MAX_LENGTH:
        raise FormulaError(f"formula {name!r} is too long ({len(text)} characters; at most {MAX_LENGTH})",
                           name=name)
    names = "allowed: " + ", ".join([v for v in VARIABLES if v in allowed] + [*_CONSTANTS, *FUNCTIONS])
    try:
        tree = _parse_tree(text, names)
        problems = _check(tree, text, allowed, names)
        if problems:
            raise min(problems, key=lambda p: p.col)
    except _Reject as r:
        msg = f"formula {name!r}: {r.problem} at column {r.col}" + (f" ({r.hint})" if r.hint else "")
        raise FormulaError(msg, name=name, column=r.col) from None
    formula = Formula(text, allowed, name, tree)
    if formula.is_constant:  # report a constant NaN or infinity now, not at the first call
        with np.errstate(all="ignore"):
            value = float(formula._evaluate(None, None))
        if not math.isfinite(value):
            raise FormulaError(f"formula {name!r}: '{text}' evaluates to {value}", name=name)
    return formula


def constant(value: float, variables: Iterable[str] = (), name: str = "formula") -> Formula:
    """Return a :class:`Formula` that is the number ``value`` everywhere.

    Useful when a scenario gives a plain number where a formula is allowed.

    Parameters
    ----------
    value : float
        A finite real number.
    variables : iterable of str, optional
        The variables the formula accepts (and ignores), as in :func:`parse_formula`.
    name : str, optional
        Label for error messages.

    Returns
    -------
    Formula
        Its source is ``repr(float(value))``, which parses back to exactly ``value``.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise FormulaError(f"formula {name!r} must be a number, got {value!r}", name=name)
    v = float(value)
    if not math.isfinite(v):
        raise FormulaError(f"formula {name!r} must be finite, got {v!r}", name=name)
    return parse_formula(repr(v), variables, name)
