"""flexmodal: model, verify and control a PDE flexible-link manipulator.

Data path: :mod:`flexmodal.params` -> :mod:`flexmodal.modes` -> :mod:`flexmodal.plant`
-> :mod:`flexmodal.laws` -> :mod:`flexmodal.closedloop` -> :mod:`flexmodal.results`
-> :mod:`flexmodal.figures`.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .params import PAPER_BEAM, BeamParams

__all__ = ["__version__", "BeamParams", "PAPER_BEAM"]
