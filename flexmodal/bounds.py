"""Output constraints: |theta - theta_d| < B1, |w(L)| < B2, |w(x)| < B3(x)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ._validate import check_real

__all__ = ["Bounds", "paper_bounds"]


@dataclass(frozen=True, eq=False)
class Bounds:
    """The prescribed bounds of Theorem 2.

    Parameters
    ----------
    B1 : float
        Bound on |theta - theta_d|, rad, > 0.
    B2 : float
        Bound on |w(L)|, m, > 0.
    B3 : callable
        Bound on |w(x)| as a vectorised function of x (m -> m); must be > 0 on (0, L]
        (B3(0) = 0 is allowed: w(0) = 0 there).
    B3_source : str
        Human-readable formula of B3 (kept in results and scenario files).
    """

    B1: float = field(metadata={"doc": "rad, bound on |theta - theta_d|, > 0"})
    B2: float = field(metadata={"doc": "m, bound on |w(L)|, > 0"})
    B3: Callable[[np.ndarray], np.ndarray] = field(repr=False, metadata={
        "doc": "m, bound on |w(x)|, formula in x, > 0 on (0, L]", "formula": ("x",)})
    B3_source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "B1", check_real("B1", self.B1, lo=0.0, lo_open=True))
        object.__setattr__(self, "B2", check_real("B2", self.B2, lo=0.0, lo_open=True))
        if not callable(self.B3):
            raise ValueError("B3 must be a function of x")

    def B3_at(self, x: np.ndarray) -> np.ndarray:
        """B3 at points x (m), broadcast to x's shape."""
        x = np.asarray(x, dtype=float)
        return np.broadcast_to(np.asarray(self.B3(x), dtype=float), x.shape).copy()

    def validate(self, L: float, n: int = 2001) -> None:
        """Raise ``ValueError`` unless B3 is finite and > 0 on (0, L] (checked on n points)."""
        x = np.linspace(0.0, L, n)[1:]
        b = self.B3_at(x)
        bad = ~np.isfinite(b) | (b <= 0)
        if np.any(bad):
            x0, b0 = float(x[bad][0]), float(b[bad][0])
            raise ValueError(f"B3 must be finite and > 0 on (0, L]; B3({x0:.4g}) = {b0!r}"
                             f" ({self.B3_source or 'B3'})")

    def to_dict(self) -> dict[str, object]:
        """Serializable description."""
        return {"B1": self.B1, "B2": self.B2, "B3": self.B3_source}


def paper_bounds() -> Bounds:
    """Section 5: B1 = 0.301 rad, B2 = 0.02 m, B3(x) = 0.1 (exp(0.2 x) - 1) m."""
    return Bounds(0.301, 0.02, lambda x: 0.1 * (np.exp(0.2 * np.asarray(x)) - 1.0),
                  "0.1*(exp(0.2*x) - 1)")
