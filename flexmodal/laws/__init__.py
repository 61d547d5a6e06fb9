"""The observer (eq. 14) and the barrier controller (eqs. 24-26) as pointwise field laws.

Written once, as functions of measurements and observer states, vectorised over the field
nodes; both plants (modal and finite-difference) are driven through them unchanged.  The
SymPy forms in :mod:`derivation.laws` are proven equal to these in ``tests/test_laws_sympy.py``.
"""

from .barrier import barrier_log, channel
from .controller import BarrierController, ControlOutput
from .observer import DisturbanceObserver, Estimates

__all__ = ["barrier_log", "channel", "BarrierController", "ControlOutput", "DisturbanceObserver",
           "Estimates"]
