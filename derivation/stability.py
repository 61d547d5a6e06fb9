"""Claims about the closed-loop Lyapunov analysis, eqs. (32)-(38) and the controller variants."""

from __future__ import annotations

import sympy as sp

from . import laws
from .certificates import SignTerm, channel_terms, check_channel, weakest_mu_b
from .claims import Claim
from .instant import ddt, find_counterexample, is_zero
from .lyapunov import Channel, channels, excess, field_channel, hub_channel, rhs36, tip_channel
from .plant import PAPER_VALUES, P

__all__ = ["stability_claims", "vdot_formulas"]

A3 = "Assumption 3 (d' = 0), used for V_ob' (eq. 35)"
CL = "classical solution; states at an instant (and at a point x for V3) as symbols"
EXACT_THDD = "the controller is fed the true theta'' (as the paper assumes)"
POINTWISE = ("V3' = int dv3/dt dx (B3 independent of t); EI w_xxxx cancels pointwise in "
             "u(x), so no integration by parts and no boundary terms")


def vdot_formulas() -> dict[str, sp.Expr]:
    """Exact V1', V2' and the V3' integrand (closed loop, Lam symbols) for the report."""
    from .lyapunov import vdot

    h, tp, f = channels()
    return {"V1_dot": vdot(h), "V2_dot": vdot(tp), "V3_dot_integrand": vdot(f)}


def _printed_vdot(ch: Channel, acc_sym: sp.Expr, inertia_acc: sp.Expr) -> list[bool]:
    """Check the two printed lines of (32)/(33)/(34): chain rule, then the plant."""
    e, ed, S, B, I = ch.e, ch.e_dot, ch.e + ch.e_dot, ch.B, ch.inertia
    Lam = laws.barrier_log(e, B)
    tail = I * S**2 * e * ed / (B**2 - e**2) + e * ed * Lam + e**2 * e * ed / (B**2 - e**2) + e * ed
    line1 = (I * S * ed + S * I * acc_sym) * Lam + tail
    line2 = (I * S * ed + S * inertia_acc) * Lam + tail
    exact = ddt(ch.V, {e: ed, ed: acc_sym})
    acc_value = sp.solve(sp.Eq(I * acc_sym, inertia_acc), acc_sym)[0]
    return [is_zero(exact - line1), is_zero((line1 - line2).subs(acc_sym, acc_value))]


def _eq32_34() -> list[Claim]:
    h, tp, f = channels()
    out = []
    th, wtL, wt = sp.Symbol("theta_dd_s", real=True), sp.Symbol("w_tt_L", real=True), P.w_tt
    specs = (
        (h, th, P.u0 + P.d0 + P.EI * P.w_xx0, "I_h theta'' = u0 + d0 + EI w_xx(0)"),
        (tp, wtL, P.uL + P.dL + P.EI * P.w_xxxL - P.m * P.L * P.theta_dd,
         "m w_tt(L) = uL + dL + EI w_xxx(L) - m L theta''"),
        (f, wt, -P.rho * P.x * P.theta_dd - P.EI * P.w_xxxx + P.u + P.d,
         "rho w_tt = -rho x theta'' - EI w_xxxx + u + d (pointwise)"),
    )
    for ch, acc, ia, txt in specs:
        ok = _printed_vdot(ch, acc, ia)
        out.append(Claim(
            f"eq{ch.eq}", all(ok), f"both lines of eq. ({ch.eq}) (d/dt of V{int(ch.eq) - 31})",
            (CL,) + ((POINTWISE,) if ch.name == "field" else ()), (),
            f"chain rule line: {ok[0]}; plant substitution ({txt}): {ok[1]}"))
    # pointwise: the closed-loop V3 integrand has no spatial derivative left
    from .lyapunov import vdot

    v3 = vdot(f)
    spatial = {P.w_xxxx, P.w_xxx, P.w_xxxL, P.w_xx0, P.theta_dd}
    left = sorted(map(str, v3.free_symbols & spatial))
    out.append(Claim(
        "eq34_pointwise", not left,
        "with u(x) of (26) the V3' integrand depends only on values at the same point x",
        (CL,), (), POINTWISE + f"; spatial/boundary symbols left in the integrand: {left}; "
        "hence V3' - RHS3 = int_0^L (pointwise excess) dx and pointwise <= 0 suffices"))
    # the closed-loop V_i' against the hand formula of the design notes
    from .lyapunov import lead_vdot

    okl = [is_zero(vdot(c) - lead_vdot(c)) for c in (h, tp, f)]
    out.append(Claim(
        "vdot_closed_form", all(okl),
        "V_i' = S Lam d~ - mu_a S^2 Lam - mu_b S^2 Lam^2 - e^2 Lam - e^2 "
        "- e^2 (e'^2 + e^2)/(2(B^2 - e^2)) for the hub, tip and (pointwise) field channels",
        (CL, EXACT_THDD), (), f"identity per channel (hub, tip, field): {okl}"))
    return out


def _eq36() -> list[Claim]:
    out = []
    chs = channels()
    certs = []
    for ch, idx in zip(chs, ("2", "4", "6"), strict=True):
        cert, ce = check_channel(ch)
        thr, det, below = weakest_mu_b(ch)
        certs.append(cert)
        paper_ok = bool((PAPER_VALUES[ch.mu_b] - thr.subs(PAPER_VALUES)) >= 0)
        weakest = cert.holds and is_zero(thr - ch.gamma / 4) and below["value_at_gamma=1"] > 0
        out.append(Claim(
            f"eq36_mu{idx}", weakest,
            f"{ch.mu_b} >= {ch.gamma}/4 is the weakest condition under which the {ch.name} "
            "channel satisfies (36)",
            (A3, CL, EXACT_THDD), (f"{ch.mu_b} >= {ch.gamma}/4", f"|{ch.e}| < {ch.B}"),
            f"certificate: {cert.text()}. Necessity: at e = 0 the excess is a quadratic form "
            f"in (e', d~) with Hessian determinant {sp.sstr(det)} >= 0 iff {ch.mu_b} >= "
            f"{sp.sstr(thr)}; the paper asks {ch.mu_b} >= {ch.gamma} (sufficient, 4x "
            f"stronger). Sec. 5 gains satisfy it: {paper_ok}",
            below))
    allok = all(c.holds for c in certs)
    out.append(Claim(
        "eq36", allok,
        "V' <= RHS of (36): V' - RHS(36) is a sum of terms each <= 0",
        (A3, CL, EXACT_THDD, POINTWISE),
        ("mu2 >= gamma1/4", "mu4 >= gamma2/4", "mu6 >= gamma3/4", "|e1| < B1", "|e2| < B2",
         "|e3(x)| < B3(x) on (0, L]", "gamma_i > 0"),
        "V' - RHS(36) = excess_hub + excess_tip + int_0^L excess_field dx with "
        + " ; ".join(f"{ch.name}: {c.text()}" for ch, c in zip(chs, certs, strict=True))
        + ". (36) drops -(mu_b - gamma/4)(S Lam)^2 - (1/gamma)(d~ - gamma S Lam/2)^2 "
          "- e^2 (e^2 + e'^2)/(2(B^2-e^2)) per channel: the 'Supporting Information' step."))
    cert, ce = check_channel(hub_channel(), assumption3=False)
    out.append(Claim(
        "eq36_without_A3", cert.holds,
        "(36) without Assumption 3 (d0' kept in V_ob')", (CL,), ("mu2 >= gamma1/4",),
        "V_ob' has + d~ d' with no sign; with d' bounded V' <= -lambda V + sum d~ d', so V "
        "converges to a ball of radius O(sup|d'|), not to 0", ce))
    # printed controller variants
    variants = (
        ("eq26_printed_dtilde", "printed (26) subtracts d~(x) (grouping corrected)",
         field_channel(lambda e, ed, dh, I, ma, mb, B:
                       laws.channel_expr(e, ed, P.d_tilde, I, ma, mb, B))),
        ("eq26_printed_group", "printed (26), last group read as (-e + ... + ...)/Lam, with d~",
         field_channel(printed="group")),
        ("eq26_printed_literal", "printed (26), literal precedence, with d~",
         field_channel(printed="literal")),
        ("eq23_printed", "printed (23), S3 = e3 + e3 = 2 e3, in (26) and V3",
         field_channel(printed="eq23")),
    )
    for cid, txt, ch in variants:
        cert, ce = check_channel(ch)
        out.append(Claim(
            cid, cert.holds, f"(36) holds for the field channel with {txt}",
            (A3, CL), ("mu6 >= gamma3/4",),
            f"certificate identity {'exact' if cert.identity else 'fails'}; pointwise excess "
            "positive at the counterexample (sec. 5 values, B3 = B3(1/2))" if ce else
            cert.text(), ce))
    return out


def _causal_thdd() -> Claim:
    """uL and u(x) fed theta_dd_hat = (EI w_xx(0) + u0 + d0_hat)/I_h instead of theta''."""
    th_law = P.theta_dd - P.d0_tilde / P.I_h  # theta'' - theta_dd_hat = d0~ / I_h
    lines = []
    prices = []
    oks = []
    for make in (tip_channel, field_channel):
        ch = make(theta_dd_law=th_law)
        ref = make()
        a = ch.S * ch.Lam
        cross = sp.cancel((excess(ch) - excess(ref)) / (a * P.d0_tilde))
        eps = ch.mu_b - ch.gamma / 4
        t = channel_terms(ch)
        terms = (t[1], t[2], t[3],
                 SignTerm(eps, a - cross * P.d0_tilde / (2 * eps), f"{ch.mu_b} > {ch.gamma}/4"))
        budget = cross**2 * P.d0_tilde**2 / (4 * eps)
        cert, ce = check_channel(ch, terms=terms, budget=budget)
        oks.append(cert.holds and not cross.has(ch.e))
        price = cross**2 / (4 * eps)
        if ch.name == "field":
            price = sp.integrate(price, (P.x, 0, P.L))
        prices.append(sp.factor(price))
        lines.append(f"{ch.name}: cross term {sp.sstr(cross)} * S Lam d0~; {cert.text()}")
    total_budget = sp.Add(*prices, evaluate=False)
    need = sp.Add(1 / P.gamma1, *prices, evaluate=False)
    val = need.subs(PAPER_VALUES)
    return Claim(
        "thdd_causal", all(oks),
        "with the causal estimate theta_dd_hat = (EI w_xx(0) + u0 + d0_hat)/I_h in (25), (26), "
        "(36) still holds with k1 replaced by k1 - c0, c0 = "
        + sp.sstr(total_budget),
        (A3, CL), ("mu4 > gamma2/4", "mu6 > gamma3/4",
                   f"k1 > {sp.sstr(need)} for lambda > 0"),
        "; ".join(lines) + f". Sec. 5 values: need k1 > {sp.N(val, 5)} (k1 = 15 holds: "
        f"{bool(PAPER_VALUES[P.k1] > val)})")


def _eq38() -> list[Claim]:
    chs = channels()
    lam = sp.Symbol("lambda", positive=True)
    Ssym = [sp.Symbol(f"S_{c.name}", real=True) for c in chs]
    total = sp.Integer(0)
    for ch, S in zip(chs, Ssym, strict=True):
        V = (laws.lyapunov_channel(ch.e, ch.e_dot, ch.inertia, ch.B).subs(ch.lam_expr, ch.Lam)
             + ch.d_tilde**2 / 2)
        total += (rhs36(ch) + lam * V).subs(ch.e_dot, S - ch.e)
    total = sp.expand(total)
    gens = [g for ch, S in zip(chs, Ssym, strict=True) for g in (S, ch.e, ch.Lam, ch.d_tilde)]
    poly = sp.Poly(total, *gens)
    thr = []
    coef_txt = []
    for mono, c in poly.terms():
        c = sp.factor(c)
        thr.append(sp.solve(c, lam)[0])
        name = "*".join(f"{g}**{p}" for g, p in zip(gens, mono, strict=True) if p)
        coef_txt.append(f"[{name}] {sp.sstr(c)}")
    printed = {2 * P.mu1 / P.I_h, 2 * P.mu3 / P.m, 2 * P.mu5 / P.rho, sp.Integer(2),
               2 * P.k1 - 2 / P.gamma1, 2 * P.k2 - 2 / P.gamma2, 2 * P.k3 - 2 / P.gamma3}
    derived = {sp.simplify(x) for x in thr}
    same = {sp.simplify(x) for x in printed} == derived
    lam_p = min(float(x.subs(PAPER_VALUES)) for x in derived)
    # sharpness at sec. 5 values: lambda = 1.01 * lambda_max, state e1 = 0.1, S1 = 0
    pt = {**PAPER_VALUES, lam: sp.Rational(101, 100) * sp.nsimplify(lam_p),
          chs[0].e: sp.Rational(1, 10), chs[0].Lam: laws.barrier_log(sp.Rational(1, 10), P.B1)}
    pt.update({s: 0 for s in Ssym})
    for ch in chs[1:]:
        pt.update({ch.e: 0, ch.Lam: sp.log(2)})
    pt.update({c.d_tilde: 0 for c in chs})
    val = sp.N(total.subs(pt).subs(PAPER_VALUES))
    return [Claim(
        "eq38", same, "RHS(36) <= -lambda V with lambda as in (38), and (38) is sharp",
        (A3,), ("lambda <= min{2mu1/I_h, 2mu3/m, 2mu5/rho, 2, 2k_i - 2/gamma_i}",
                "k_i > 1/gamma_i (39)-(41)"),
        "coefficients of the non-negative monomials in RHS(36) + lambda V: "
        + "; ".join(coef_txt) + f". Derived thresholds equal the printed set: {same}. "
        f"Sec. 5: lambda_max = {lam_p:g}; at 1.01 lambda_max, e1 = 0.1, S1 = 0: RHS + lambda V "
        f"= {val:.3e} > 0",
        {"point": {"lambda": 1.01 * lam_p, "e1": 0.1, "S1": 0}, "value": float(val)}
        if val > 0 else None)]


def _gain_violation_demo() -> Claim:
    """Sec. 5 gains but mu2 just below gamma1/4: the checker must say 'fails'."""
    vals = {P.mu2: sp.Rational(99, 400), P.gamma1: 1}
    cert, ce = check_channel(hub_channel(), values=vals)
    return Claim(
        "eq36_mu2_below", cert.holds, "(36) for the hub channel with mu2 = 0.99 gamma1/4",
        (A3, CL), ("mu2 = 0.2475, gamma1 = 1",), cert.text(), ce)


def stability_claims() -> list[Claim]:
    """All closed-loop claims."""
    return _eq32_34() + _eq36() + [_gain_violation_demo(), _causal_thdd()] + _eq38()


_ = find_counterexample  # re-exported for tests that build their own checks
