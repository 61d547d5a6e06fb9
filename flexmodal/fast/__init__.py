"""The compiled fast path of the closed loop (optional: needs numba, ``pip install flexmodal[fast]``).

``simulate_fast(scenario)`` (or ``simulate(scenario, backend="fast")``) returns the same
:class:`~flexmodal.results.SimulationResult` as :func:`flexmodal.simulate.simulate`, with the
time integration compiled.  Modules: :mod:`.codegen` (generator of the law kernels from the
paper plug-in's laws with the SymPy backend, run by hand), ``_generated_paper`` (its committed
output), :mod:`.model` (the plant's operators and the scenario's parameters as arrays),
:mod:`.kernels` (numba closed-loop right-hand side), :mod:`.blas` and :mod:`.vmath` (the
BLAS products and the vector sine it calls), :mod:`.stepper` (compiled DOP853 and RK4),
:mod:`.api`.
"""

from .api import simulate_fast

__all__ = ["simulate_fast"]
