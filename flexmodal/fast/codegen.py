"""Generate the plain-arithmetic law kernels of the fast path from the SymPy laws.

Run ``python -m flexmodal.fast.codegen`` (``--check`` only compares) to rewrite
``flexmodal/fast/_generated_paper.py``.  The generated module holds one function per law of
the paper's observer and controller (eqs. 14, 24-26), for the Lyapunov channel (eqs. 28-30,
``V_channel``: the field part V3 of the result) and per paper disturbance (section 5), each a
straight-line sequence of float operations (common subexpressions hoisted) that numba
compiles in nopython mode.  The simulation never imports this generator, hence never SymPy.

The only place that knows where the law expressions live is :func:`law_expressions`: it calls
the paper plug-in's laws (:mod:`flexmodal.controllers.paper_laws`, the functions the numpy path
runs) with the SymPy backend, so the compiled laws are the laws that run and are proven.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["law_expressions", "disturbance_expressions", "staged_expressions", "STAGED", "generate",
           "GENERATED", "main"]

#: The committed generated module.
GENERATED = Path(__file__).with_name("_generated_paper.py")


def law_expressions() -> dict[str, tuple[tuple[sp.Symbol, ...], sp.Expr]]:
    """The paper's laws as ``name -> (argument symbols, expression)``: the one dependency on their source.

    The expressions are the paper plug-in's single definition
    (:mod:`flexmodal.controllers.paper_laws`, the functions ``PaperController`` runs with the numpy
    backend) called with :func:`flexmodal.backends.sympy_backend`.  Argument names and order are
    the generated functions' (SI units, as in :mod:`flexmodal.derivation.laws`).
    """
    from flexmodal.backends import sympy_backend
    from flexmodal.controllers import paper_laws as law

    xp = sympy_backend()
    S = sp.symbols
    out: dict[str, tuple[tuple[sp.Symbol, ...], sp.Expr]] = {}
    a = S("theta theta_dot w_xx0 d0_hat theta_d I_h EI mu1 mu2 B1", real=True)
    out["u0"] = (a, law.hub_torque(xp, *a))
    a = S("w_L w_t_L w_xxxL theta_dd dL_hat m L EI mu3 mu4 B2", real=True)
    out["uL"] = (a, law.tip_force(xp, *a))
    a = S("x w w_t w_xxxx theta_dd d_hat rho EI mu5 mu6 B3", real=True)
    out["u"] = (a, law.field_force(xp, *a))
    w_xx0, u0, d0_hat, EI, k1 = a = S("w_xx0 u0 d0_hat EI k1", real=True)
    out["phi0_dot"] = (a, law.observer_rate(k1, EI * w_xx0, u0, d0_hat))
    w_xxxL, uL, dL_hat, EI, k2 = a = S("w_xxxL uL dL_hat EI k2", real=True)
    out["phiL_dot"] = (a, law.observer_rate(k2, EI * w_xxxL, uL, dL_hat))
    w_xxxx, u, d_hat, EI, k3 = a = S("w_xxxx u d_hat EI k3", real=True)
    out["phi_dot"] = (a, law.observer_rate(k3, -EI * w_xxxx, u, d_hat))
    phi0, theta_dot, I_h, k1 = a = S("phi0 theta_dot I_h k1", real=True)
    out["d0_hat"] = (a, law.observer_estimate(phi0, k1, I_h, theta_dot))
    phiL, theta_dot, w_t_L, L, m, k2 = a = S("phiL theta_dot w_t_L L m k2", real=True)
    out["dL_hat"] = (a, law.observer_estimate(phiL, k2, m, L * theta_dot + w_t_L))
    phi, x, theta_dot, w_t, rho, k3 = a = S("phi x theta_dot w_t rho k3", real=True)
    out["d_hat"] = (a, law.observer_estimate(phi, k3, rho, x * theta_dot + w_t))
    w_xx0, u0, d0_hat, EI, I_h = a = S("w_xx0 u0 d0_hat EI I_h", real=True)
    out["theta_dd_hat"] = (a, law.theta_ddot_estimate(EI, w_xx0, u0, d0_hat, I_h))
    a = S("e e_dot inertia B", real=True)
    out["V_channel"] = (a, law.lyapunov_channel(xp, *a))
    return out


def disturbance_expressions() -> dict[str, tuple[tuple[sp.Symbol, ...], sp.Expr]]:
    """The paper's disturbances (section 5) from their formula text in :mod:`flexmodal.disturbances`."""
    from flexmodal.disturbances import paper_disturbances

    src = paper_disturbances().sources
    t, x = sp.symbols("t x", real=True)
    loc = {"t": t, "x": x, "pi": sp.pi}
    return {"paper_d0": ((t,), sp.sympify(src["d0"], locals=loc)),
            "paper_dL": ((t,), sp.sympify(src["dL"], locals=loc)),
            "paper_d": ((x, t), sp.sympify(src["d"], locals=loc))}


#: The per-node functions the kernels evaluate in stages, and the function taken out of each:
#: ``<name>_<f>_arg`` gives the argument of its one call of ``f``, ``<name>_from_<f>`` the value given
#: ``f`` of it, so that the kernels apply ``f`` to all nodes at once (:mod:`flexmodal.fast.vmath`).
STAGED = (("u", "log"), ("V_channel", "log"), ("paper_d", "sin"))


def staged_expressions(exprs: dict[str, tuple[tuple[sp.Symbol, ...], sp.Expr]]
                       ) -> dict[str, tuple[tuple[sp.Symbol, ...], sp.Expr]]:
    """``<name>_<f>_arg`` and ``<name>_from_<f>`` for each :data:`STAGED` entry found in ``exprs``.

    The expression must hold exactly one call of ``f``; ``<name>_from_<f>`` is the expression with
    that call replaced by the argument ``<f>_value`` (appended to the arguments), so
    ``<name>_from_<f>(..., f(<name>_<f>_arg(...)))`` is the law (checked symbolically here).
    """
    out: dict[str, tuple[tuple[sp.Symbol, ...], sp.Expr]] = {}
    for name, fname in STAGED:
        if name not in exprs:
            continue
        args, expr = exprs[name]
        func = getattr(sp, fname)
        calls = list(expr.atoms(func))
        if len(calls) != 1:
            raise ValueError(f"staged {name}: expected one call of {fname}, found {len(calls)}")
        (call,) = calls
        value = sp.Symbol(f"{fname}_value", real=True)
        rest = expr.xreplace({call: value})
        if rest.atoms(func) or sp.simplify(rest.xreplace({value: call}) - expr) != 0:
            raise ValueError(f"staged {name}: the {fname} call does not separate")
        out[f"{name}_{fname}_arg"] = (args, call.args[0])
        out[f"{name}_from_{fname}"] = ((*args, value), rest)
    return out


class _Printer(PythonCodePrinter):
    """Python source with ``math.`` functions and float literals (no SymPy, no numpy)."""

    def _print_Rational(self, expr):
        return repr(float(expr))

    def _print_Integer(self, expr):
        return repr(float(expr))

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.args
        if exp.is_Integer and 1 < abs(int(exp)) <= 4:
            b = self.parenthesize(base, 100)  # always parenthesised
            prod = "*".join([f"({self._print(base)})" if not base.is_Symbol else b] * abs(int(exp)))
            return prod if exp > 0 else f"1.0/({prod})"
        if exp == -1:
            return f"1.0/{self.parenthesize(base, 100)}"
        return super()._print_Pow(expr, rational=rational)


def _function_source(name: str, args: tuple[sp.Symbol, ...], expr: sp.Expr, doc: str) -> str:
    printer = _Printer({"fully_qualified_modules": True})
    subs, (red,) = sp.cse([expr], symbols=sp.numbered_symbols("c"), optimizations=None)
    lines = [f"def {name}({', '.join(str(a) for a in args)}):", f'    """{doc}"""']
    for sym, sub in subs:
        lines.append(f"    {sym} = {printer.doprint(sub)}")
    lines.append(f"    return {printer.doprint(red)}")
    return "\n".join(lines)


_HEADER = '''# ruff: noqa: E501
"""GENERATED by ``python -m flexmodal.fast.codegen`` from flexmodal/controllers/paper_laws.py: do not edit.

Plain float arithmetic (``math`` only) for numba's nopython mode; one function per law of the
paper's observer and controller (eqs. 14, 24-26), for the Lyapunov channel (eqs. 28-30) and per
paper disturbance (section 5), then the per-node ones in two stages around their one
transcendental call (``STAGED`` in the generator).  The laws are the paper plug-in's, called
with the SymPy backend; ``tests/test_fast_path.py`` checks that this file equals a fresh
generation.
"""

import math

__all__ = {names!r}
'''


def generate() -> str:
    """The source text of ``_generated_paper.py``."""
    parts = []
    names = []
    laws, dists = law_expressions(), disturbance_expressions()
    for group, label in ((laws, "law"), (dists, "disturbance")):
        for name, (args, expr) in group.items():
            names.append(name)
            parts.append(_function_source(name, args, expr, f"The {label} ``{name}`` (SI units)."))
    staged = staged_expressions({**laws, **dists})
    for base, f in STAGED:
        for name, doc in ((f"{base}_{f}_arg", f"The argument of the one ``{f}`` in ``{base}`` (SI units)."),
                          (f"{base}_from_{f}", f"``{base}`` given ``{f}`` of that argument (SI units).")):
            names.append(name)
            parts.append(_function_source(name, *staged[name], doc))
    return _HEADER.format(names=tuple(names)) + "\n\n" + "\n\n\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` compare) the generated module; exit 1 if ``--check`` finds it stale."""
    ap = argparse.ArgumentParser(prog="python -m flexmodal.fast.codegen", description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare with the committed file")
    args = ap.parse_args(argv)
    text = generate()
    if args.check:
        same = GENERATED.exists() and GENERATED.read_text() == text
        print(f"{GENERATED.name}: {'current' if same else 'STALE: regenerate'}")
        return 0 if same else 1
    GENERATED.write_text(text)
    print(f"wrote {GENERATED}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
