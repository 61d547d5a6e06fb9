"""Compiled signal requests: one matrix-vector product per state block.

Every signal of :mod:`flexmodal.signals` is linear in the plant state: ``theta`` and
``theta_dot`` are state components, deflection quantities are rows applied to the field
position coordinates and rates (``w_t``, ``w_xxx_t``) rows applied to the field velocity coordinates.  A
:class:`Sampler` stacks the rows of a request list once (at construction) so that a call
costs two products and a few slices: no dictionary lookups, no allocation beyond the
outputs.  Plants build samplers through :meth:`flexmodal.plant_protocol.Plant.sampler`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

import numpy as np
import scipy.sparse as sp

from .signals import W_DERIVATIVES, W_RATES, Signal

__all__ = ["Sampler", "StateLayout", "Constant", "SamplerMixin"]

#: Matrices sparser than this are applied as CSR (the FD stencils), denser ones as dense arrays.
_SPARSE_BELOW = 0.3


class Constant:
    """A fixed argument of :meth:`Sampler.reader` (e.g. the field nodes x)."""

    __slots__ = ("value",)

    def __init__(self, value) -> None:
        self.value = value


class StateLayout:
    """Where a plant keeps theta, theta_dot and the field coordinates in its state vector.

    Parameters
    ----------
    theta, theta_dot : int
        Indices of the joint angle and rate.
    position, velocity : slice
        The field position and velocity coordinates (same length).
    """

    __slots__ = ("theta", "theta_dot", "position", "velocity")

    def __init__(self, theta: int, theta_dot: int, position: slice, velocity: slice) -> None:
        self.theta, self.theta_dot, self.position, self.velocity = theta, theta_dot, position, velocity


def _compact(M: np.ndarray, order: str):
    """CSR for sparse stencils, else a dense array in memory ``order``.

    BLAS picks its summation order by the memory layout, so a product's last bits depend on
    it.  The orders used (positions: as stacked, i.e. column-major for mode-shape rows;
    velocities: row-major) are those of the previous version's sensor matrices, which keeps
    the closed loop bit-for-bit reproducible against ``tests/data/ref_*.npz``.
    """
    if M.size and np.count_nonzero(M) < _SPARSE_BELOW * M.size:
        return sp.csr_array(M)
    return np.ascontiguousarray(M) if order == "C" else M


class Sampler:
    """A request list compiled for one plant.

    Parameters
    ----------
    requests : sequence of Signal
        What to read, in output order.
    layout : StateLayout
        The plant's state layout.
    rows : callable
        ``rows(derivative, location) -> ndarray (n_points, n_coords)``: the plant's linear map
        from field coordinates to ``d^k w / dx^k`` at ``location`` (applied to the velocities for
        ``w_t`` with k = 0 and ``w_xxx_t`` with k = 3).

    Attributes
    ----------
    requests : tuple of Signal
    names : tuple of str
        ``Signal.name`` of each request.
    """

    def __init__(self, requests: Sequence[Signal], layout: StateLayout,
                 rows: Callable[[int, object], np.ndarray]) -> None:
        self.requests = tuple(requests)
        self.names = tuple(s.name for s in self.requests)
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"duplicate signal requests: {self.names}")
        self._layout = layout
        pos, vel, plan = [], [], []
        npos = nvel = 0
        for s in self.requests:
            if s.quantity == "theta":
                plan.append((0, layout.theta, 0, True))
            elif s.quantity == "theta_dot":
                plan.append((0, layout.theta_dot, 0, True))
            else:
                rate = s.quantity in W_RATES
                k = W_RATES[s.quantity] if rate else W_DERIVATIVES[s.quantity]
                M = np.atleast_2d(np.asarray(rows(k, s.location), dtype=float))
                scalar = not s.is_field
                if rate:
                    vel.append(M)
                    plan.append((2, nvel, nvel + M.shape[0], scalar))
                    nvel += M.shape[0]
                else:
                    pos.append(M)
                    plan.append((1, npos, npos + M.shape[0], scalar))
                    npos += M.shape[0]
        self._P = _compact(np.vstack(pos).astype(float, copy=False), "K") if pos else None
        self._V = _compact(np.vstack(vel).astype(float, copy=False), "C") if vel else None
        self._plan = tuple(plan)
        self._call = self._compile()

    def __len__(self) -> int:
        return len(self.requests)

    def __call__(self, y: np.ndarray) -> tuple:
        """Values for one state: floats for scalar signals, arrays (n_points,) for fields."""
        return self._call(y)

    def reader(self, make, layout: Sequence | None = None):
        """A per-state reader that returns ``make(*args)`` directly (one call per RHS, no tuple between).

        ``layout`` lists ``make``'s arguments: an int is that request's value, a :class:`Constant` a fixed
        object (e.g. the nodes x); default: the requests in order.
        """
        return self._compile(make, tuple(range(len(self._plan))) if layout is None else tuple(layout))

    def _compile(self, make=None, layout: tuple | None = None):
        """The per-state reader as one straight-line function (the right-hand side calls it every
        step): two products and one call (or tuple) of indexing expressions, as a hand-written sensor
        map would.  The source is generated from integer indices and slices only (never from user text).
        """
        lay = self._layout
        items = []
        for src, i, j, scalar in self._plan:
            if src == 0:
                items.append(f"float(y[{i}])")
            else:
                b = "a" if src == 1 else "v"
                items.append(f"float({b}[{i}])" if scalar else f"{b}[{i}:{j}]")
        body = ["def _call(y):"]
        if self._P is not None:
            body.append("    a = P @ y[pos]")
        if self._V is not None:
            body.append("    v = V @ y[vel]")
        ns = {"P": self._P, "V": self._V, "pos": lay.position, "vel": lay.velocity, "make": make}
        if make is None:
            body.append("    return (" + "".join(f"{e}, " for e in items) + ")")
        else:
            args = []
            for k, arg in enumerate(layout):
                if isinstance(arg, Constant):
                    ns[f"c{k}"] = arg.value
                    args.append(f"c{k}")
                else:
                    args.append(items[int(arg)])
            body.append("    return make(" + ", ".join(args) + ")")
        exec(_code("\n".join(body)), ns)  # noqa: S102  (generated from ints and slices, see above)
        return ns["_call"]

    def many(self, Y: np.ndarray) -> tuple:
        """Values for states ``Y`` of shape (n_t, n_states): scalars as (n_t, 1), fields (n_t, n_points)."""
        lay = self._layout
        a = _rows_apply(self._P, Y[:, lay.position])
        v = _rows_apply(self._V, Y[:, lay.velocity])
        out = []
        for src, i, j, scalar in self._plan:
            if src == 0:
                out.append(Y[:, i][:, None])
            else:
                b = a if src == 1 else v
                out.append(b[:, i][:, None] if scalar else b[:, i:j])
        return tuple(out)

    def as_dict(self, values: tuple) -> dict[str, object]:
        """``{name: value}`` of a call's output."""
        return dict(zip(self.names, values, strict=True))


@functools.lru_cache(maxsize=256)
def _code(source: str):
    """The compiled code object of a reader's source: the same readings of another plant of the same
    layout give the same text, so each text is compiled once (~0.1 ms a reader, 4 a paper run)."""
    return compile(source, "<flexmodal sampler>", "exec")


def _rows_apply(M, X: np.ndarray):
    if M is None:
        return None
    if isinstance(M, np.ndarray):
        return X @ M.T
    return np.asarray((M @ X.T).T)


class SamplerMixin:
    """``sampler``/``sample``/``sample_many`` of :class:`flexmodal.plant_protocol.Plant` from a plant's
    ``layout`` and ``signal_rows`` (shared by both plants)."""

    def sampler(self, requests: Sequence[Signal]) -> Sampler:
        """Compile ``requests`` for this plant (see :class:`Sampler`)."""
        return Sampler(requests, self.layout, self.signal_rows)

    def sample(self, y: np.ndarray, requests: Sequence[Signal]) -> dict[str, object]:
        """``{signal name: value}`` of one state."""
        s = self.sampler(requests)
        return s.as_dict(s(np.asarray(y, dtype=float)))

    def sample_many(self, Y: np.ndarray, requests: Sequence[Signal]) -> dict[str, np.ndarray]:
        """``{signal name: values}`` of states ``Y`` (n_t, n_states): scalars (n_t, 1), fields (n_t, n)."""
        s = self.sampler(requests)
        return s.as_dict(s.many(np.asarray(Y, dtype=float)))
