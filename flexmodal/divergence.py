"""The divergence guard: a run whose beam deflection leaves the model's range stops.

The plants are Euler-Bernoulli beams linearised about the undeformed shape (small deflection,
small slope).  A deflection |w(x, t)| of the order of the beam's length L is outside that model by
orders of magnitude, so a run whose deflection reaches ``solver.divergence_limit * L`` (default
1, i.e. |w| = L) anywhere on the beam has diverged: what it computes after that is no longer the
beam.  A digital loop can grow to 1e240 without any value becoming non-finite, so this guard,
not the non-finite check, is what stops such runs.

The hub angle theta is not guarded: a hub may legitimately turn through many radians.

The guard reads w at the plant's field nodes and at the tip (a linear map of the state), after
every integrator step (:func:`flexmodal.integrate.integrate`) and every sample of the digital
loop (:mod:`flexmodal.implementation.sampled_loop`); the crossing is located inside the step.
:func:`truncate_diverged` applies the same criterion to samples computed elsewhere (the
compiled path), stopping them at the first sample beyond the limit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DeflectionGuard", "DIVERGED", "truncate_diverged"]

#: The status of a run stopped by the guard.
DIVERGED = "diverged"


class DeflectionGuard:
    """Margins ``limit - |w(x_j)|`` at the field nodes and the tip (m); all must stay positive.

    Parameters
    ----------
    plant : flexmodal.plant_protocol.Plant
        The plant whose state is read (the first ``plant.n_states`` entries of a state vector).
    L : float
        Beam length, m.
    ratio : float
        ``solver.divergence_limit``: the limit is ``ratio * L`` (m).
    """

    def __init__(self, plant, L: float, ratio: float) -> None:
        self.x = np.append(np.asarray(plant.x_nodes, dtype=float), float(L))
        self.limit = float(ratio) * float(L)
        self.ratio = float(ratio)
        self._rows = np.vstack([plant.signal_rows(0, "nodes"), plant.signal_rows(0, "tip")])
        self._pos = plant.layout.position

    def deflection(self, y: np.ndarray) -> np.ndarray:
        """w (m) at ``self.x`` for one state."""
        return self._rows @ np.asarray(y, dtype=float)[self._pos]

    def margins(self, y: np.ndarray) -> np.ndarray:
        """``limit - |w(x_j)|`` (m) for one state; the run diverges when one reaches 0."""
        return self.limit - np.abs(self.deflection(y))

    def event(self, y: np.ndarray, t: float) -> dict:
        """Where and when the limit was reached: ``{"signal", "x", "w", "limit", "t"}`` (SI)."""
        w = self.deflection(y)
        j = int(np.argmax(np.abs(w)))
        return {"signal": "w", "x": float(self.x[j]), "w": float(w[j]), "limit": self.limit, "t": float(t)}

    def message(self, y: np.ndarray, t: float) -> str:
        """One line naming the signal, where, when and the limit."""
        e = self.event(y, t)
        return (f"diverged: signal w reached |w(x = {e['x']:.4g} m)| = {abs(e['w']):.4g} m at t = {t:.6g} s "
                f"(limit divergence_limit * L = {self.limit:.4g} m: outside the small-deflection beam model)")

    def check_initial(self, y0: np.ndarray) -> None:
        """Raise ``ValueError`` if the initial deflection is already at or beyond the limit."""
        if np.any(self.margins(y0) <= 0):
            e = self.event(y0, 0.0)
            raise ValueError(f"the initial deflection |w(x = {e['x']:.4g} m)| = {abs(e['w']):.4g} m is at or "
                             f"beyond solver.divergence_limit * L = {self.limit:.4g} m")


def truncate_diverged(out, guard: DeflectionGuard, w_max: np.ndarray | None = None):
    """``out`` (an :class:`~flexmodal.integrate.IntegrationOutcome`) stopped at its first sample
    beyond the guard's limit, with status :data:`DIVERGED`; unchanged if none is, or if it has
    already stopped on the guard.

    ``w_max`` (one per sample, m): the largest |w| over the guard's points (the nodes and the tip),
    if the caller has the deflections there already (the compiled path's sensor rows); else they
    are computed from ``out.Y``.  A NaN deflection is not beyond (as in the comparison of each point):
    take the maximum with ``numpy.fmax``."""
    if out.status == DIVERGED or out.Y.size == 0:
        return out
    if w_max is None:
        beyond = np.flatnonzero((np.abs(out.Y[:, guard._pos] @ guard._rows.T) > guard.limit).any(axis=1))
    else:
        beyond = np.flatnonzero(np.asarray(w_max) > guard.limit)
    if beyond.size == 0:
        return out
    k = int(beyond[0])
    from dataclasses import replace

    t_k = float(out.t[k])
    return replace(out, t=out.t[:k + 1], Y=out.Y[:k + 1], status=DIVERGED, event=guard.event(out.Y[k], t_k),
                   message=guard.message(out.Y[k], t_k))
