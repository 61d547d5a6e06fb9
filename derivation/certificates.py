"""Sign certificates: ``lhs - budget == sum_i -(factor_i) * (base_i)^2`` with factors >= 0.

The identity is checked by expand/cancel (exact); each factor's sign is proven by SymPy's
assumption system after substituting the stated conditions by positive slack symbols
(``mu_b = gamma/4 + s``, ``B^2 = e^2 + g``, ``Lam > 0``).  When a certificate fails, the
checker searches a counterexample (:func:`derivation.instant.find_counterexample`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from .instant import find_counterexample, is_zero
from .lyapunov import Channel, excess
from .plant import PAPER_VALUES, P

__all__ = ["SignTerm", "Certificate", "prove_nonnegative", "channel_terms", "check_channel",
           "search_channel", "weakest_mu_b"]


@dataclass(frozen=True)
class SignTerm:
    """The term ``-factor * base**2``; ``why`` states the condition making factor >= 0."""

    factor: sp.Expr
    base: sp.Expr
    why: str

    @property
    def value(self) -> sp.Expr:
        """``-factor * base**2``."""
        return -self.factor * self.base**2


@dataclass(frozen=True)
class Certificate:
    """A checked decomposition ``lhs - budget == sum(terms)`` with every term <= 0."""

    lhs: sp.Expr
    budget: sp.Expr
    terms: tuple[SignTerm, ...]
    identity: bool
    signs: tuple[bool, ...]

    @property
    def holds(self) -> bool:
        """Identity exact and every factor proven >= 0."""
        return self.identity and all(self.signs)

    def text(self) -> str:
        """One-line rendering of the certificate."""
        parts = " ".join(f"- ({sp.sstr(t.factor)})*({sp.sstr(t.base)})**2" for t in self.terms)
        b = "" if self.budget == 0 else f" - ({sp.sstr(self.budget)})"
        signs = ", ".join(f"{t.why}: {'proven' if s else 'NOT proven'}"
                          for t, s in zip(self.terms, self.signs, strict=True))
        return (f"excess{b} == {parts}  [identity {'exact' if self.identity else 'FAILS'}; "
                f"signs: {signs}]")


def prove_nonnegative(factor: sp.Expr, ch: Channel) -> bool:
    """Prove ``factor >= 0`` given |e| < B, Lam > 0, mu_b >= gamma/4 (slack substitution)."""
    s = sp.Symbol("s_slack", nonnegative=True)
    g = sp.Symbol("g_slack", positive=True)
    f = factor
    if f.has(ch.mu_b):
        f = f.subs(ch.mu_b, ch.gamma / 4 + s)
    if f.has(ch.B):
        f = f.subs(ch.B, sp.sqrt(ch.e**2 + g))
    f = sp.factor(sp.cancel(f))
    return bool(f.is_nonnegative)


def channel_terms(ch: Channel) -> tuple[SignTerm, ...]:
    """The certificate of eq. (36) for one channel (corrected law, Assumption 3).

    With a = S Lam: ``excess = -(mu_b - gamma/4) a^2 - (1/gamma)(d~ - gamma a/2)^2
    - e^2/(2(B^2-e^2)) (e^2 + e'^2)``.
    """
    a = ch.S * ch.Lam
    r = ch.e**2 / (2 * (ch.B**2 - ch.e**2))
    return (
        SignTerm(ch.mu_b - ch.gamma / 4, a, f"{ch.mu_b} >= {ch.gamma}/4"),
        SignTerm(1 / ch.gamma, ch.d_tilde - ch.gamma * a / 2, f"{ch.gamma} > 0"),
        SignTerm(r, ch.e, f"|{ch.e}| < {ch.B}"),
        SignTerm(r, ch.e_dot, f"|{ch.e}| < {ch.B}"),
    )


def _samplers(expr: sp.Expr, ch: Channel) -> dict[sp.Symbol, object]:
    Bv = 0.3 if ch.B not in PAPER_VALUES else float(PAPER_VALUES[ch.B])
    out: dict[sp.Symbol, object] = {}
    for sym in sorted(expr.free_symbols, key=str):
        if sym == ch.e:
            out[sym] = lambda r, b=Bv: r.uniform(-0.95 * b, 0.95 * b)
        elif sym == P.x:
            out[sym] = lambda r: r.uniform(0.05, 1.0)
        else:
            out[sym] = lambda r: r.uniform(-2.0, 2.0)
    return out


def search_channel(expr: sp.Expr, ch: Channel, values: dict | None = None,
                   seed: int = 7) -> dict | None:
    """Look for a state where ``expr`` (an excess, Lam symbolic) is > 0.

    Unset parameters take the paper's values (:data:`PAPER_VALUES`); Lam is replaced by the
    true log so that only |e| < B states are tried.  Targeted candidates first: e = 0,
    e' = 1, d~ = c ln 2 on a grid (the direction where Young's inequality is tight).
    """
    vals = {**PAPER_VALUES, **(values or {})}
    f = expr.subs(ch.Lam, ch.lam_expr).subs(vals)
    f = f.subs(P.x, sp.Rational(1, 2)) if ch.name != "field" else f
    smp = _samplers(f, ch)
    base = {sym: 0.0 for sym in smp}
    if P.x in base:
        base[P.x] = 0.5
    Bv = float(vals.get(ch.B, PAPER_VALUES[ch.B]).subs(P.x, sp.Rational(1, 2))
               if isinstance(vals.get(ch.B), sp.Expr) else vals.get(ch.B, 0.3))
    g = float(vals.get(ch.gamma, 1))
    cands = []
    for i in range(-40, 41):  # e = 0: Young's inequality tight along d~ = gamma S Lam / 2
        c = dict(base)
        c[ch.e_dot] = 1.0
        if ch.d_tilde in c:
            c[ch.d_tilde] = i / 20 * math.log(2)
        cands.append(c)
    for fe in (0.05, 0.2, 0.5, 0.8, -0.05, -0.2, -0.5, -0.8):  # S = c e, small |S|
        ev = fe * Bv
        lam = math.log(2 / (1 - fe**2))
        for j in range(-15, 16):
            S = j / 10 * ev
            for dtil in (0.0, g * S * lam / 2):
                c = dict(base)
                c[ch.e] = ev
                c[ch.e_dot] = S - ev
                if ch.d_tilde in c:
                    c[ch.d_tilde] = dtil
                cands.append(c)
    return find_counterexample(f, smp, "positive", candidates=cands, seed=seed)


def check_channel(ch: Channel, values: dict | None = None, assumption3: bool = True,
                  terms: tuple[SignTerm, ...] | None = None,
                  budget: sp.Expr | None = None) -> tuple[Certificate, dict | None]:
    """Check ``excess(ch) <= budget`` by certificate; if that fails, search a counterexample.

    Parameters
    ----------
    ch : Channel
        Closed-loop channel (possibly with a broken law).
    values : dict, optional
        Numeric values for parameters/gains (e.g. a violated gain condition).
    assumption3 : bool
        Drop the disturbance rate (Assumption 3).
    terms, budget
        Certificate to try (default :func:`channel_terms`, budget 0).
    """
    values = values or {}
    budget = sp.Integer(0) if budget is None else budget
    lhs = excess(ch, assumption3)
    terms = channel_terms(ch) if terms is None else terms
    lhs_v = lhs.subs(values)
    terms_v = tuple(SignTerm(t.factor.subs(values), t.base.subs(values), t.why) for t in terms)
    budget_v = budget.subs(values)
    ident = is_zero(lhs_v - budget_v - sp.Add(*[t.value for t in terms_v]))
    signs = tuple(prove_nonnegative(t.factor, ch) for t in terms_v)
    cert = Certificate(lhs_v, budget_v, terms_v, ident, signs)
    ce = None if cert.holds else search_channel(lhs_v - budget_v, ch, values)
    return cert, ce


def weakest_mu_b(ch: Channel) -> tuple[sp.Expr, sp.Expr, dict]:
    """Weakest condition on mu_b: at e = 0 the excess is a quadratic form in (e', d~).

    Returns
    -------
    threshold : Expr
        mu_b* such that the form is negative semidefinite iff mu_b >= mu_b* (det = 0).
    det : Expr
        Determinant of the Hessian, as a function of mu_b.
    counterexample : dict
        State and exact excess at mu_b = 0.99 mu_b* (e = 0, e' = 1, d~ = gamma ln2 / 2).
    """
    Q = excess(ch).subs(ch.e, 0).subs(ch.Lam, sp.log(2))
    H = sp.hessian(Q, (ch.e_dot, ch.d_tilde))
    det = sp.factor(H.det())
    (thr,) = [r for r in sp.solve(det, ch.mu_b) if r.is_positive is not False]
    mu_bad = sp.Rational(99, 100) * thr
    pt = {ch.e_dot: 1, ch.d_tilde: ch.gamma * sp.log(2) / 2, ch.mu_b: mu_bad}
    val = sp.factor(Q.subs(pt))
    g = PAPER_VALUES[ch.gamma]
    ce = {"point": {"e": 0, "e_dot": 1, str(ch.d_tilde): f"{ch.gamma}*ln(2)/2",
                    str(ch.mu_b): f"0.99*{sp.sstr(thr)}"},
          "value": sp.sstr(val), "value_at_gamma=1": float(val.subs(ch.gamma, g)),
          "H00": sp.sstr(sp.factor(H[0, 0]))}
    return thr, det, ce
