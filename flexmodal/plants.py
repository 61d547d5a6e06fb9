"""Plants by name: the builders :func:`flexmodal.simulate.build_plant` and the CLI's ``--plant`` use.

A builder takes a :class:`~flexmodal.scenario.Scenario` and returns a
:class:`~flexmodal.plant_protocol.Plant`; its module is imported only when the plant is built, so a
modal run never loads the FD code (and vice versa).  ``"modal"`` is the Galerkin plant with
``n_modes``; ``"fd"`` the finite-difference plant with grid ``dx`` (its RK4 stability limit is
checked against a fixed ``solver.dt``).
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["PLANT_BUILDERS", "register_plant", "plant_names", "build"]


def _modal(scenario):
    from .plant import galerkin_plant

    return galerkin_plant(scenario.beam, scenario.n_modes)


def _fd(scenario):
    from .fd_config import FDSetup
    from .fd_plant import fd_plant

    return fd_plant(scenario.beam, FDSetup(scenario.dx, scenario.solver))  # the scenario's one solver config


#: Plant name -> builder ``scenario -> Plant``.
PLANT_BUILDERS: dict[str, Callable] = {"modal": _modal, "fd": _fd}


def register_plant(name: str, builder: Callable) -> None:
    """Add a plant builder under ``name`` (``Scenario.plant``, ``--plant``)."""
    if not name or not isinstance(name, str):
        raise ValueError(f"plant name must be a non-empty string, got {name!r}")
    PLANT_BUILDERS[name] = builder


def plant_names() -> tuple[str, ...]:
    """Registered plant names."""
    return tuple(PLANT_BUILDERS)


def build(scenario):
    """The plant ``scenario.plant`` names, built for the scenario."""
    try:
        builder = PLANT_BUILDERS[scenario.plant]
    except KeyError:
        known = ", ".join(PLANT_BUILDERS)
        raise ValueError(f"plant must be one of {known}, got {scenario.plant!r}") from None
    return builder(scenario)
