"""Decay rate of the boundary-controlled loops measured from simulation, against the proof's lambda.

Each loop runs on the paper scenario's initial state (theta(0) = 0.2 rad, theta_d = 0.5 rad, beam at
rest) without disturbances, with its preferred integrator (``etd4``).  The closed-loop energy

    E_cl = E (the plant's mechanical energy) + kp e^2/2                        (PD variants)
    E_cl = E + kp/2 ln(B1^2/(B1^2 - e^2)) + kb/2 ln(B2^2/(B2^2 - w(L)^2))     (barrier; observer error 0)

is the part of each proof's V that every state has.  The measured rate is the least-squares slope of
-ln E_cl over a window (default 2-20 s, and its last quarter): for an exponential certificate
``V' <= -lambda V`` with
V >= c E_cl, E_cl(t) <= V(0) e^{-lambda t} / c, so the rate cannot be below lambda; for a loop whose
spectrum has max Re -> 0 the rate is set by the slowest excited modes and shrinks with N when the
high modes are excited.  Energy rates are twice the amplitude rates of the spectra.

``python -m flexmodal.verification.boundary_decay`` writes ``docs/controllers/decay.json``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

__all__ = ["CONTROLLERS", "RESULTS", "closed_loop_energy", "measure", "study", "main"]

#: Controllers measured (registry names).
CONTROLLERS: tuple[str, ...] = ("boundary_pd", "boundary_pd_shear", "boundary_pd_damped", "boundary_barrier")
#: Saved study (read by flexmodal.derivation.controllers_report).
RESULTS = Path(__file__).resolve().parents[1] / "docs" / "controllers" / "decay.json"
N_MODES = (8, 16, 32)


def _scenario(name: str, n_modes: int, t_final: float):
    from flexmodal.controllers import get_controller
    from flexmodal.disturbances import constant_disturbances
    from flexmodal.scenario import paper_scenario

    cls = get_controller(name)
    sc = paper_scenario(controller=name, gains=cls.Gains(), n_modes=n_modes, t_final=t_final,
                        disturbances=constant_disturbances(0.0, 0.0, 0.0))
    return replace(sc, solver=replace(sc.solver, method=cls.solver_method or sc.solver.method))


def closed_loop_energy(name: str, gains, signals: dict, theta_d: float) -> np.ndarray:
    """E_cl(t), J: the plant's energy plus the controller's potential (module docstring)."""
    e = signals["theta"] - theta_d
    E = np.asarray(signals["energy"], dtype=float)
    if name == "boundary_barrier":
        wL = signals["w_tip"]
        return (E + gains.kp / 2 * np.log(gains.B1**2 / (gains.B1**2 - e**2))
                + gains.kb / 2 * np.log(gains.B2**2 / (gains.B2**2 - wL**2)))
    return E + gains.kp * e**2 / 2


def measure(name: str, n_modes: int, t_final: float = 20.0,
            window: tuple[float, float] = (2.0, 20.0)) -> dict:
    """One run: the fitted energy decay rate (1/s) over ``window`` and over its last quarter."""
    from flexmodal.simulate import simulate

    sc = _scenario(name, n_modes, t_final)
    r = simulate(sc)
    s = r.signals
    t = s["t"]
    E = closed_loop_energy(name, sc.gains, s, sc.theta_d)

    def rate(a, b):
        k = (t >= a - 1e-9) & (t <= b + 1e-9)
        return float(-np.polyfit(t[k], np.log(E[k]), 1)[0])

    a, b = window
    return {"controller": name, "n_modes": n_modes, "status": r.status, "t_final": float(t[-1]),
            "E0": float(E[0]), "E_end": float(E[-1]), "rate": rate(a, b),
            "rate_last_quarter": rate(b - (b - a) / 4, b), "window": [a, b],
            "wall_time_s": float(r.meta["wall_time_s"]), "method": sc.solver.method}


def study(controllers=CONTROLLERS, n_modes=N_MODES, t_final: float = 20.0, progress=None) -> dict:
    """Every controller at every N; the certified lambda where the checker has one."""
    from flexmodal.derivation.boundary import pds_certificate

    runs = []
    for name in controllers:
        for N in n_modes:
            if progress:
                progress(f"{name} N = {N}")
            runs.append(measure(name, N, t_final, (2.0, t_final)))
    return {"t_final": t_final, "runs": runs,
            "proof_lambda": {"boundary_pd_shear": float(pds_certificate()["lambda"])},
            "command": "python -m flexmodal.verification.boundary_decay"}


def main(argv: list[str] | None = None) -> int:
    """Write the saved study (``--out`` elsewhere)."""
    p = argparse.ArgumentParser(prog="python -m flexmodal.verification.boundary_decay")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    out = Path(a.out or RESULTS)
    res = study(progress=lambda m: print(m, flush=True))
    for r in res["runs"]:
        print(f"{r['controller']:<20} N = {r['n_modes']:>3}  rate {r['rate']:.5g} 1/s  "
              f"(last quarter {r['rate_last_quarter']:.5g})  {r['wall_time_s']:.1f} s")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
