"""Simulation results: named signals with units, saved and reloaded as data.

A :class:`SimulationResult` holds time series (``t`` plus scalar signals), fields on the
uniform output grid ``x_out`` (deflection and rate: ``w``, ``w_t``, ``margin_B3_out``), fields on
the plant's field nodes ``x_nodes`` (distributed control, disturbance, estimate, error, barrier
margins: ``u``, ``d``, ``d_hat``, ``d_tilde``, ``margin_B3_nodes``; the two grids differ, e.g. 51
and 56 points on the paper scenario, and the saved metadata name each field's grid) and
metadata (scenario, package version, status, violation report, wall time).  Files are
``.npz`` (arrays) with the metadata as a JSON string inside, so one file is complete.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["SimulationResult", "UNITS", "GRIDS", "load_result", "grids", "first_samples"]

#: Units of every signal a result may hold.
UNITS: dict[str, str] = {
    "t": "s", "x_out": "m", "x_nodes": "m",
    "theta": "rad", "theta_dot": "rad/s", "theta_ddot": "rad/s^2",
    "w_tip": "m", "w_t_tip": "m/s", "w_max": "m",
    "u0": "N m", "uL": "N", "d0": "N m", "dL": "N",
    "d0_hat": "N m", "dL_hat": "N", "d0_tilde": "N m", "dL_tilde": "N",
    "margin_B1": "rad", "margin_B2": "m", "margin_B3": "m",
    "V1": "1", "V2": "1", "V3": "1", "V_ob": "1", "V": "1",
    "w": "m", "w_t": "m/s", "margin_B3_out": "m",
    "u": "N/m", "d": "N/m", "d_hat": "N/m", "d_tilde": "N/m", "margin_B3_nodes": "m",
    "u_max": "N/m", "energy": "J", "power": "W",
}

#: Scalar time series, in a stable order.
SCALARS = ("theta", "theta_dot", "theta_ddot", "w_tip", "w_t_tip", "w_max", "u0", "uL", "u_max",
           "d0", "dL", "d0_hat", "dL_hat", "d0_tilde", "dL_tilde", "margin_B1", "margin_B2",
           "margin_B3", "V1", "V2", "V3", "V_ob", "V")
#: Fields sampled on x_out, shape (n_t, n_x_out).
OUT_FIELDS = ("w", "w_t", "margin_B3_out")
#: Fields sampled on x_nodes, shape (n_t, n_nodes).
NODE_FIELDS = ("u", "d", "d_hat", "d_tilde", "margin_B3_nodes")
#: The signals that are grids, not time series: every other signal has one row per sample.
GRIDS = ("x_out", "x_nodes")


@dataclass(eq=False)
class SimulationResult:
    """Named signals of one simulation.

    Attributes
    ----------
    signals : dict of str to ndarray
        ``t``, ``x_out``, ``x_nodes`` and every name in ``SCALARS``, ``OUT_FIELDS`` and
        ``NODE_FIELDS`` (units in :data:`UNITS`).
    meta : dict
        ``status`` ("ok", "barrier_violated", "non_finite", "diverged": the beam deflection reached
        ``solver.divergence_limit * L``), ``violation`` (time, bound, margin) or None,
        ``divergence`` (signal, x, w, limit, t) or None, ``message``, ``scenario`` (dict),
        ``version``, ``plant``, ``n_modes``, ``wall_time_s``, ``nfev``.
    """

    signals: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        return self.signals["t"]

    @property
    def status(self) -> str:
        """How the run ended."""
        return self.meta.get("status", "ok")

    def units(self, name: str) -> str:
        """Unit of a signal."""
        return {**UNITS, **self.meta.get("signal_units", {})}[name]

    def save(self, path):
        """Write ``path`` (``.npz``, or an open binary file) holding every signal and the metadata.

        The metadata (JSON, array ``__meta__``) hold ``units`` and ``grids``: for each field,
        the name of the grid its columns are sampled on (``x_out`` or ``x_nodes``).
        """
        units = {**UNITS, **self.meta.get("signal_units", {})}
        meta = json.dumps({**self.meta, "units": {k: units.get(k, "") for k in self.signals},
                           "grids": grids(self.signals)})
        if hasattr(path, "write"):
            np.savez_compressed(path, __meta__=np.array(meta), **self.signals)
            return path
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, __meta__=np.array(meta), **self.signals)
        return path

    def to_timeresponse(self, signals: tuple[str, ...] = ("theta", "theta_dot", "w_tip", "u0", "uL")):
        """Scalar signals (one value per sample, e.g. theta, w_tip, u0) as a
        ``control.TimeResponseData`` with the outputs named as here.

        Fields are on two different grids and are not accepted: ``w``, ``w_t`` and
        ``margin_B3_out`` have one column per point of ``x_out`` (the uniform output grid,
        ``n_x_out`` points), ``u``, ``d``, ``d_hat``, ``d_tilde`` and ``margin_B3_nodes`` one column
        per point of ``x_nodes`` (the plant's field nodes: Gauss nodes of the modal plant, grid
        nodes of the FD plant); ``meta["grids"]`` of a saved file says the same.  Take a column
        yourself, e.g. ``result["u"][:, j]`` at ``x = result["x_nodes"][j]``.
        """
        import control

        on_grid = grids(self.signals)
        for s in signals:
            if s in on_grid:
                raise ValueError(f"{s!r} is a field on {on_grid[s]}, not a scalar signal; "
                                 f"take a column, e.g. result[{s!r}][:, j] at x = result[{on_grid[s]!r}][j]")
        y = np.vstack([self.signals[s] for s in signals])
        return control.TimeResponseData(self.t, y, output_labels=list(signals), issiso=False,
                                        title=f"flexmodal {self.meta.get('plant', '')}")


def grids(signals) -> dict[str, str]:
    """For each field in ``signals``, the grid its columns are on: ``"x_out"`` (w, w_t,
    margin_B3_out: the uniform output grid) or ``"x_nodes"`` (u, d, d_hat, d_tilde,
    margin_B3_nodes: the plant's field nodes).  Scalars (one value per sample) are not listed."""
    out = {k: "x_out" for k in OUT_FIELDS if k in signals}
    out.update({k: "x_nodes" for k in NODE_FIELDS if k in signals})
    return out


def first_samples(signals: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The signals of the first ``n`` samples (views): each time series' first ``n`` rows, the
    :data:`GRIDS` as they are."""
    return {k: v if k in GRIDS else v[:n] for k, v in signals.items()}


def load_result(path: str | Path) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.save`."""
    with np.load(Path(path), allow_pickle=False) as f:
        meta = json.loads(str(f["__meta__"]))
        signals = {k: f[k] for k in f.files if k != "__meta__"}
    meta.pop("units", None)
    meta.pop("grids", None)
    return SimulationResult(signals, meta)
