"""Boundary and distributed disturbances d0(t), dL(t), d(x, t)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Disturbances", "paper_disturbances", "constant_disturbances"]


@dataclass(frozen=True, eq=False)
class Disturbances:
    """Disturbances acting on the hub (N m), the tip (N) and along the beam (N/m).

    Parameters
    ----------
    d0 : callable
        ``d0(t)``, hub torque disturbance, N m.
    dL : callable
        ``dL(t)``, tip force disturbance, N.
    d : callable
        ``d(x, t)``, distributed force disturbance, N/m, vectorised in x.
    sources : dict
        Formula text of each (for results and scenario files).
    """

    d0: Callable[[float], float] = field(repr=False, metadata={
        "doc": "N m, hub torque disturbance, formula in t", "formula": ("t",)})
    dL: Callable[[float], float] = field(repr=False, metadata={
        "doc": "N, tip force disturbance, formula in t", "formula": ("t",)})
    d: Callable[[np.ndarray, float], np.ndarray] = field(repr=False, metadata={
        "doc": "N/m, distributed disturbance, formula in x and t", "formula": ("x", "t")})
    sources: dict[str, str] = field(default_factory=dict)

    def at(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(d0, dL, d(x)) at time t (s) and points x (m)."""
        d = self.d(x, t)
        if not (isinstance(d, np.ndarray) and d.shape == np.shape(x)):
            d = np.broadcast_to(np.asarray(d, dtype=float), np.shape(x))
        return float(self.d0(t)), float(self.dL(t)), d

    def at_many(self, t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(d0, dL, d) at many times: shapes (n_t, 1), (n_t, 1), (n_t, len(x)).

        Calls the functions once with ``t`` as a column if they accept arrays (formulas and numpy
        expressions do); otherwise falls back to one call per time.
        """
        tc = np.asarray(t, dtype=float).reshape(-1, 1)
        shape = (tc.shape[0], np.size(x))
        try:
            with np.errstate(all="ignore"):
                d0 = np.broadcast_to(np.asarray(self.d0(tc), dtype=float), tc.shape)
                dL = np.broadcast_to(np.asarray(self.dL(tc), dtype=float), tc.shape)
                d = np.broadcast_to(np.asarray(self.d(x, tc), dtype=float), shape)
        except (TypeError, ValueError):
            vals = [self.at(float(ti), x) for ti in tc[:, 0]]
            d0 = np.array([v[0] for v in vals])[:, None]
            dL = np.array([v[1] for v in vals])[:, None]
            d = np.array([v[2] for v in vals]).reshape(shape)
        return d0, dL, d

    def to_dict(self) -> dict[str, str]:
        """Serializable description (formula text)."""
        return dict(self.sources)


def _boundary(t):
    if isinstance(t, float):  # the right-hand side calls with a float: math is ~10x cheaper
        return 0.2 + 0.01 * math.sin(0.1 * math.pi * t) + 0.02 * math.sin(0.2 * math.pi * t)
    return 0.2 + 0.01 * np.sin(0.1 * np.pi * t) + 0.02 * np.sin(0.2 * np.pi * t)


def paper_disturbances() -> Disturbances:
    """Section 5: d0 = dL = 0.2 + 0.01 sin(0.1 pi t) + 0.02 sin(0.2 pi t), d = 0.02 sin(0.5 pi x t)."""
    b = "0.2 + 0.01*sin(0.1*pi*t) + 0.02*sin(0.2*pi*t)"
    return Disturbances(_boundary, _boundary, lambda x, t: 0.02 * np.sin(0.5 * np.pi * np.asarray(x) * t),
                        {"d0": b, "dL": b, "d": "0.02*sin(0.5*pi*x*t)"})


def constant_disturbances(d0: float = 0.0, dL: float = 0.0, d: float = 0.0) -> Disturbances:
    """Constant disturbances (the setting of Assumption 3)."""
    return Disturbances(lambda t: d0, lambda t: dL, lambda x, t: np.full(np.shape(x), float(d)),
                        {"d0": repr(float(d0)), "dL": repr(float(dL)), "d": repr(float(d))})
