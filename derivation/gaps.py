"""Gaps in the argument that are not typos: what the closed loop becomes, sensors, barriers."""

from __future__ import annotations

import sympy as sp

from . import laws
from .claims import Claim
from .instant import is_zero
from .lyapunov import field_channel, tip_channel
from .plant import PAPER_VALUES, P

__all__ = ["gap_claims", "B3_paper"]


def B3_paper(x: sp.Expr) -> sp.Expr:
    """B3(x) = 0.1 (exp(0.2 x) - 1) of sec. 5 [m]."""
    return (sp.exp(x / 5) - 1) / 10


def _field_ode() -> sp.Expr:
    """w_tt(x) of the closed loop at one point, d~ = 0, true log (a function of e, e', B)."""
    f = field_channel()
    return f.e_ddot.subs(P.d_tilde, 0).subs(f.Lam, f.lam_expr)


def _tip_conflict() -> Claim:
    tp = tip_channel()
    F2 = tp.e_ddot.subs(P.dL_tilde, 0).subs(tp.Lam, tp.lam_expr)
    F3 = _field_ode()
    F3L = F3.subs({P.e3: P.e2, P.e3_dot: P.e2_dot, P.B3: B3_paper(P.L)})
    pt = {P.e2: sp.Rational(1, 100), P.e2_dot: 0}
    v2 = sp.N(F2.subs(PAPER_VALUES).subs(pt), 8)
    v3 = sp.N(F3L.subs(PAPER_VALUES).subs(pt), 8)
    # different values at one point disprove the identity; equal values would need a proof
    same = False if abs(v2 - v3) > 1e-12 else is_zero((F2 - F3L).subs(PAPER_VALUES))
    return Claim(
        "closed_loop_tip", same,
        "the tip equation (3) closed by (25) and the limit x -> L of the field equation (2) "
        "closed by (26) prescribe the same w_tt(L) (needed for a classical solution)",
        ("classical solution: w_tt continuous on [0, L]", "d~ = 0"), ("sec. 5 values",),
        "with u(x) cancelling EI w_xxxx the closed loop is a family of decoupled ODEs "
        "rho w_tt(x) = F3(w(x), w_t(x); B3(x)), one per x, plus a separate tip ODE "
        "m w_tt(L) = F2(w(L), w_t(L); B2) with mass m, gains mu3, mu4 and bound B2, while the "
        f"field ODE at x = L has mass rho, gains mu5, mu6 and bound B3(L) = "
        f"{sp.N(B3_paper(1), 5)}: at w(L) = 0.01, w_t(L) = 0 the tip ODE gives "
        f"w_tt(L) = {v2} and the field ODE gives {v3}. The closed loop is overdetermined at "
        "x = L; the proof's V2 and V3 treat w(L) as two independent states",
        {"point": {"w_L": 0.01, "w_t_L": 0}, "value": float(v2 - v3),
         "tip_ode": float(v2), "field_ode_at_L": float(v3)})


def _bc_not_preserved() -> Claim:
    F3 = _field_ode()
    c = sp.Rational(1, 1000)
    x = P.x
    w0 = c * x**2 * (6 - 4 * x + x**2)  # static cantilever shape: w(0)=w_x(0)=w_xx(1)=0
    bcs = [w0.subs(x, 0), sp.diff(w0, x).subs(x, 0), sp.diff(w0, x, 2).subs(x, 1)]
    g = F3.subs({P.e3: w0, P.e3_dot: 0, P.B3: B3_paper(x)}).subs(PAPER_VALUES)
    wxx_tt_L = sp.N(sp.diff(g, x, 2).subs(x, 1), 8)
    wx_tt_0 = [sp.N(sp.diff(g, x).subs(x, sp.Float(h, 40)), 6) for h in (1e-2, 1e-3, 1e-4)]
    return Claim(
        "closed_loop_bc", bool(abs(wxx_tt_L) < 1e-30) and all(b == 0 for b in bcs),
        "the closed-loop ODE family preserves the boundary condition w_xx(L, t) = 0 of (4)",
        ("classical solution", "d~ = 0", "sec. 5 values, L = 1"), (),
        f"initial w(x,0) = {sp.sstr(w0)} (satisfies (4): {bcs}), w_t(x,0) = 0: "
        f"d^2/dt^2 w_xx(L) at t = 0 = d^2/dx^2 F3 at x = L = {wxx_tt_L} != 0, so w_xx(L,t) "
        "leaves 0 at once; the ODE family has no spatial operator left to impose (4). "
        f"At the root d/dx F3 at x = 1e-2, 1e-3, 1e-4: {wx_tt_0} -> 0 (w_x(0) = 0 is kept "
        "here because w = O(x^2) and B3 = O(x))",
        {"point": {"t": 0, "x": 1}, "value": float(wxx_tt_L)})


def _integral_barrier() -> Claim:
    x = sp.Symbol("x", real=True)
    B = sp.Integer(1)
    e = sp.sqrt(1 - (x - sp.Rational(1, 2)) ** 2)  # |e| < B except e(1/2) = B
    gap_ok = is_zero(B**2 - e**2 - (x - sp.Rational(1, 2)) ** 2)  # B^2 - e^2 = (x - 1/2)^2
    h = sp.Rational(1, 2)
    y = sp.Symbol("y", positive=True)  # y = |x - 1/2|, both halves alike
    val = sp.simplify(sp.log(2) - 2 * 2 * sp.integrate(sp.log(y), (y, 0, h)))
    val = val if gap_ok else sp.oo
    return Claim(
        "integral_barrier_pointwise", not bool(val.is_finite),
        "a bounded integral barrier int_0^L ln(2B3^2/(B3^2-e3^2)) dx forces |e3(x)| < B3(x) "
        "for every x (the last step of the proof of Theorem 2)",
        (), (), f"e(x) = {sp.sstr(e)}, B = 1 on [0, 1] touches the bound at x = 1/2, yet "
        f"int_0^1 ln(2/(1 - e^2)) dx = int (ln 2 - 2 ln|x - 1/2|) dx = {sp.sstr(val)} = "
        f"{float(val):.4f} < oo. Pointwise bounds need the pointwise argument: the field "
        "certificate holds at each x, so v3(x, t) is non-increasing at each x, which does "
        "keep |e3(x)| < B3(x) pointwise (for the decoupled closed loop)",
        {"point": {"x": 0.5}, "value": float(val), "note": "finite integral, |e| = B at x=1/2"})


def _initial_strict() -> Claim:
    e, B = sp.symbols("e B", positive=True)
    lim = sp.limit(laws.barrier_log(e, B), e, B, dir="-")
    return Claim(
        "theorem2_initial", bool(lim.is_finite),
        "Theorem 2 with |e_i(0)| <= B_i (non-strict, as printed) gives V(0) < oo",
        (), (), f"lim_(e -> B-) ln(2B^2/(B^2 - e^2)) = {lim}: at |e(0)| = B, V(0) = oo and "
        "(42) says nothing; the hypothesis must be |e_i(0)| < B_i (sec. 5 has B1 = 0.301 > "
        "|e1(0)| = 0.3; but |e3(0, 0)| = B3(0) = 0 at the root)",
        {"point": {"e": "B"}, "value": "oo"})


def _root_limit() -> Claim:
    x = sp.Symbol("x", positive=True)
    a, b = sp.symbols("a b", real=True)
    w, wt = a * x**2, b * x**2  # w(0) = w_x(0) = 0 (and the same for w_t)
    B = B3_paper(x)
    lam = laws.barrier_log(w, B)
    lam0 = sp.limit(lam, x, 0)
    group = (w + (w + wt) / 2 * w**2 / (B**2 - w**2)
             + P.rho * (w + wt) * w * wt / (B**2 - w**2)) / lam
    g0 = sp.limit(group, x, 0)
    return Claim(
        "root_limit", bool(is_zero(lam0 - sp.log(2)) and g0 == 0),
        "at the root, where B3(0) = 0 and w(0) = 0 make Lam3 = ln(0/0), the barrier and "
        "u(x) extend continuously to x = 0 when w, w_t = O(x^2)",
        ("w(0) = w_x(0) = 0 (classical solution)",), ("B3(x) = 0.1(exp(0.2x) - 1)",),
        f"w = a x^2, w_t = b x^2: lim Lam3 = {lam0}, lim of the 1/Lam3 group of (26) = {g0}. "
        "A numerical grid must use these limits at x = 0 (and the theorem's |e3| < B3 can "
        "only hold on (0, L])")


def _sensors() -> Claim:
    u0 = laws.u0_expr(P.theta, P.theta_dot, P.w_xx0, P.d0_hat, P.theta_d, P.I_h, P.EI,
                      P.mu1, P.mu2, P.B1)
    uL = laws.uL_expr(P.w_L, P.w_t_L, P.w_xxxL, P.theta_dd, P.dL_hat, P.m, P.L, P.EI,
                      P.mu3, P.mu4, P.B2)
    u = laws.u_expr(P.x, P.w, P.w_t, P.w_xxxx, P.theta_dd, P.d_hat, P.rho, P.EI, P.mu5,
                    P.mu6, P.B3)
    obs = (laws.phi0_dot_expr(P.w_xx0, P.u0, P.d0_hat, P.EI, P.k1),
           laws.phiL_dot_expr(P.w_xxxL, P.uL, P.dL_hat, P.EI, P.k2),
           laws.phi_dot_expr(P.w_xxxx, P.u, P.d_hat, P.EI, P.k3),
           laws.d0_hat_expr(P.phi0, P.theta_dot, P.I_h, P.k1),
           laws.dL_hat_expr(P.phiL, P.theta_dot, P.w_t_L, P.L, P.m, P.k2),
           laws.d_hat_expr(P.phi, P.x, P.theta_dot, P.w_t, P.rho, P.k3))
    params = {P.I_h, P.EI, P.m, P.L, P.rho, P.x, P.theta_d, P.k1, P.k2, P.k3, P.mu1, P.mu2,
              P.mu3, P.mu4, P.mu5, P.mu6, P.B1, P.B2, P.B3}
    internal = {P.d0_hat, P.dL_hat, P.d_hat, P.phi0, P.phiL, P.phi, P.u0, P.uL, P.u}
    needed = set().union(*[e.free_symbols for e in (u0, uL, u, *obs)]) - params - internal
    # the paper: theta, w, w_xx measured; first time / space derivatives by backward differences
    ok_paper = {P.theta, P.w, P.w_L, P.w_xx0, P.theta_dot, P.w_t, P.w_t_L, P.w_xxxL}
    beyond = sorted(map(str, needed - ok_paper))
    return Claim(
        "sensors", not beyond,
        "all signals the laws need are measured (theta, w, w_xx) or a first time/space "
        "derivative of a measured signal (sec. 4: 'All the true values ... can be obtained')",
        (), (), f"signals needed by (14), (24)-(26): {sorted(map(str, needed))}; beyond the "
        f"paper's list: {beyond}. theta'' (in uL and u(x)) is a second time derivative; by "
        "(1) it equals (EI w_xx(0) + u0 + d0)/I_h with d0 unknown, so it is not available; "
        "the causal estimate (EI w_xx(0) + u0 + d0_hat)/I_h is (u0 does not depend on "
        "theta''), at the price computed in claim thdd_causal. w_xxxx(x) (in u(x) and phi') "
        "is the second spatial derivative of the measured curvature w_xx: twice "
        "differentiating noisy data, not a first derivative")


def gap_claims() -> list[Claim]:
    """Claims about the closed loop and the proof that are not printed-equation typos."""
    return [_tip_conflict(), _bc_not_preserved(), _integral_barrier(), _initial_strict(),
            _root_limit(), _sensors()]
