"""A small, safe formula language for scenario files.

Scenario files give disturbances, constraint bounds and initial deflections as
formula strings, for example ``0.2 + 0.01*sin(0.1*pi*t) + 0.02*sin(0.2*pi*t)``,
``0.02*sin(0.5*pi*x*t)`` or ``0.1*(exp(0.2*x) - 1)``.  This module turns such a
string into a :class:`Formula` that evaluates with numpy.  Nothing is ever passed
to ``eval``, ``exec``, ``compile`` or the :mod:`ast` module: the text is read by a
hand-written tokenizer and recursive-descent parser for the grammar below, so a
formula can only do arithmetic.

Grammar (Python's precedence and associativity)::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := primary ["**" unary]          # right-associative; -2**2 == -4
    primary := NUMBER | VARIABLE | "pi" | FUNCTION "(" expr ")" | "(" expr ")"

``NUMBER`` is an unsigned decimal such as ``3``, ``0.25``, ``.5``, ``1e-3`` or
``2.5E+2``; ``VARIABLE`` is one of the variables the caller allows (a subset of
``t`` and ``x``); ``FUNCTION`` is one of ``sin cos exp tanh sqrt abs``, called with
exactly one argument.  Inputs are limited to :data:`MAX_LENGTH` characters and
:data:`MAX_DEPTH` levels of nesting (parentheses, calls, unary signs and powers).

Every problem is reported as a one-line :class:`FormulaError` that names the
formula and the column, e.g.::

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

import math
import operator
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "MAX_DEPTH",
    "MAX_LENGTH",
    "FUNCTIONS",
    "VARIABLES",
    "Formula",
    "FormulaError",
    "constant",
    "parse_formula",
]

#: Longest accepted formula, in characters.
MAX_LENGTH = 1000
#: Deepest accepted nesting of parentheses, calls, unary signs and powers.
MAX_DEPTH = 50
#: Variable names a formula may use (each caller allows a subset).
VARIABLES: tuple[str, ...] = ("t", "x")
#: The functions of one argument, in the order listed in error messages.
FUNCTIONS: dict[str, Callable[[Any], Any]] = {
    "sin": np.sin,
    "cos": np.cos,
    "exp": np.exp,
    "tanh": np.tanh,
    "sqrt": np.sqrt,
    "abs": np.abs,
}
_CONSTANTS: dict[str, float] = {"pi": math.pi}
_BINARY: dict[str, Callable[[Any, Any], Any]] = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
    "/": operator.truediv,
}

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
        self.name = name
        self.column = column


# --------------------------------------------------------------------------- tree nodes


class Node:
    """Base class of the expression-tree nodes."""

    __slots__ = ()

    def variables(self) -> frozenset[str]:
        """Return the variable names used in this subtree."""
        raise NotImplementedError

    def compile(self) -> Evaluator:
        """Return a closure ``f(t, x)`` that evaluates this subtree with numpy.

        A subtree without variables is evaluated once, here, and becomes a
        constant.  Constants are numpy float64 scalars both here and at call time,
        so folding does not change a single bit of the result.
        """
        build = self._build()
        if isinstance(self, Number) or self.variables():
            return build
        with np.errstate(all="ignore"):
            value = build(None, None)
        return lambda t, x: value

    def _build(self) -> Evaluator:
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class Number(Node):
    """A numeric literal or the constant ``pi`` (``text`` is how it was written)."""

    value: float
    text: str

    def variables(self) -> frozenset[str]:
        return frozenset()

    def _build(self) -> Evaluator:
        # A numpy scalar, so that constant arithmetic follows numpy rules (inf/nan
        # instead of ZeroDivisionError, OverflowError or complex results).
        value = np.float64(self.value)
        return lambda t, x: value


@dataclass(frozen=True, slots=True)
class Variable(Node):
    """A reference to ``t`` or ``x``."""

    name: str

    def variables(self) -> frozenset[str]:
        return frozenset({self.name})

    def _build(self) -> Evaluator:
        if self.name == "t":
            return lambda t, x: t
        return lambda t, x: x


@dataclass(frozen=True, slots=True)
class Negate(Node):
    """Unary minus."""

    operand: Node

    def variables(self) -> frozenset[str]:
        return self.operand.variables()

    def _build(self) -> Evaluator:
        f = self.operand.compile()
        return lambda t, x: -f(t, x)


@dataclass(frozen=True, slots=True)
class Power(Node):
    """``base ** exponent``."""

    base: Node
    exponent: Node

    def variables(self) -> frozenset[str]:
        return self.base.variables() | self.exponent.variables()

    def _build(self) -> Evaluator:
        f, g = self.base.compile(), self.exponent.compile()
        return lambda t, x: f(t, x) ** g(t, x)


@dataclass(frozen=True, slots=True)
class Call(Node):
    """A call of one of :data:`FUNCTIONS` with one argument."""

    function: str
    argument: Node

    def variables(self) -> frozenset[str]:
        return self.argument.variables()

    def _build(self) -> Evaluator:
        fn, g = FUNCTIONS[self.function], self.argument.compile()
        return lambda t, x: fn(g(t, x))


@dataclass(frozen=True, slots=True)
class Chain(Node):
    """A left-associative chain ``first op1 a1 op2 a2 ...`` of ``+ -`` or of ``* /``.

    Chains are kept flat (not nested binary nodes) so that a long sum such as a
    Fourier series does not make the tree, and the evaluation recursion, deep.
    """

    first: Node
    rest: tuple[tuple[str, Node], ...]

    def variables(self) -> frozenset[str]:
        out = self.first.variables()
        for _, node in self.rest:
            out |= node.variables()
        return out

    def _build(self) -> Evaluator:
        # Fold a constant prefix (``0.1*pi*t`` -> ``0.314...*t``): left-associative,
        # so this is exactly what the unfolded chain computes first.
        first, rest = self.first, list(self.rest)
        n_const = 0
        if not first.variables():
            while n_const < len(rest) and not rest[n_const][1].variables():
                n_const += 1
        if 0 < n_const < len(rest):  # (an all-constant chain is folded by compile())
            first, rest = Chain(first, tuple(rest[:n_const])), rest[n_const:]
        f = first.compile()
        if not rest:
            return f
        ops = tuple((_BINARY[op], node.compile()) for op, node in rest)
        if len(ops) == 1:
            ((op, g),) = ops
            return lambda t, x: op(f(t, x), g(t, x))

        def run(t: Any, x: Any) -> Any:
            acc = f(t, x)
            for op, g in ops:
                acc = op(acc, g(t, x))
            return acc

        return run


# ---------------------------------------------------------------------------- tokenizer


class _Token(NamedTuple):
    kind: str  # "num", "name", "op", "end" or "bad"
    text: str  # source text (for "bad": the error message)
    pos: int  # 0-based offset in the source


_TOKEN_RE = re.compile(
    r"""
    (?P<ws>[ \t\r\n]+)
  | (?P<num>(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>\*\*|[-+*/()])
    """,
    re.VERBOSE,
)
_NUMBER_TAIL_RE = re.compile(r"[A-Za-z0-9_.]+")
_HINTS = {
    ".": "attribute access is not allowed",
    "[": "subscripts are not allowed",
    "]": "subscripts are not allowed",
    ",": "functions take exactly one argument",
    "'": "strings are not allowed",
    '"': "strings are not allowed",
    "=": "assignments and keyword arguments are not allowed",
    "^": "use '**' for powers",
}


def _tokenize(text: str) -> list[_Token]:
    """Split ``text`` into tokens.

    A lexical error becomes a ``"bad"`` token carrying its message, and ends the
    list, so that the parser reports problems in left-to-right order.
    """
    tokens: list[_Token] = []
    pos, n = 0, len(text)
    while pos < n:
        m = _TOKEN_RE.match(text, pos)
        if m is None:
            ch = text[pos]
            shown = repr(ch) if ch.isprintable() else f"{ch!r} (U+{ord(ch):04X})"
            hint = _HINTS.get(ch)
            msg = f"unexpected character {shown}" + (f" ({hint})" if hint else "")
            tokens.append(_Token("bad", msg, pos))
            return tokens
        kind = m.lastgroup
        assert kind is not None
        end = m.end()
        if kind == "num":
            tail = _NUMBER_TAIL_RE.match(text, end)
            if tail is not None:
                bad = text[pos : tail.end()]
                tokens.append(_Token("bad", f"malformed number {bad!r}", pos))
                return tokens
            if not math.isfinite(float(m.group())):
                tokens.append(_Token("bad", f"number {m.group()!r} is out of range", pos))
                return tokens
        if kind != "ws":
            tokens.append(_Token(kind, m.group(), pos))
        pos = end
    tokens.append(_Token("end", "", n))
    return tokens


# ------------------------------------------------------------------------------- parser


def _describe(tok: _Token) -> str:
    if tok.kind == "end":
        return "end of formula"
    if tok.kind == "num":
        return f"number {tok.text!r}"
    if tok.kind == "name":
        return f"name {tok.text!r}"
    return repr(tok.text)


class _Parser:
    """Recursive-descent parser over a token list; see the module grammar."""

    def __init__(self, tokens: list[_Token], allowed: frozenset[str], name: str):
        self.tokens = tokens
        self.i = 0
        self.depth = 0
        self.allowed = allowed
        self.name = name
        names = [v for v in VARIABLES if v in allowed] + list(_CONSTANTS) + list(FUNCTIONS)
        self.allowed_text = "allowed: " + ", ".join(names)

    # -- helpers
    def fail(self, problem: str, tok: _Token, hint: str | None = None) -> FormulaError:
        msg = f"formula {self.name!r}: {problem} at column {tok.pos + 1}"
        if hint:
            msg += f" ({hint})"
        return FormulaError(msg, name=self.name, column=tok.pos + 1)

    def peek(self) -> _Token:
        tok = self.tokens[self.i]
        if tok.kind == "bad":
            raise self.fail(tok.text, tok)
        return tok

    def advance(self) -> _Token:
        tok = self.peek()
        if tok.kind != "end":
            self.i += 1
        return tok

    def is_op(self, *ops: str) -> bool:
        tok = self.peek()
        return tok.kind == "op" and tok.text in ops

    # -- grammar
    def parse(self) -> Node:
        if self.peek().kind == "end":
            raise self.fail("empty formula", self.peek())
        node = self.expr()
        tok = self.peek()
        if tok.kind != "end":
            if tok.kind == "op" and tok.text == ")":
                raise self.fail("unmatched ')'", tok)
            raise self.fail(
                f"unexpected {_describe(tok)}", tok, "expected an operator or the end of formula"
            )
        return node

    def chain(self, ops: tuple[str, ...], operand: Callable[[], Node]) -> Node:
        first = operand()
        rest: list[tuple[str, Node]] = []
        while self.is_op(*ops):
            op = self.advance().text
            rest.append((op, operand()))
        return Chain(first, tuple(rest)) if rest else first

    def expr(self) -> Node:
        return self.chain(("+", "-"), self.term)

    def term(self) -> Node:
        return self.chain(("*", "/"), self.unary)

    def unary(self) -> Node:
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                raise self.fail(f"nesting deeper than {MAX_DEPTH} levels", self.peek())
            if self.is_op("-"):
                self.advance()
                return Negate(self.unary())
            if self.is_op("+"):
                self.advance()
                return self.unary()
            base = self.primary()
            if self.is_op("**"):
                self.advance()
                return Power(base, self.unary())
            return base
        finally:
            self.depth -= 1

    def expect_close(self, opener: _Token, what: str) -> None:
        tok = self.peek()
        if tok.kind == "op" and tok.text == ")":
            self.advance()
            return
        if tok.kind == "end":
            raise self.fail("missing ')'", tok, f"to close the '(' at column {opener.pos + 1}")
        raise self.fail(f"unexpected {_describe(tok)}", tok, f"expected ')' to close {what}")

    def primary(self) -> Node:
        tok = self.advance()
        if tok.kind == "num":
            return Number(float(tok.text), tok.text)
        if tok.kind == "name":
            word = tok.text
            if word in _CONSTANTS:
                return Number(_CONSTANTS[word], word)
            if word in self.allowed:
                return Variable(word)
            if word in FUNCTIONS:
                opener = self.peek()
                if not (opener.kind == "op" and opener.text == "("):
                    raise self.fail(
                        f"function {word!r} must be followed by '('", opener, self.allowed_text
                    )
                self.advance()
                arg = self.expr()
                self.expect_close(opener, f"the call of {word!r}, which takes one argument")
                return Call(word, arg)
            if word in VARIABLES:
                raise self.fail(
                    f"variable {word!r} is not allowed in this formula", tok, self.allowed_text
                )
            raise self.fail(f"unknown name {word!r}", tok, self.allowed_text)
        if tok.kind == "op" and tok.text == "(":
            node = self.expr()
            self.expect_close(tok, "the parenthesis")
            return node
        raise self.fail(f"unexpected {_describe(tok)}", tok, "expected a number, a name or '('")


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
    tree : Node
        The expression tree.
    variables_used : frozenset of str
        The variables the formula actually uses (a subset of ``variables``).
    """

    source: str
    variables: frozenset[str]
    name: str
    tree: Node = field(repr=False)
    variables_used: frozenset[str] = field(init=False, repr=False, compare=False)
    _evaluate: Evaluator = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        used = self.tree.variables()
        if not used <= self.variables:
            raise ValueError(f"tree uses {sorted(used)} but only {sorted(self.variables)} allowed")
        object.__setattr__(self, "variables_used", used)
        object.__setattr__(self, "_evaluate", self.tree.compile())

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
            raise TypeError(
                f"formula {self.name!r} does not take {var!r} "
                f"(variables: {', '.join(sorted(self.variables)) or 'none'})"
            )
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
                raise FormulaError(
                    f"formula {self.name!r}: cannot broadcast t (shape {tv.shape}) "
                    f"with x (shape {xv.shape})",
                    name=self.name,
                ) from None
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
        where = [
            f"{var}={float(np.broadcast_to(val, shape)[idx])!r}"
            for var, val in (("t", tv), ("x", xv))
            if val is not None
        ]
        at = f" at {', '.join(where)}" if where else ""
        if shape:
            at += f" (index {tuple(int(i) for i in idx)})"
        raise FormulaError(
            f"formula {self.name!r}: '{self.source}' evaluates to {float(full[idx])}{at}",
            name=self.name,
        )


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
        raise FormulaError(
            f"formula {name!r} must be a string, got {type(text).__name__}", name=name
        )
    if len(text) > MAX_LENGTH:
        raise FormulaError(
            f"formula {name!r} is too long ({len(text)} characters; at most {MAX_LENGTH})",
            name=name,
        )
    tree = _Parser(_tokenize(text), allowed, name).parse()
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
