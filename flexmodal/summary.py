"""The JSON summary of a simulation (what ``flexmodal simulate --json`` prints)."""

from __future__ import annotations

import numpy as np

from .results import SimulationResult

__all__ = ["summarize", "DEFAULT_SAMPLE_TIMES"]

#: Times (s) at which :func:`summarize` samples the signals, those beyond the run dropped.
DEFAULT_SAMPLE_TIMES = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0)


def summarize(result: SimulationResult, sample_times=DEFAULT_SAMPLE_TIMES) -> dict:
    """Summary with keys ``status``, ``violation``, ``divergence`` (status ``"diverged"``: signal, x,
    w, limit, t; else None), ``samples``, ``margins``, ``peaks``,
    ``estimation_error_after_2s``, ``n_modes``, ``plant``, ``controller``, ``wall_time_s`` (SI units).

    ``margins`` and ``peaks`` hold what the controller has (the paper's: B1, B2, B3 and u0, uL, u);
    estimation errors are None for a controller without a disturbance observer.
    """
    s = result.signals
    t = s["t"]
    ts = [float(x) for x in sample_times if x <= t[-1] + 1e-9]
    late = t >= 2.0
    err = {}
    for key, name in (("d0", "d0_tilde"), ("dL", "dL_tilde"), ("d", "d_tilde")):
        err[key] = float(np.abs(s[name][late]).max()) if np.any(late) and name in s else None
    return {
        "status": result.status,
        "violation": result.meta.get("violation"),
        "divergence": result.meta.get("divergence"),
        "message": result.meta.get("message"),
        "samples": {
            "t": ts,
            "theta": [float(np.interp(x, t, s["theta"])) for x in ts],
            "w_tip": [float(np.interp(x, t, s["w_tip"])) for x in ts],
            "w_max": [float(np.interp(x, t, s["w_max"])) for x in ts],
        },
        "margins": {k: float(s[f"margin_{k}"].min()) for k in ("B1", "B2", "B3") if f"margin_{k}" in s},
        "peaks": {k: float(np.abs(s[k]).max()) for k in ("u0", "uL", "u") if k in s},
        "estimation_error_after_2s": err,
        "n_modes": result.meta.get("n_modes"),
        "dx": result.meta.get("scenario", {}).get("dx") if result.meta.get("plant") == "fd" else None,
        "plant": result.meta.get("plant"),
        "controller": result.meta.get("controller", "paper"),
        "theta_ddot": result.meta.get("scenario", {}).get("theta_ddot"),
        "t_final_reached": float(t[-1]),
        "wall_time_s": float(result.meta.get("wall_time_s", float("nan"))),
        "nfev": result.meta.get("nfev"),
        "saturation": result.meta.get("saturation", {}),
        "units": {"t": "s", "theta": "rad", "w_tip": "m", "w_max": "m", "B1": "rad", "B2": "m", "B3": "m",
                  "u0": "N m", "uL": "N", "u": "N/m", "d0": "N m", "dL": "N", "d": "N/m"},
    }
