"""Modal-order convergence studies of the Galerkin plant.

* :func:`free_hub_table`: error of the first free-hub frequencies of the N-mode model against
  the exact transcendental roots, N = 1..N_max, with observed rates.
* :func:`closed_loop_study`: closed-loop trajectory error vs N against a converged reference.
"""

from __future__ import annotations

import numpy as np

from flexmodal.free_hub import free_hub_omegas
from flexmodal.params import PAPER_BEAM, BeamParams
from flexmodal.plant import galerkin_plant

__all__ = ["free_hub_table", "format_free_hub_table", "closed_loop_study"]


def free_hub_table(params: BeamParams = PAPER_BEAM, n_max: int = 20, n_freq: int = 5) -> dict:
    """Galerkin free-hub frequencies and relative errors for N = 1..n_max.

    Returns
    -------
    dict
        ``N`` (list), ``exact`` (rad/s, first ``n_freq``), ``galerkin`` and ``rel_error``
        (lists of lists, NaN where N < k), ``rate`` (observed order between N and 2N for the first
        frequency, from the errors above rounding).
    """
    exact = free_hub_omegas(params, n_freq)
    rows, errs = [], []
    for N in range(1, n_max + 1):
        g = galerkin_plant(params, N).free_hub_omegas()
        k = min(N, n_freq)
        row = [float("nan")] * n_freq
        err = [float("nan")] * n_freq
        row[:k] = g[:k].tolist()
        err[:k] = ((g[:k] - exact[:k]) / exact[:k]).tolist()
        rows.append(row)
        errs.append(err)
    e1 = np.array([e[0] for e in errs])
    rates = {}
    for N in range(1, n_max // 2 + 1):
        a, b = e1[N - 1], e1[2 * N - 1]
        if a > 1e-13 and b > 1e-13:
            rates[N] = float(np.log(a / b) / np.log(2))
    return {"N": list(range(1, n_max + 1)), "exact": exact.tolist(), "galerkin": rows, "rel_error": errs,
            "rate_first_between_N_and_2N": rates}


def format_free_hub_table(tab: dict) -> str:
    """Markdown table of :func:`free_hub_table`."""
    n_freq = len(tab["exact"])
    head = "| N | " + " | ".join(f"err omega_{k + 1}" for k in range(n_freq)) + " |"
    lines = [head, "|" + "---|" * (n_freq + 1)]
    for N, err in zip(tab["N"], tab["rel_error"], strict=True):
        cells = ["" if np.isnan(e) else f"{e:.2e}" for e in err]
        lines.append(f"| {N} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("exact (rad/s): " + ", ".join(f"{w:.10g}" for w in tab["exact"]))
    lines.append("observed rate of omega_1 (N -> 2N): " + ", ".join(
        f"N={N}: {r:.2f}" for N, r in tab["rate_first_between_N_and_2N"].items()))
    return "\n".join(lines)


def closed_loop_study(ns=(4, 8, 16, 32), n_ref: int = 64, t_final: float = 20.0, progress=None) -> dict:
    """Closed-loop error vs N (paper scenario) against an N = ``n_ref`` reference.

    Returns max-in-time errors of theta (rad), w(L) (m), w(L/2) (m) and max_x w (m), and the
    peaks of |u0|, |uL|, |u| for each N.
    """
    from flexmodal.scenario import paper_scenario
    from flexmodal.simulate import simulate

    ref = simulate(paper_scenario(n_modes=n_ref, t_final=t_final))
    out = {"N": list(ns), "n_ref": n_ref, "theta": [], "w_tip": [], "w_mid": [], "w_field": [],
           "peak_u0": [], "peak_uL": [], "peak_u": [], "wall_time_s": []}
    mid = ref["x_out"].size // 2
    for N in ns:
        r = simulate(paper_scenario(n_modes=N, t_final=t_final))
        out["theta"].append(float(np.abs(r["theta"] - ref["theta"]).max()))
        out["w_tip"].append(float(np.abs(r["w_tip"] - ref["w_tip"]).max()))
        out["w_mid"].append(float(np.abs(r["w"][:, mid] - ref["w"][:, mid]).max()))
        out["w_field"].append(float(np.abs(r["w"] - ref["w"]).max()))
        for k in ("u0", "uL", "u"):
            out[f"peak_{k}"].append(float(np.abs(r[k]).max()))
        out["wall_time_s"].append(r.meta["wall_time_s"])
        if progress is not None:
            progress(N)
    return out


if __name__ == "__main__":  # pragma: no cover
    import argparse

    argparse.ArgumentParser(prog="python -m flexmodal.verification.modal_convergence",
                            description="Print the Galerkin free-hub frequency convergence table "
                                        "(docs/modal-model.md).").parse_args()
    print(format_free_hub_table(free_hub_table()))
