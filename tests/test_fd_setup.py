"""One solver configuration: the FD plant is configured by the scenario's dx and its SolverSettings."""

from __future__ import annotations

import pytest

from flexmodal.fd_config import MOL_FD, PAPER_FD, FDConfig, FDSetup
from flexmodal.plants import build as build_plant
from flexmodal.scenario import SolverSettings, paper_fd_scenario, paper_scenario


def test_the_old_constructor_returns_the_shared_settings():
    assert FDConfig(dx=0.1, dt=1e-4) == FDSetup(0.1, SolverSettings(method="rk4", dt=1e-4))
    ivp = FDConfig(dx=0.05, dt=1e-3, method="solve_ivp", rtol=1e-9, atol=1e-11, ivp_method="Radau")
    assert ivp == FDSetup(0.05, SolverSettings(method="Radau", rtol=1e-9, atol=1e-11, dt_out=1e-3))
    assert (ivp.adaptive, ivp.dt, ivp.method) == (True, 1e-3, "Radau")
    assert (MOL_FD.adaptive, MOL_FD.dt) == (True, 1e-3)


def test_a_scenario_plant_carries_the_scenario_solver():
    sc = paper_fd_scenario(t_final=0.1)
    plant = build_plant(sc)
    assert plant.config == FDSetup(sc.dx, sc.solver)
    assert plant.config.solver is sc.solver  # the same object: one configuration
    assert PAPER_FD == FDSetup(sc.dx, sc.solver)  # the named paper setting is the paper scenario's
    sc2 = paper_scenario(plant="fd", dx=0.05)
    assert build_plant(sc2).config == FDSetup(0.05, sc2.solver)


@pytest.mark.parametrize("bad", [(0.1, 1e-4), (0.1, None)])
def test_fd_plant_refuses_anything_else(bad):
    from flexmodal.fd_plant import fd_plant

    with pytest.raises(ValueError, match=r"config must be an FDSetup\(dx, SolverSettings\)"):
        fd_plant(config=bad)
