"""Linear-analysis helpers for the Galerkin plant."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .plant import GalerkinPlant

__all__ = ["modal_input_gains"]

_COLUMNS = {"u0": 0, "uL": 1}


def modal_input_gains(plant: GalerkinPlant, inputs: list[str]) -> np.ndarray:
    """Input gain of every free-hub mode from the named boundary inputs.

    The free-hub modes ``psi_k`` (``K psi = omega^2 M psi``, ``psi^T M psi = 1``; k = 0 is the
    rigid rotation) decouple the undamped plant into ``eta_k'' + omega_k^2 eta_k = b_k^T u``
    with ``b_k = psi_k^T B``.  Because the frequencies are distinct, the plant is controllable
    from ``inputs`` iff every ``|b_k| > 0`` (Hautus test on the second-order form).  This stays
    reliable for large N, where ``rank(ctrb(A, B))`` loses all digits.

    Parameters
    ----------
    plant : GalerkinPlant
        The N-mode plant.
    inputs : list of str
        Any of ``"u0"`` (hub torque) and ``"uL"`` (tip force).

    Returns
    -------
    ndarray, shape (N + 1,)
        ``|b_k|`` (Euclidean norm over the inputs), in kg^-1/2 m^-1 per unit input, ordered
        as the frequencies (rigid mode first).
    """
    try:
        cols = [_COLUMNS[name] for name in inputs]
    except KeyError as exc:
        raise ValueError(f"inputs must be among {sorted(_COLUMNS)}, got {inputs!r}") from exc
    _, psi = scipy.linalg.eigh(plant.stiffness_matrix, plant.mass_matrix)
    B = plant.input_matrix[:, cols]
    return np.linalg.norm(psi.T @ B, axis=1)
