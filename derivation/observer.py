"""Checks of the disturbance observer, eqs. (5)-(17).

Each channel is checked at an instant (and, for the field, at one point x): the observer
state phi and the estimate d_hat are functions of instantaneous measurements, so their time
derivatives follow from the chain rule with the plant accelerations (eqs. 1-3).
"""

from __future__ import annotations

import random

import sympy as sp

from . import laws
from .claims import Claim
from .instant import ddt, find_counterexample, is_zero
from .plant import P, plant_accelerations

__all__ = ["observer_claims", "estimate_rates"]

A3 = "Assumption 3 (d0' = dL' = d'(x) = 0)"
CLASSICAL = "plant (1)-(3) holds pointwise at the instant (classical solution)"


def _u(a: float = -2.0, b: float = 2.0):
    return lambda r: r.uniform(a, b)


def estimate_rates(printed: bool = False, k_def: sp.Expr | None = None) -> dict[str, sp.Expr]:
    """d/dt of the three estimates of eq. (14), with the plant substituted.

    Parameters
    ----------
    printed : bool
        Use eq. (14) as printed (theta_hat read as theta in d0_hat; w_xxx in phi').
    k_def : Expr, optional
        Gain in d_hat = phi + k_def rho r_t (default k3); eq. (10) prints k2 there.
    """
    acc = plant_accelerations()
    th_dd = acc["theta_dd"]
    k_def = P.k3 if k_def is None else k_def
    # hub
    if printed:
        d0h = laws.d0_hat_printed_expr(P.phi0, P.theta, P.I_h, P.k1)
    else:
        d0h = laws.d0_hat_expr(P.phi0, P.theta_dot, P.I_h, P.k1)
    rates0 = {P.phi0: laws.phi0_dot_expr(P.w_xx0, P.u0, P.d0_hat, P.EI, P.k1),
              P.theta: P.theta_dot, P.theta_dot: th_dd}
    # tip: w_tt(L) = r_tt(L) - L theta''
    dLh = laws.dL_hat_expr(P.phiL, P.theta_dot, P.w_t_L, P.L, P.m, P.k2)
    ratesL = {P.phiL: laws.phiL_dot_expr(P.w_xxxL, P.uL, P.dL_hat, P.EI, P.k2),
              P.theta_dot: th_dd, P.w_t_L: acc["r_tt_L"] - P.L * th_dd}
    # field at a point x: w_tt(x) = r_tt(x) - x theta''
    dh = P.phi + k_def * P.rho * (P.x * P.theta_dot + P.w_t)
    phid = laws.phi_dot_expr(P.w_xxxx, P.u, P.d_hat, P.EI, P.k3, printed=printed, w_xxx=P.w_xxx)
    rates = {P.phi: phid, P.theta_dot: th_dd, P.w_t: acc["r_tt"] - P.x * th_dd}
    return {"d0": ddt(d0h, rates0), "dL": ddt(dLh, ratesL), "d": ddt(dh, rates)}


def _chain(lines: list[sp.Expr], plant_sub: dict[sp.Symbol, sp.Expr]) -> list[bool]:
    return [is_zero((a - b).subs(plant_sub)) for a, b in zip(lines, lines[1:], strict=False)]


def _eq11_13() -> list[Claim]:
    out = []
    acc = plant_accelerations()
    # (11): phi0 = d0_hat - k1 I_h theta', d0_hat' = k1 (d0 - d0_hat)
    th_dd = sp.Symbol("theta_dd", real=True)
    sub0 = {P.d0: sp.solve(sp.Eq(th_dd, acc["theta_dd"]), P.d0)[0]}
    l11 = [P.k1 * (P.d0 - P.d0_hat) - P.k1 * P.I_h * th_dd,
           P.k1 * (P.I_h * th_dd - P.EI * P.w_xx0 - P.u0 - P.d0_hat) - P.k1 * P.I_h * th_dd,
           -P.k1 * (P.EI * P.w_xx0 + P.u0) - P.k1 * P.d0_hat]
    rL = sp.Symbol("r_tt_L", real=True)
    subL = {P.dL: sp.solve(sp.Eq(rL, acc["r_tt_L"]), P.dL)[0]}
    l12 = [P.k2 * (P.dL - P.dL_hat) - P.k2 * P.m * rL,
           P.k2 * (P.m * rL - P.EI * P.w_xxxL - P.uL - P.dL_hat) - P.k2 * P.m * rL,
           -P.k2 * (P.EI * P.w_xxxL + P.uL) - P.k2 * P.dL_hat]
    r = sp.Symbol("r_tt", real=True)
    sub = {P.d: sp.solve(sp.Eq(r, acc["r_tt"]), P.d)[0]}
    l13 = [P.k3 * (P.d - P.d_hat) - P.k3 * P.rho * r,
           P.k3 * (P.rho * r + P.EI * P.w_xxxx - P.u - P.d_hat) - P.k3 * P.rho * r,
           -P.k3 * (-P.EI * P.w_xxxx + P.u) - P.k3 * P.d_hat]
    for n, lines, s in (("eq11", l11, sub0), ("eq12", l12, subL), ("eq13", l13, sub)):
        steps = _chain(lines, s)
        out.append(Claim(
            n, all(steps),
            f"each '=' in eq. ({n[2:]}) holds, given the plant and eq. ({int(n[2:]) - 6})",
            (CLASSICAL,), (),
            "line-by-line differences simplify to 0: " + ", ".join(map(str, steps))))
    # (10) as printed: phi = d_hat - k2 rho r_t, but (13) differentiates it with k3
    diff = (P.k3 * (P.d - P.d_hat) - P.k2 * P.rho * r) - l13[0]
    ce = find_counterexample(diff, {P.k2: _u(1, 20), P.k3: _u(1, 20), P.rho: _u(0.1, 1),
                                    r: _u()}, "nonzero")
    out.append(Claim(
        "eq10_printed", is_zero(diff),
        "eq. (10) as printed (phi = d_hat - k2 rho r_t) gives the first line of eq. (13)",
        (CLASSICAL,), (), f"d/dt of printed (10) minus (13) line 1 = {sp.factor(diff)}; "
        "corrected (10) uses k3 (harmless in sec. 5 where k2 = k3 = 15)", ce))
    return out


def _eq14() -> list[Claim]:
    out = []
    target = {"d0": P.k1 * (P.d0 - P.d0_hat), "dL": P.k2 * (P.dL - P.dL_hat),
              "d": P.k3 * (P.d - P.d_hat)}
    rates = estimate_rates(printed=False)
    res = {k: sp.expand(rates[k] - target[k]) for k in rates}
    ok = {k: is_zero(res[k]) for k in res}
    out.append(Claim(
        "eq14", all(ok.values()),
        "eq. (14) corrected gives d/dt d_hat = k (d - d_hat) in all three channels",
        (CLASSICAL,), (),
        "; ".join(f"d/dt {k}_hat - k({k} - {k}_hat) = {sp.sstr(sp.factor(res[k]))}" for k in res)))
    printed = estimate_rates(printed=True)
    specs = (("eq14_printed_d0", "d0", "d0_hat = phi0 + k1 I_h theta_hat (theta_hat read as theta)",
              {P.d0_hat: laws.d0_hat_printed_expr(P.phi0, P.theta, P.I_h, P.k1)}),
             ("eq14_printed_field", "d", "phi'(x) with -EI w_xxx(x) in place of -EI w_xxxx(x)",
              {}))
    for cid, key, txt, sub in specs:
        r = sp.expand(printed[key] - target[key])
        holds = is_zero(r)
        expr = r.subs(sub)
        ce = None if holds else find_counterexample(
            expr, {sym: _u(0.1, 2) for sym in sorted(expr.free_symbols, key=str)}, "nonzero")
        out.append(Claim(
            cid, holds, f"eq. (14) as printed ({txt}) gives d/dt {key}_hat = k ({key} - {key}_hat)",
            (CLASSICAL,), (), f"d/dt {key}_hat - k({key} - {key}_hat) = {sp.sstr(sp.factor(r))}",
            ce))
    return out


def _eq16_17() -> list[Claim]:
    out = []
    chans = (("0", P.k1), ("L", P.k2), ("", P.k3))
    dt = [P.d0_tilde, P.dL_tilde, P.d_tilde]
    dd = [P.d0_dot, P.dL_dot, P.d_dot]
    # exact: d_tilde' = d' - d_hat' = d' - k d_tilde  (from the eq14 claim)
    vob_dot = sp.Add(*[e * (dv - k * e) for e, dv, (_, k) in zip(dt, dd, chans, strict=True)])
    a3 = vob_dot.subs({v: 0 for v in dd})
    printed16 = -P.k1 * P.d0_tilde**2 - P.k2 * P.dL_tilde**2 - P.k3 * P.d_tilde**2
    vob = laws.Vob_expr(P.d0_tilde, P.dL_tilde, P.d_tilde**2)
    out.append(Claim(
        "eq16", is_zero(a3 - printed16),
        "V_ob' = -k1 d0~^2 - k2 dL~^2 - k3 int d~^2 (last line of eq. 16 / eq. 35)",
        (A3, CLASSICAL), (),
        f"exact V_ob' (field part pointwise under the integral) = {sp.sstr(vob_dot)}; "
        "with d' = 0 it equals the printed last line"))
    ce = find_counterexample(vob_dot + P.k1 * vob, {P.k1: _u(1, 20), P.k2: _u(1, 20),
                             P.k3: _u(1, 20), **{s: _u() for s in dt + dd}}, "positive")
    out.append(Claim(
        "eq16_without_A3", False if ce else True,
        "V_ob' <= -lambda_ob V_ob without Assumption 3 (d' kept)",
        (CLASSICAL,), ("0 < lambda_ob <= min k",),
        "V_ob' = sum d~ (d' - k d~): the cross term d~ d' has no sign; the observer is only "
        "input-to-state stable, see observer_iss", ce))
    # (37)/(16): lambda_ob sharp
    lam = sp.Symbol("lambda_ob", positive=True)
    coeffs = [sp.expand(a3 + lam * vob).coeff(e**2) for e in dt]
    thr = [sp.solve(c, lam)[0] for c in coeffs]
    ok_paper = all(sp.simplify(c.subs(lam, sp.Min(P.k1, P.k2, P.k3))).is_nonpositive is not False
                   for c in coeffs)
    ce = None
    val = {P.k1: 2, P.k2: 3, P.k3: 4}
    lam_bad = sp.Rational(101, 100) * 2 * 2
    probe = (a3 + lam * vob).subs({**val, lam: lam_bad, P.d0_tilde: 1, P.dL_tilde: 0,
                                   P.d_tilde: 0})
    if probe > 0:
        ce = {"point": {"k1": 2, "k2": 3, "k3": 4, "lambda_ob": float(lam_bad), "d0_tilde": 1},
              "value": float(probe), "note": "lambda_ob = 1.01 * 2 min k violates V_ob' <= -l V_ob"}
    out.append(Claim(
        "eq37", ok_paper and thr == [2 * P.k1, 2 * P.k2, 2 * P.k3],
        "V_ob' <= -lambda_ob V_ob holds for 0 < lambda_ob <= min{k1,k2,k3} (eqs. 16, 37)",
        (A3,), ("0 < lambda_ob <= 2 min{k1, k2, k3} (sharp)",),
        f"coefficients of d~^2 in V_ob' + lambda V_ob vanish at lambda = {thr}; the printed "
        "bound min k is valid but loose by a factor 2", ce))
    # (17): V_ob(t) <= exp(-lambda_ob t) V_ob(0); printed lacks t
    tt, V0 = sp.Symbol("t", nonnegative=True), sp.Symbol("V0", positive=True)
    sol = V0 * sp.exp(-lam * tt)  # the bound V' = -lambda V would give (the largest V allowed)
    printed_bound = sp.exp(-lam) * V0
    gap0 = (sol - printed_bound).subs({tt: 0, lam: 1, V0: 1})
    out.append(Claim(
        "eq17", bool(gap0 <= 0),
        "eq. (17) as printed, V_ob(t) <= exp(-lambda_ob) V_ob(0), for all t >= 0",
        (A3,), (), "V' = -lambda V allows V(t) = V0 exp(-lambda t) (exactly so for one channel "
        "with lambda = 2k); at t = 0 the printed bound claims V0 <= exp(-lambda_ob) V0 < V0. "
        "Corrected: V_ob(t) <= exp(-lambda_ob t) V_ob(0)",
        {"point": {"t": 0, "V0": 1, "lambda_ob": 1}, "value": float(gap0),
         "note": "V_ob(0) - printed bound > 0"}))
    return out


def _iss() -> list[Claim]:
    out = []
    e, dv, k = P.d0_tilde, P.d0_dot, P.k1
    lhs = sp.diff(e**2 / 2, e) * (dv - k * e)  # (1/2 d~^2)'
    bound = -k / 2 * e**2 + dv**2 / (2 * k)
    cert = -k / 2 * (e - dv / k) ** 2
    ok = is_zero(lhs - bound - cert)
    # sharpness: constant d' = D gives d~ -> D/k
    tt = sp.Symbol("t", nonnegative=True)
    D, e0 = sp.symbols("D e0", real=True)
    f = sp.Function("f")
    sol = sp.dsolve(sp.Eq(f(tt).diff(tt), -k * f(tt) + D), f(tt), ics={f(0): e0}).rhs
    lim = sp.limit(sol, tt, sp.oo)
    out.append(Claim(
        "observer_iss", ok and is_zero(lim - D / k),
        "with d' != 0 each channel obeys (1/2 d~^2)' <= -(k/2) d~^2 + d'^2/(2k): "
        "limsup |d~| <= sup|d'| / k (input-to-state stable, not exponentially convergent)",
        (CLASSICAL, "|d'| bounded"), ("k > 0",),
        f"(1/2 d~^2)' - bound = {sp.sstr(sp.factor(cert))} <= 0 (identity checked); "
        f"d' = D constant gives d~(t) = {sp.sstr(sol)} -> {sp.sstr(lim)}: the bound is attained"))
    # the paper's disturbances
    t = sp.Symbol("t", real=True)
    xs = sp.Symbol("x", positive=True)
    d0 = sp.Rational(1, 5) + sp.sin(sp.pi * t / 10) / 100 + sp.sin(sp.pi * t / 5) / 50
    dd0 = sp.diff(d0, t)
    sup_dd0 = dd0.subs(t, 0)  # all cosines = 1 at t = 0, and |dd0| <= sum of amplitudes
    amp_sum = sp.pi / 1000 + sp.pi / 250
    dfield = sp.sin(sp.pi * xs * t / 2) / 50
    dt_field = sp.diff(dfield, t)
    dx_field = sp.diff(dfield, xs)
    kk = sp.Integer(15)
    # periodic steady state of d~' = -k d~ + d_t at fixed x: ansatz a cos + b sin
    om, a, b = sp.symbols("omega a b", real=True)
    A = sp.Rational(1, 50)
    ans = a * sp.cos(om * t) + b * sp.sin(om * t)
    eqs = sp.expand(sp.diff(ans, t) + kk * ans - A * om * sp.cos(om * t))
    sab = sp.solve([eqs.coeff(sp.cos(om * t)), eqs.coeff(sp.sin(om * t))], [a, b])
    amp = sp.sqrt(sp.factor(sab[a] ** 2 + sab[b] ** 2))
    amp1 = sp.N(amp.subs(om, sp.pi / 2), 6)
    out.append(Claim(
        "observer_paper_disturbance", bool(amp1 == 0),
        "with the disturbances of sec. 5 the estimation errors tend to zero (Theorem 1)",
        ("sec. 5 disturbances", "k1 = k2 = k3 = 15"), (),
        f"d0' = {sp.sstr(dd0)}, sup|d0'| = d0'(0) = {sp.sstr(sp.nsimplify(sup_dd0))} "
        f"= {float(amp_sum):.5f}, so limsup|d0~| <= {float(amp_sum / kk):.2e}; "
        f"d_t(x,t) = {sp.sstr(dt_field)} is bounded by pi x/100 (it does not grow in t; it is "
        f"d_x = {sp.sstr(dx_field)} that grows with t); d~(x) tends to a sinusoid of amplitude "
        f"{sp.sstr(amp)}, omega = pi x/2: {amp1} at x = 1 (about 10 % of |d|)",
        {"point": {"x": 1, "k3": 15}, "value": float(amp1),
         "note": "steady-state amplitude of d~(1, t) > 0"}))
    return out


def observer_claims() -> list[Claim]:
    """All observer claims: eqs. (10)-(17), the ISS bound and the sec. 5 disturbances."""
    random.seed(0)
    return _eq11_13() + _eq14() + _eq16_17() + _iss()
