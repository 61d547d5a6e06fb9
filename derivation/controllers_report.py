"""Generate ``docs/controllers.md`` from the boundary claims and the saved spectrum study.

``python -m flexmodal.derivation.controllers_report [--check]``.  The claims come from
:func:`derivation.boundary.boundary_claims` (deterministic), the spectra from
``docs/controllers/spectrum.json`` (written by ``python -m flexmodal.verification.boundary_spectrum``;
``tests/test_controllers_doc.py`` recomputes part of it and compares).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from flexmodal.laws import boundary as lb

from .claims import Claim

__all__ = ["controllers_markdown", "numerics_sections", "trend", "main", "SPECTRUM", "PAGE", "LINEARISED",
           "EFFORT", "COMPARE"]

ROOT = Path(__file__).resolve().parents[1]
#: Saved spectra of the boundary controllers (``python -m flexmodal.verification.boundary_spectrum``).
SPECTRUM = ROOT / "docs" / "controllers" / "spectrum.json"
#: The generated page.
PAGE = ROOT / "docs" / "controllers.md"
#: python-control linearisation spectra (``python -m flexmodal.verification.compare --spectra``).
LINEARISED = ROOT / "docs" / "controllers" / "linearised.json"
#: Decay rates measured from simulation (``python -m flexmodal.verification.boundary_decay``).
DECAY = ROOT / "docs" / "controllers" / "decay.json"
#: Effort convergence on the paper scenario (``flexmodal simulate --json`` summaries).
EFFORT = ROOT / "docs" / "controllers" / "effort.json"
#: The comparison (``flexmodal compare``, saved by ``python -m flexmodal.verification.compare``).
COMPARE = ROOT / "docs" / "controllers" / "compare.json"

SOURCES = [
    "Z.-H. Luo and B.-Z. Guo, *Shear force feedback control of a single-link flexible robot with a "
    "revolute joint*, IEEE Transactions on Automatic Control 42(1), 1997 (shear-force feedback "
    "for the flexible arm with a revolute joint; exponential stability by spectral analysis).",
    "B.-Z. Guo, J.-M. Wang and S.-P. Yung, *Boundary stabilization of a flexible manipulator with "
    "rotational inertia*, Differential and Integral Equations 18(9), 2005 (Riesz basis; "
    "exponential under conditions on the gains, only polynomial decay when the higher-order gain "
    "is zero).",
    "S. Li, Y. Wang, Z. Liang, J. Yu and G. Zhu, *Stabilization of vibrating beam with a tip mass "
    "controlled by combined feedback forces*, J. Mathematical Analysis and Applications 256, "
    "2001 (tip mass; force feedback with velocity and shear-rate terms; exponential, Riesz basis).",
    "B. Chentouf and J.-M. Wang, *Optimal energy decay for a nonhomogeneous flexible beam with a "
    "tip mass*, J. Dynamical and Control Systems, 2007 (boundary moment feedback, Riesz basis).",
    "G. Chen, S. G. Krantz, D. W. Ma, C. E. Wayne and H. H. West, *The Euler-Bernoulli beam "
    "equation with boundary energy dissipation*, Lecture Notes in Pure and Applied Mathematics, "
    "Marcel Dekker, 1987 (the multiplier x w_x, exponential decay without tip mass).",
    "*A piezoelectric Euler-Bernoulli beam with dynamic boundary control: stability and "
    "dissipative FEM*, arXiv:1507.02542 (beam with tip mass and a dynamic boundary controller: "
    "asymptotically but not exponentially stable).",
    "W. He and J. Liu, *Active Vibration Control and Stability Analysis of Flexible Beam Systems*, "
    "Springer / Tsinghua University Press, 2019 (boundary control of beams and manipulators by "
    "Lyapunov functionals with cross terms; barrier Lyapunov functions for output constraints).",
    "M. Krstic, B.-Z. Guo, A. Balogh and A. Smyshlyaev, *Control of a tip-force destabilized shear "
    "beam by observer-based boundary feedback*, SIAM J. Control Optim. 47(2), 2008 (collocated "
    "damping boundary feedback, backstepping).",
]


def _cell(s: str) -> str:
    return s.replace("|", "\\|")


def _c(z) -> str:
    re, im = z
    return f"{re:.4g}" + (f" ± {abs(im):.5g}i" if abs(im) > 1e-9 else "")


def trend(values: list[float]) -> str:
    """``"shrinks"`` if |max Re| falls by more than 10x from the first to the last N, else
    ``"converges"`` (then the relative change of the last step is reported)."""
    if abs(values[-1]) < 0.1 * abs(values[0]):
        return "shrinks"
    return "converges"


def _rate(values: list[float]) -> float:
    """Observed exponent p of |max Re| ~ N^-p over the last doubling."""
    return math.log(abs(values[-2]) / abs(values[-1])) / math.log(2.0)


def _spectrum_section(spec: dict, name: str, claims: dict[str, Claim]) -> list[str]:
    mod, fd = spec["modal"][name], spec["fd"][name]
    out = ["| plant | max Re (all) | max Re, abs(Im) <= 600 rad/s | slowest eigenvalues "
           "(abs(Im) <= 600) | highest-frequency eigenvalue |", "|---|---|---|---|---|"]
    for N, s in mod.items():
        out.append(f"| modal N = {N} | {s['max_real']:.4g} | {s['max_real_band']:.4g} | "
                   + ", ".join(_c(z) for z in s["slowest_band"][:3]) + f" | {_c(s['highest'])} |")
    for dx, s in fd.items():
        out.append(f"| FD dx = {dx} | {s['max_real']:.4g} | {s['max_real_band']:.4g} | "
                   + ", ".join(_c(z) for z in s["slowest_band"][:3]) + f" | {_c(s['highest'])} |")
    if name in spec.get("continuum", {}):
        ct = spec["continuum"][name]
        out += ["", f"PDE eigenvalues (roots of the 5x5 boundary determinant, "
                "`verification.boundary_spectrum.continuum_eigenvalues`, no discretisation) beside "
                f"the modal N = {ct['n_modal']} ones, k-th oscillatory pair by frequency:", "",
                "| k | PDE | modal |", "|---|---|---|"]
        for k, a, b in zip(ct["modes"], ct["continuum"], ct["modal"], strict=True):
            out.append(f"| {k} | {_c(a)} | {_c(b)} |")
    mr = [s["max_real"] for s in mod.values()]
    band = [s["max_real_band"] for s in mod.values()]
    tr = trend(mr)
    out.append("")
    if tr == "shrinks":
        out.append(f"The largest real part **shrinks with N** ({', '.join(f'{v:.3g}' for v in mr)}; "
                   f"|max Re| ~ N^-{_rate(mr):.2f} over the last doubling): it is attained by the "
                   "highest mode of each model, so the decay rate of the continuum is 0 (only "
                   "asymptotic decay). The eigenvalues in the resolved band converge "
                   f"(max Re there: {band[-1]:.6g} at N = {list(mod)[-1]}).")
    else:
        rel = abs(mr[-1] - mr[-2]) / abs(mr[-1])
        out.append(f"The largest real part **converges to a negative number** "
                   f"({', '.join(f'{v:.5g}' for v in mr)}; last change {rel:.1e} relative).")
    return out


def controllers_markdown() -> str:
    """The text of docs/controllers.md."""
    from .boundary import boundary_claims, pds_certificate

    cl = {c.id: c for c in boundary_claims()}
    spec = json.loads(SPECTRUM.read_text(encoding="utf-8"))
    cert = pds_certificate()
    lam = float(cert["lambda"])
    L = ["# Boundary controllers beside the paper's", "",
         "_Generated by `python -m flexmodal.derivation.controllers_report` from the claims in "
         "`derivation/boundary.py` and the spectra saved in `docs/controllers/spectrum.json` "
         "(`python -m flexmodal.verification.boundary_spectrum`); a test regenerates the page and "
         "recomputes part of the spectra._", "",
         "Hub torque `u0` and tip force `uL` are the only inputs; no distributed actuation. Each "
         "law is written once in `flexmodal/laws/boundary.py` as a function over a math backend "
         "`xp`; the checker calls the same function with SymPy (`derivation.boundary.SP`), so the "
         "law that is proven is the law that runs (`tests/test_laws_boundary.py`, 1e-12).", "",
         "## Sources", ""]
    L += [f"* {s}" for s in SOURCES]
    L += ["", "The literature is not uniform on tip-mass systems; here each verdict is decided by "
          "the checker and by the spectrum, not by citation.", "",
          "## The proof checker", "",
          "* `derivation/functional.py`: a `Functional` is `lumped + int_0^L integrand dx`; "
          "`time_derivative` substitutes (1)-(3) for theta'', w_tt and w_tt(L) and the law under "
          "test; `reduce` integrates by parts to a canonical form (reusing "
          "`derivation.hamilton.ibp_reduce` for single factors), moves boundary terms into the "
          "lumped part and substitutes (4); `fit` finds the coefficients of a dissipation "
          "identity by an exact linear solve (nothing typed in).",
          "* `derivation/inequalities.py`: Cauchy-Schwarz Poincare `int w_x^2 <= (L^2/2) int "
          "w_xx^2`, the sharp constant `4 L^2/pi^2` (solved by SymPy from the eigenproblem and "
          "checked against P1 finite elements), trace bound `w_x(L)^2 <= L int w_xx^2`, weighted "
          "Cauchy-Schwarz, Young, comparison matrices and an exact Sylvester test.",
          "* Counterexamples are explicit admissible polynomial fields (w(0) = w_x(0) = 0, "
          "w_xx(L) = 0) evaluated in exact arithmetic.", "",
          "**Power balance** (`boundary_pd.power_balance`, "
          f"{'holds' if cl['boundary_pd.power_balance'].holds else 'FAILS'}): with E = 1/2 I_h "
          "theta'^2 + 1/2 int rho r_t^2 + 1/2 m r_t(L)^2 + 1/2 int EI w_xx^2, E' = theta'(u0 + d0) "
          "+ r_t(L)(uL + dL) + int r_t (u + d) dx.", "",
          "## The controllers", "",
          "| name | law | measures | proof checked |", "|---|---|---|---|"]
    rows = [
        ("boundary_pd", "u0 = -kp e - kd theta', uL = -k r_t(L)",
         "dissipation identity; exponential estimate FAILS (tip mass)"),
        ("boundary_pd_shear", "u0 as above; z = r_t(L) - gamma EI w_xxx(L), uL = -k z - EI "
         "w_xxx(L) + m gamma EI w_xxxt(L) (so m z' = -k z)",
         f"exponential, lambda = {cert['lambda']} (paper beam, default gains)"),
        ("boundary_pd_damped", "boundary PD + u(x) = -c r_t(x)", "passive; u = -c w_t is not"),
        ("boundary_barrier", "u0 = -kp e/(B1^2-e^2) - kd theta' + L kb w_L/(B2^2-w_L^2) - d0^, "
         "uL = -k r_t(L) - kb w_L/(B2^2-w_L^2) - dL^; observer (14) on the boundary",
         "dissipation identity, constraints kept, bound with d(x); exponential FAILS"),
        ("paper_no_u", "the paper's (24), (25) with u(x) = 0", "field energy conserved (undamped)"),
    ]
    for name, law, proof in rows:
        meas = ", ".join(lb.LAWS[name][1]) if name in lb.LAWS else \
            "theta, theta', theta'', w_L, w_t_L, w_xx_0, w_xxx_L (as the paper)"
        L.append(f"| `{name}` | {_cell(law)} | {meas} | {_cell(proof)} |")
    L += ["", "e = theta - theta_d, r_t(L) = L theta' + w_t(L). Derivations:", "",
          "* **a. Boundary PD.** The power balance with u0, uL as above and V = E + kp e^2/2 gives "
          "V' = -kd theta'^2 - k r_t(L)^2. With a tip mass no exponential estimate of this form "
          "closes: the cross term alpha int rho x r_t w_x produces -alpha L w_x(L) EI w_xxx(L), "
          "and by (3) EI w_xxx(L) = m r_tt(L) - uL is an acceleration, bounded neither by V nor by "
          "the dissipation; cancelling it with alpha m L r_t(L) w_x(L) leaves alpha m L r_t(L) "
          "w_xt(L). Physically: at high frequency the tip mass (and the hub inertia) pin the "
          "beam's ends, so the tip velocity a damper sees goes to zero for high modes.",
          "* **a'. Boundary PD with shear feedback.** Choose the tip target EI w_xxx(L) = r_t(L)/"
          "gamma (a damper at a massless tip, the classical exponentially stable boundary "
          "condition) and make it attractive: with z = r_t(L) - gamma EI w_xxx(L), (3) gives m z' "
          "= EI w_xxx(L) + uL - m gamma EI w_xxxt(L), and the law above gives m z' = -k z. The "
          "Lyapunov functional drops the tip kinetic term and adds cz m z^2/2; then the cross "
          "term's boundary term is -alpha L w_x(L)(r_t(L) - z)/gamma, bounded by the energy. The "
          "hub needs the term alpha_h e (I_h theta' + int rho x r_t), whose rate is alpha_h theta' "
          "(...) + alpha_h e (u0 - L EI w_xxx(L)) (computed by the checker).",
          "* **b. Boundary barrier + disturbance observer.** The barrier potentials kp/2 ln(B1^2/"
          "(B1^2-e^2)) and kb/2 ln(B2^2/(B2^2-w_L^2)) have rates kp e theta'/(B1^2-e^2) and kb w_L "
          "w_t(L)/(B2^2-w_L^2), with w_t(L) = r_t(L) - L theta': the tip barrier term enters uL "
          "and, times L, u0. The observers are (14) on the boundary; since d(x) does not enter "
          "(1) or (3), d0~' = -k1 d0~ and dL~' = -k2 dL~ exactly (constant disturbances) even with "
          "d(x) uncompensated. d(x) is then handled by the shifted functional V - int r d.",
          "* **c. The paper's law without u(x).** (24), (25) cancel EI w_xx(0) and EI w_xxx(L) and "
          "regulate theta and w(L); with u = 0 the field is a clamped-pinned beam driven only "
          "through its ends: once the hub and tip are at rest its energy is conserved "
          "(`paper_no_u.field_conserved`), so w does not decay. Numerics follow the plug-in "
          "interface.",
          "* **d. Distributed damping.** u(x) = -c r_t(x) adds -c int r_t^2 to V' (passive); "
          "u = -c w_t is not passive (counterexample below).", "",
          "## Certificates and counterexamples", "",
          "| id | holds | statement | conditions |", "|---|---|---|---|"]
    for c in cl.values():
        cond = "; ".join(c.conditions) if c.conditions else "-"
        L.append(f"| `{c.id}` | {'yes' if c.holds else '**no**'} | {_cell(c.statement)} | "
                 f"{_cell(cond)} |")
    L += ["", "Details:", ""]
    for c in cl.values():
        L.append(f"* `{c.id}` ({'holds' if c.holds else 'fails'}): {c.detail}"
                 + (f"\n  - counterexample: `{json.dumps(c.counterexample)}`"
                    if c.counterexample else ""))
    L += ["", "## Closed-loop spectra", "",
          "Linearisation about theta = theta_d, w = 0 (the barrier law: zero observer error; its "
          "observer modes -k1, -k2 are decoupled and omitted), built from the plants' own sensors "
          "(`verification/boundary_spectrum.py`; on the modal plant cross-checked against "
          "`A - B K C` from `flexmodal.export.plant_ss`). Paper beam, default gains.", ""]
    for name in spec["modal"]:
        L += [f"### `{name}`", ""] + _spectrum_section(spec, name, cl) + [""]
    pd = [s["max_real"] for s in spec["modal"]["boundary_pd"].values()]
    pds = spec["modal"]["boundary_pd_shear"]
    pds_band = [s["max_real_band"] for s in pds.values()]
    fd_pds = [s["max_real"] for s in spec["fd"]["boundary_pd_shear"].values()]
    cpd = spec["continuum"]["boundary_pd"]["continuum"]
    cps = spec["continuum"]["boundary_pd_shear"]["continuum"]
    rw = [z[0] * z[1] for z in cpd[-3:]]
    hi = [s["highest"][0] for s in pds.values()]
    L += ["## Does the spectrum agree with the checker?", "",
          f"* **boundary_pd**: the checker finds no exponential certificate "
          f"(`boundary_pd.exponential` fails, with counterexamples) and the spectrum agrees: max Re "
          f"{', '.join(f'{v:.3g}' for v in pd)} for N = 8, 16, 32, 64 tends to 0. The PDE "
          "eigenvalues (no discretisation) show why: Re times Im of the k-th pair is "
          f"{', '.join(f'{v:.4g}' for v in rw)} for the last three tabulated k, i.e. Re ~ -c/omega "
          "-> 0, and the modal N = 64 eigenvalues match them to the digits shown. The decay rate "
          "of the continuum is 0: asymptotic, not exponential, stability. boundary_barrier "
          "linearises to the same structure and behaves the same.",
          f"* **boundary_pd_shear**: the certificate gives V' <= -{lam:.4g} V, i.e. every "
          f"eigenvalue has Re <= -{lam / 2:.4g} (V is quadratic). The modal max Re converges to "
          f"{pds_band[-1]:.5g} and the PDE eigenvalues' real parts tend to "
          f"{cps[-1][0]:.5g} (k = {spec['continuum']['boundary_pd_shear']['modes'][-1]}) "
          f"as the frequency grows: bounded away from 0, consistent with the certificate (whose "
          "rate is conservative). The z-mode is -k/m. The discretisations resolve the low modes "
          "but not the high ones: the modal plant's highest eigenvalue has Re "
          f"{', '.join(f'{v:.3g}' for v in hi)} for N = 8..64 (its basis is built for the tip-mass "
          "boundary condition, not the target one; the PDE value is about "
          f"{cps[-1][0]:.3g}), and on the FD plant the grid-scale modes near the Nyquist frequency "
          f"have max Re {fd_pds[0]:.3g}, {fd_pds[1]:.3g} at dx = 0.05, 0.025: the semi-discrete FD "
          "loop with this shear-rate law is not uniformly exponentially stable in dx although the "
          "PDE loop is.",
          "* **boundary_pd_damped**: every mode decays at about c/(2 rho) = "
          f"{lb.DEFAULT_GAINS['boundary_pd_damped'].c / (2 * spec['params']['rho']):.3g} 1/s, "
          "independent of N (no certificate is claimed here; passivity is).", "",
          "## Recommended defaults (paper scenario: theta_d = 0.5 rad, B1 = 0.301 rad, B2 = 0.02 m)",
          "", "| law | gains |", "|---|---|"]
    for name, g in lb.DEFAULT_GAINS.items():
        L.append(f"| `{name}` | " + ", ".join(f"{k} = {getattr(g, k):g}"
                                              for k in type(g).__dataclass_fields__) + " |")
    L += ["", "The barrier gains are small because the paper starts at e(0) = -0.3 rad with B1 = "
          "0.301 rad: the initial hub barrier torque is kp e/(B1^2 - e^2) = "
          f"{lb.DEFAULT_GAINS['boundary_barrier'].kp * 0.3 / (0.301**2 - 0.3**2):.3g} N m for kp = "
          f"{lb.DEFAULT_GAINS['boundary_barrier'].kp:g}; the linearised stiffnesses are kp/B1^2 = "
          f"{lb.DEFAULT_GAINS['boundary_barrier'].kp / 0.301**2:.3g} N m/rad and kb/B2^2 = "
          f"{lb.DEFAULT_GAINS['boundary_barrier'].kb / 0.02**2:.3g} N/m. Observer weights for the "
          "proof: c0 >= 1/(4 kd k1), cL >= 1/(4 k k2) (any such c0, cL; they are not gains).", "",
          ]
    L += numerics_sections(lam)
    return "\n".join(L)


def _load(path: Path):
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def _section(L: list[str], title: str, path: Path, missing: str):
    """Append the heading ``title`` and, if ``path`` does not exist yet, the line ``missing``; return the
    loaded json (None if missing)."""
    data = _load(path)
    L += [f"## {title}", ""] + ([missing, ""] if data is None else [])
    return data


def _g(v, digits: int = 4) -> str:
    return "-" if v is None else f"{v:.{digits}g}"


def numerics_sections(lam: float) -> list[str]:
    """The plug-ins, the python-control spectra, effort convergence and the comparison, from the
    saved json files (sections say so when a file is absent)."""
    from flexmodal.controllers import get_controller

    L = ["## The plug-ins", "",
         "Registered in `flexmodal/controllers/boundary.py` (laws from `flexmodal/laws/boundary.py`, "
         "numpy backend; `symbolic()` calls the same functions with SymPy). Without stiffness "
         "cancellation the loops keep the beam's highest bending modes (nearly undamped for the PD "
         "variants: at N = 16 the top pair is -0.00024 +- 7259i 1/s), so they declare "
         "`solver_method = \"etd4\"`, which `flexmodal simulate --controller NAME` and `flexmodal "
         "compare` use when no `--method` is given; the paper keeps LSODA (its runs are unchanged).", "",
         "`etd4` (`flexmodal/exponential.py`) is Cox-Matthews' exponential RK4 with the closed loop's "
         "Jacobian at the initial state (`flexmodal/jacobian.py`) as the linear part, integrated exactly "
         "(matrix exponential and phi-functions, once per step size); the stages see only the rest "
         "(disturbances, the barrier laws' nonlinearity). Fixed step, default dt_out/20 = 0.5 ms. "
         "BDF and Radau now receive the same Jacobian (constant for the affine PD loops). Measured on "
         "the 20 s paper scenario: boundary_pd N = 32 took 1477 s with BDF and 16 s with etd4 (peak uL "
         "0.3030402850 / 0.3030402855), FD dx = 0.025 1229 s / 24 s (0.3030561275 / 0.3030561286). "
         "Over 1 s at N = 16 (boundary_pd): BDF 30 245 evaluations / 7.1 s, BDF with the Jacobian "
         "30 881 / 5.1 s, Radau with it 85 095 / 8.7 s, LSODA 68 888 / 3.9 s, etd4 (1 ms) 4 001 / 2.7 s: "
         "the Jacobian saves BDF its finite-difference columns but not its steps, which follow the "
         "undamped top mode; only the exponential step does not. Step check: boundary_barrier N = 16, "
         "1 s, peak uL 2.1210261 / 2.1210210 at 1 / 0.5 ms against 2.1210207 (BDF, rtol 1e-8): "
         "the error falls 15x per halving (fourth order).", "",
         "| controller | measures | inputs | states | solver | claims |", "|---|---|---|---|---|---|"]
    for name in ("paper", "paper_no_u", "boundary_pd", "boundary_pd_shear", "boundary_pd_damped",
                 "boundary_barrier"):
        c = get_controller(name)
        L.append(f"| `{name}` | {', '.join(str(s) for s in c.measures)} | {', '.join(c.inputs)} | "
                 f"{', '.join(n for n, _ in c.states) or '-'} | {c.solver_method or 'LSODA'} | "
                 f"{len(c.claims)} |")
    L += ["", "`boundary_pd_shear` reads the tip shear rate `w_xxx_t@tip` (the w_xxx rows applied to the "
          "field velocities, both plants; `tests/test_boundary_controllers.py` checks it against the "
          "central difference of w_xxx along the plant's flow).", ""]
    lin = _section(L, "Linearised spectra (python-control) and the proof's decay rate", LINEARISED,
                   "Not computed yet (`python -m flexmodal.verification.compare --spectra`).")
    if lin is not None:
        Ns = list(next(iter(lin.values())))
        L += ["`control.linearize` of `flexmodal.linearize.closed_loop_nlsys` at each loop's equilibrium "
              "(PD variants without disturbances; observer-based loops under d0 = dL = 0.2 with matched "
              "estimates), modal plant; largest real part (1/s) of the non-zero eigenvalues. The proof's "
              "lambda bounds V' <= -lambda V, V quadratic in the state, so the state decays at least like "
              "exp(-lambda t/2).", "",
              "| controller | " + " | ".join(f"N = {n}" for n in Ns)
              + f" | slowest at N = {Ns[-1]} | proof |",
              "|---|" + "---|" * (len(Ns) + 2)]
        proof = {"boundary_pd_shear": f"exponential, lambda = {lam:.4g} 1/s: need max Re <= "
                                      f"-{lam / 2:.4g}",
                 "boundary_pd": "exponential estimate fails (asymptotic only)",
                 "boundary_barrier": "bounded; exponential fails",
                 "boundary_pd_damped": "passive (no rate)", "paper_no_u": "field undamped",
                 "paper": "see docs/derivation.md (eq36)"}
        for name, row in lin.items():
            slow = ", ".join(_c(z) for z in row[Ns[-1]].get("slowest", []))
            L.append(f"| `{name}` | " + " | ".join(f"{row[n]['max_real']:.4g}" for n in Ns)
                     + f" | {slow or '-'} | {proof.get(name, '-')} |")
        L += ["", "The PD, barrier (linearised) and paper-without-u loops' largest real part goes to 0 as N "
              "grows (the highest modes are undamped in the limit); shear feedback and distributed "
              "damping converge to a negative rate, consistent with (and faster than) the proof's. The "
              "boundary-controller rows agree with the central-difference matrices of "
              "`docs/controllers/spectrum.json` (a test holds them to 1e-6 relative, 1e-4 for the "
              "nonlinear barrier law).", ""]
    L += decay_section(lam)
    eff = _section(L, "Effort convergence on the paper scenario", EFFORT, "Not measured yet.")
    if eff is not None:
        L += [eff["note"], "",
              "| controller | plant | N or dx | status | peak u0 N m | peak uL N | wall s | command |",
              "|---|---|---|---|---|---|---|---|"]
        for r in eff["runs"]:
            pk = r.get("peaks") or {}
            L.append(f"| `{r['controller']}` | {r['plant']} | {r['size']} | {r.get('status', 'not run')} | "
                     f"{_g(pk.get('u0'), 6)} | {_g(pk.get('uL'), 6)} | {_g(r.get('wall_time_s'), 3)} | "
                     f"`{r['command']}` |")
        L += [""] + effort_ratios(eff) + [""]
    cmp_ = _section(L, "Comparison on the paper scenario", COMPARE, "Not run yet (`flexmodal compare`).")
    if cmp_ is not None:
        quick = " --quick" if cmp_["quick"] else ""
        L += [f"`python -m flexmodal.verification.compare{quick}` (= `flexmodal compare"
              f"{' --quick' if cmp_['quick'] else ''}`): horizon {cmp_['t_final']:g} s, same disturbances, "
              "theta_d, initial state; margins are B - max|e| against the paper's B1 = 0.301 rad and "
              "B2 = 0.02 m for every controller (only `paper` and `boundary_barrier` enforce them; "
              "`paper_no_u` enforces B1, B2). Settling: last exit from the 2 % band of the 0.3 rad step "
              "(- = not settled within the horizon).", "",
              "| controller | N | status | settling s | peak abs(w(L)) m | RMS abs(w(L)) m | margin B1 rad | "
              "margin B2 m | inputs: peak / RMS |", "|---|---|---|---|---|---|---|---|---|"]
        for m in cmp_["runs"]:
            inp = "; ".join(f"{k} {v['peak']:.3g} / {v['rms']:.3g}" for k, v in m["inputs"].items())
            L.append(f"| `{m['controller']}` | {m['n_modes']} | {m['status']} | {_g(m['settling_time_s'])} | "
                     f"{m['w_L_peak']:.4g} | {m['w_L_rms']:.4g} | {m['margin_B1']:.3g} | "
                     f"{m['margin_B2']:.3g} | "
                     f"{inp} |")
        L += ["", "| controller | measures | claims that hold | conditions of the holding claims |",
              "|---|---|---|---|"]
        for name, c in cmp_["controllers"].items():
            conds = sorted({k for cl in c["claims"] if cl["holds"] for k in cl["conditions"]})
            L.append(f"| `{name}` | {', '.join(c['measures'])} | {c['n_hold']}/{c['n']} | "
                     f"{_cell('; '.join(conds)) or '-'} |")
        L += ["", "Figures (N = 16, drawn from the saved json by "
              "`python -m flexmodal.verification.compare --figures`):",
              "", "![theta, w(L) and inputs](controllers/compare_signals.png)", "",
              "![w(x, t) per controller](controllers/compare_field.png)", ""]
    return L


def effort_ratios(eff: dict) -> list[str]:
    """One line per controller and plant: the ratio of the peaks between the two resolutions."""
    by = {}
    for r in eff["runs"]:
        by.setdefault((r["controller"], r["plant"]), []).append(r)
    out = []
    for (name, plant), rows in by.items():
        if len(rows) != 2 or any(not r.get("peaks") for r in rows):
            continue
        a, b = rows
        res = "N 16 -> 32" if plant == "modal" else "dx 0.05 -> 0.025"
        parts = [f"{k} x{b['peaks'][k] / a['peaks'][k]:.4f}" for k in ("u0", "uL") if a["peaks"].get(k)]
        out.append(f"* `{name}`, {plant}, {res}: " + ", ".join(parts))
    out += ["", "Boundary PD (both variants) and the boundary barrier controller: effort converges (ratios "
            "within 10 %, the issue's criterion). The paper's tip effort grows (x8.3 over N 16 -> 32, like "
            "N^3). `paper_no_u` does **not** grow: its peak uL is the t = 0 value 17.46 N at every "
            "resolution, uL(0) = m L theta''(0) = 0.6 (u0(0) + d0(0))/I_h = 0.6 (14.35 + 0.2)/0.5 N (the "
            "channel of eq. (25) vanishes at e2 = w(L) = 0; u0(0) is the hub barrier 1e-3 rad from B1), "
            "and after the first 0.5 s its peak is 1.021 / 1.026 N (N = 16 / 32) "
            "and 0.943 / 1.048 N (dx = 0.05 / 0.025), RMS 0.494 / 0.497 N. The issue expected > 3x because "
            "c. still cancels the tip shear; measured, once u(x) is gone the cancelled shear EI w_xxx(L) "
            "and the tip effort converge (the after-0.5 s FD peaks differ by 11 %, the modal ones by 0.5 %), "
            "so the paper's growth comes with u(x) (which cancels EI w_xxxx at every node, its B3 channel "
            "having B3(0) = 0), not with the tip law alone. The slow test "
            "`test_paper_tip_effort_grows_on_the_paper_scenario[paper_no_u]` states the issue's "
            "expectation and is marked xfail (strict) with these numbers."]
    return out


def decay_section(lam: float) -> list[str]:
    """Decay rates measured from simulation against the proof's lambda (from decay.json)."""
    dec = _load(DECAY)
    L = ["## Decay rate measured from simulation", ""]
    if dec is None:
        return L + ["Not measured yet (`python -m flexmodal.verification.boundary_decay`).", ""]
    Ns = sorted({r["n_modes"] for r in dec["runs"]})
    L += [f"`{dec['command']}`: the paper scenario's initial state without disturbances, "
          f"{dec['t_final']:g} s, etd4, modal plant. Rate = least-squares slope of -ln E_cl (1/s), "
          "E_cl = mechanical energy + kp e^2/2 (barrier: + the two barrier potentials), over 2 s to the end "
          "and over the last quarter. An exponential certificate V' <= -lambda V with V >= c E_cl bounds "
          "E_cl by V(0) e^{-lambda t}/c, so the measured rate cannot be below lambda; an energy rate is "
          "twice the spectrum's |Re|.", "",
          "| controller | " + " | ".join(f"N = {n}: rate (last quarter)" for n in Ns) + " | proof |",
          "|---|" + "---|" * (len(Ns) + 1)]
    proof = {"boundary_pd_shear": f"lambda = {lam:.4g} 1/s",
             "boundary_pd": "no exponential rate (asymptotic)", "boundary_pd_damped": "passive (no rate)",
             "boundary_barrier": "bounded; no exponential rate"}
    names = list(dict.fromkeys(r["controller"] for r in dec["runs"]))
    for name in names:
        rows = {r["n_modes"]: r for r in dec["runs"] if r["controller"] == name}
        L.append(f"| `{name}` | " + " | ".join(
            f"{rows[n]['rate']:.4g} ({rows[n]['rate_last_quarter']:.4g})" if n in rows else "-" for n in Ns)
            + f" | {proof.get(name, '-')} |")
    lin = _load(LINEARISED) or {}
    L += ["", "Twice the largest real part of the python-control linearisation (the energy rate of the "
          "slowest mode), same N:", "",
          "| controller | " + " | ".join(f"N = {n}" for n in Ns) + " |", "|---|" + "---|" * len(Ns)]
    for name in names:
        row = lin.get(name, {})
        L.append(f"| `{name}` | " + " | ".join(
            f"{2 * abs(row[str(n)]['max_real']):.4g}" if str(n) in row else "-" for n in Ns) + " |")
    L += ["", "* `boundary_pd_shear`: the measured rate equals 2 |max Re| to 3-4 digits at every N and "
          f"stays far above the certified lambda = {lam:.4g} 1/s: exponential, as proven (the certificate "
          "is conservative by about 3x).",
          "* `boundary_pd` and `boundary_barrier`: the rate is not constant (2-20 s against the last "
          "quarter) and it does not depend on N: from the paper's initial state (a hub step, beam at rest) "
          "the energy sits in the low modes; the slowest resolved pairs (-0.0031 1/s) and the top mode, "
          "whose real part goes to 0 with N, are barely excited, so 20 s of simulation cannot show the "
          "missing exponential rate that the spectrum and the failed certificate show. The barrier loop's "
          "last-quarter rate 0.15 1/s is its slow rigid-body pole: (I_h + rho L^3/3 + m L^2) s^2 + (kd + k "
          "L^2) s + kp/B1^2 = 0 gives s = -0.0758, energy rate 0.152.",
          "* `boundary_pd_damped`: the last-quarter rate approaches 2 x 0.5 = 1.0 1/s (every mode decays "
          "at about c/(2 rho)).", ""]
    return L


def main(argv: list[str] | None = None) -> int:
    """Write (or with --check compare) docs/controllers.md."""
    p = argparse.ArgumentParser(prog="python -m flexmodal.derivation.controllers_report")
    p.add_argument("--check", action="store_true", help="compare only; exit 1 on difference")
    a = p.parse_args(argv)
    text = controllers_markdown()
    if a.check:
        if not PAGE.exists() or PAGE.read_text(encoding="utf-8") != text:
            print(f"out of date: {PAGE}", file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text, encoding="utf-8")
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
