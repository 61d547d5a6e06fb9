"""Errata of the paper, each decided by a computed claim (never typed-in verdicts).

Every entry names the claim that checked it; ``affects_result`` is computed from that
claim (a printed form that fails its check with a counterexample breaks the result it is used
for; a printed form that passes is at most loose or a harmless typo).
"""

from __future__ import annotations

from .claims import Claim, Erratum

__all__ = ["build_errata"]


def _ce(c: Claim) -> str:
    if not c.counterexample:
        return ""
    ce = c.counterexample
    pt = ce.get("point", {})
    pts = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                    for k, v in pt.items())
    val = ce.get("value")
    vs = f"{val:.6g}" if isinstance(val, float) else str(val)
    return f"counterexample: {pts} -> {vs}"


def build_errata(claims: dict[str, Claim]) -> list[Erratum]:
    """The errata list; ``claims`` is :func:`derivation.checks.claims_by_id`."""
    c = claims
    E = []

    def add(eq: str, kind: str, printed: str, corrected: str, affects: bool, cid: str,
            note: str = "") -> None:
        ce = _ce(c[cid]) if cid in c else ""
        E.append(Erratum(eq, kind, printed, corrected, bool(affects), cid,
                         "; ".join(s for s in (note, ce) if s)))

    add("5-7", "transcription?", "hat d_0 = k_1 (d_0 - hat d_0) (no dot)",
        "d/dt hat d_0 = k_1 (d_0 - hat d_0), likewise (6), (7)",
        not c["eq14"].holds, "eq14",
        "read as derivatives these are what (14) realises (claim eq14); as printed they are "
        "algebraic and meaningless")
    add("10", "typo", "phi(x) = hat d(x) - k_2 rho r_t(x)", "phi(x) = hat d(x) - k_3 rho r_t(x)",
        not c["eq10_printed"].holds, "eq10_printed",
        "(13) and (14) use k_3; harmless only when k_2 = k_3 (sec. 5: 15 = 15)")
    add("12", "typo", "k_2 (d_L - bar d_L)", "k_2 (d_L - hat d_L)", not c["eq12"].holds,
        "eq12", "the chain (12) holds with the hat")
    add("14", "typo", "hat d_0 = phi_0 + k_1 I_h hat theta",
        "hat d_0 = phi_0 + k_1 I_h dot theta", not c["eq14_printed_d0"].holds,
        "eq14_printed_d0", "theta_hat is not defined anywhere; read as theta the estimate is wrong")
    add("14", "typo", "dot phi(x) = -k_3 [-EI w_xxx(x) + u(x)] - k_3 hat d(x)",
        "dot phi(x) = -k_3 [-EI w_xxxx(x) + u(x)] - k_3 hat d(x)",
        not c["eq14_printed_field"].holds, "eq14_printed_field",
        "(13) has w_xxxx; the printed (14) and (16) have w_xxx: d/dt d_hat - k3(d - d_hat) = "
        "k3 EI (w_xxx - w_xxxx)")
    add("16", "typo", "tilde d_theta, k_L ddot phi, k_phi ddot r, k_1 L_0 ddot theta, "
        "'- k_1 tilde d_0' inside the brackets, w_xxx(x)",
        "tilde d_0, k_1 I_h ddot theta, k_3 rho ddot r, '- k_1 hat d_0', w_xxxx(x)",
        not c["eq16"].holds, "eq16",
        "intermediate lines garbled (some perhaps by the text extraction); the last line "
        "-k1 d0~^2 - k2 dL~^2 - k3 int d~^2 is right under Assumption 3")
    add("16, Theorem 1", "gap", "V_ob' = -k1 d0~^2 - ... (d' dropped silently)",
        "V_ob' = sum d~ (d' - k d~); = -sum k d~^2 only under Assumption 3",
        not c["eq16_without_A3"].holds, "eq16_without_A3",
        "with bounded d' the observer is ISS: limsup|d~| <= sup|d'|/k (claim observer_iss); "
        "sec. 5 uses time-varying d, so d~ does not tend to 0 (claim "
        "observer_paper_disturbance)")
    add("16, 37", "loose", "0 < lambda_ob <= min{k1, k2, k3}",
        "0 < lambda_ob <= 2 min{k1, k2, k3} (sharp)", not c["eq37"].holds, "eq37",
        "the printed bound is valid, loose by a factor 2")
    add("17", "typo", "V_ob(t) <= exp(-lambda_ob) V_ob(0)",
        "V_ob(t) <= exp(-lambda_ob t) V_ob(0)", not c["eq17"].holds, "eq17",
        "as printed the inequality is false at t = 0")
    add("23", "typo", "S_3(x) = e_3(x) + e_3(x)", "S_3(x) = e_3(x) + dot e_3(x)",
        not c["eq23_printed"].holds, "eq23_printed",
        "with S3 = 2 e3 in (26) and V3 the field channel violates (36)")
    add("26", "typo", "u(x) = ... - tilde d(x) - ...", "u(x) = ... - hat d(x) - ...",
        not c["eq26_printed_dtilde"].holds, "eq26_printed_dtilde",
        "d~ is unknown (not implementable); with it rho S3' contains + hat d instead of d~")
    add("26", "typo", "... - e_3 + S_3/2 e_3^2/(B_3^2-e_3^2) + rho S_3 e_3 e_3'/(B_3^2-e_3^2) "
        "/ ln(...) (no parentheses)",
        "... - (e_3 + S_3/2 e_3^2/(B_3^2-e_3^2) + rho S_3 e_3 e_3'/(B_3^2-e_3^2)) / ln(...) "
        "as in (24), (25)",
        not (c["eq26_printed_group"].holds and c["eq26_printed_literal"].holds),
        "eq26_printed_group",
        "both readings break (36): group reading (counterexample above) and literal "
        f"precedence ({_ce(c['eq26_printed_literal'])})")
    add("32", "typo", "I_h S_i", "I_h S_1", not c["eq32"].holds, "eq32",
        "(32) is otherwise correct (both lines checked)")
    add("34", "transcription?",
        "first expression lists int e3 e3' Lam twice and an extra int rho S3^2 e3' Lam",
        "int [rho S3 e3' + S3 rho w_tt] Lam + int rho S3^2 e3 e3'/(B3^2-e3^2) + "
        "int e3 e3' Lam + int e3^2 e3 e3'/(B3^2-e3^2) + int e3 e3'",
        not c["eq34"].holds, "eq34",
        "probably a page-break artefact; the second expression of (34) is right")
    add("36", "gap", "'we arrive at (Supporting Information)'; Theorem 2 states no gain "
        "condition", "V' - RHS(36) = sum over channels of -(mu_b - gamma/4)(S Lam)^2 - "
        "(1/gamma)(d~ - gamma S Lam/2)^2 - e^2(e^2+e'^2)/(2(B^2-e^2)) <= 0 iff "
        "mu2 >= gamma1/4, mu4 >= gamma2/4, mu6 >= gamma3/4 (and Assumption 3)",
        c["eq36"].holds and not c["eq36_mu2_below"].holds, "eq36_mu2",
        "without the gain conditions (36) is false: mu2 = 0.99 gamma1/4 breaks it")
    add("sec. 5", "loose", "'to satisfy inequalities (29)-(32), mu2 >= gamma1, mu4 >= gamma2, "
        "mu6 >= gamma3'", "(29)-(32) are not inequalities; the weakest conditions are "
        "mu_b >= gamma/4", not (c["eq36_mu2"].holds and c["eq36_mu4"].holds
                                and c["eq36_mu6"].holds), "eq36_mu4",
        "the printed conditions are sufficient (4x stronger than needed)")
    add("Theorem 2", "typo", "|e1(0)| <= B1, |e2(0)| <= B2, |e3(x,0)| <= B3(x)",
        "strict: |e1(0)| < B1, ... (and x in (0, L])", not c["theorem2_initial"].holds,
        "theorem2_initial", "at |e(0)| = B the barrier is infinite, V(0) = oo")
    add("Theorem 2, end of proof", "gap",
        "V bounded => int ln(2B3^2/(B3^2-e3^2)) bounded => |e3(x)| < B3(x) for all x",
        "a finite integral barrier does not bound e3 pointwise; use the pointwise certificate "
        "(v3(x,t) non-increasing at each x)", not c["integral_barrier_pointwise"].holds,
        "integral_barrier_pointwise")
    add("24-26, sec. 4", "gap", "'All the true values in the controller can be obtained ... by "
        "first time or spatial derivative'", "uL and u(x) need theta'' (second time derivative,"
        " = (EI w_xx(0)+u0+d0)/I_h with d0 unknown) and u(x), phi' need w_xxxx (second "
        "spatial derivative of measured curvature)", not c["sensors"].holds, "sensors",
        "a causal substitute theta_dd_hat = (EI w_xx(0)+u0+d0_hat)/I_h keeps (36), k1 reduced, if "
        "mu4 > gamma2/4, mu6 > gamma3/4 and k1 > 1/gamma1 + (mL)^2/(I_h^2(4mu4-gamma2)) + "
        "rho^2 L^3/(3 I_h^2(4mu6-gamma3)) (claim thdd_causal; sec. 5 needs k1 > 1.085)")
    add("2-4 with 25-26, Theorem 2 (3)", "gap",
        "closed loop (1)-(4), (14), (24)-(26) assumed to have a classical solution; "
        "convergence 'for all x in [0, L]'",
        "with u(x) cancelling EI w_xxxx the closed loop is one ODE per x plus a tip ODE that "
        "conflicts with the x -> L limit (mass m vs rho, B2 vs B3(L)), and the ODE family does "
        "not keep w_xx(L) = 0: (3)-(4) are overdetermined; stability for all x is formal",
        not (c["closed_loop_tip"].holds and c["closed_loop_bc"].holds), "closed_loop_tip",
        f"BC: {_ce(c['closed_loop_bc'])}; at the root the law extends continuously "
        "(claim root_limit)")
    return E
