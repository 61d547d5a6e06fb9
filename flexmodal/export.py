"""python-control export of the open-loop Galerkin plant.

:func:`plant_ss` returns a :class:`control.StateSpace` whose inputs, outputs and states
carry the signal names used across flexmodal, so that python-control's analysis tools
(``bode_plot``, ``ctrb``, ``lqr``, ``interconnect``) can be used by name.
"""

from __future__ import annotations

import control
import numpy as np

from .params import BeamParams
from .plant import GalerkinPlant, galerkin_plant

__all__ = ["plant_ss", "OUTPUTS", "INPUTS"]

#: Input names and units: hub torque (N m), tip force (N), and the boundary disturbances.
INPUTS: tuple[str, ...] = ("u0", "uL", "d0", "dL")
#: Output names and units.
OUTPUTS: tuple[str, ...] = ("theta", "theta_dot", "w_tip", "tip_position", "w_xx0")

_UNITS = {
    "u0": "N m", "uL": "N", "d0": "N m", "dL": "N",
    "theta": "rad", "theta_dot": "rad/s", "w_tip": "m", "tip_position": "m", "w_xx0": "1/m",
}


def plant_ss(
    params: BeamParams, n_modes: int, *, plant: GalerkinPlant | None = None, name: str = "flexlink"
) -> control.StateSpace:
    """Linear N-mode model of the open-loop plant as a named ``control.StateSpace``.

    Parameters
    ----------
    params : BeamParams
        The physical parameters.
    n_modes : int
        Number of elastic modes N.
    plant : GalerkinPlant, optional
        A plant already built for ``params`` and ``n_modes`` (avoids rebuilding).
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Inputs ``u0`` (hub torque, N m), ``uL`` (tip force, N), ``d0``, ``dL`` (the
        matching disturbances, same units); outputs ``theta`` (rad), ``theta_dot`` (rad/s),
        ``w_tip`` = w(L) (m), ``tip_position`` = L theta + w(L) (m), ``w_xx0`` = root
        curvature (1/m); states as :func:`flexmodal.plant.state_names`.  Its poles are a
        double pole at 0 (rigid rotation) and ``+-i omega_k`` of
        :meth:`GalerkinPlant.free_hub_omegas`.

    Examples
    --------
    >>> from flexmodal import PAPER_BEAM
    >>> sys = plant_ss(PAPER_BEAM, 4)
    >>> sys.input_labels[:2], sys.output_labels[2]
    (['u0', 'uL'], 'w_tip')
    """
    if plant is None:
        plant = galerkin_plant(params, n_modes)
    n = plant.n_dof
    Minv = np.linalg.inv(plant.mass_matrix)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ plant.stiffness_matrix
    Bq = plant.input_matrix[:, :2]            # u0, uL columns of the generalised-force map
    B = np.zeros((2 * n, 4))
    B[n:, 0:2] = Minv @ Bq
    B[n:, 2:4] = Minv @ Bq                    # disturbances enter where the inputs do
    L = params.L
    phi_tip = plant.modes.shapes(L)[:, 0]
    C = np.zeros((5, 2 * n))
    C[0, 0] = 1.0
    C[1, n] = 1.0
    C[2, 1:n] = phi_tip
    C[3, 0] = L
    C[3, 1:n] = phi_tip
    C[4, 1:n] = plant.modes.shapes(0.0, 2)[:, 0]
    D = np.zeros((5, 4))
    return control.ss(A, B, C, D, inputs=list(INPUTS), outputs=list(OUTPUTS),
                      states=plant.state_names, name=name)


def units(signal: str) -> str:
    """SI unit of a named input or output of :func:`plant_ss`."""
    return _UNITS[signal]
