"""The controller plug-in machinery: registry, the paper plug-in, scenario files, CLI, import hygiene."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexmodal.controllers import Controller, PaperController, get_controller, list_controllers, register
from flexmodal.scenario import paper_scenario
from flexmodal.signals import signals

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).parent.parent


def test_registry_knows_the_paper_controller_and_rejects_unknown_names():
    assert "paper" in list_controllers() and get_controller("paper") is PaperController
    with pytest.raises(ValueError, match="unknown controller 'nope' .*registered: .*paper"):
        get_controller("nope")
    with pytest.raises(ValueError, match="unknown controller"):
        paper_scenario(controller="nope")


def test_register_checks_the_declaration_and_duplicate_names():
    with pytest.raises(TypeError, match="Controller subclass"):
        register(int)

    class Other(Controller):
        name = "paper"
        Gains = PaperController.Gains
        measures = signals("theta")
        inputs = ("u0",)

    with pytest.raises(ValueError, match="already registered"):
        register(Other)
    with pytest.raises(TypeError, match="inputs"):
        type("Bad", (Controller,), {"name": "bad", "measures": (), "inputs": ("torque",)})


def test_gains_of_another_controller_are_rejected():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class G:
        a: float = 1.0

    with pytest.raises(ValueError, match="gains must be Gains for controller 'paper', got G"):
        paper_scenario(gains=G())


def test_derived_feedforward_is_the_laws_coefficient_exactly():
    """du/dtheta'' derived from the single law definition: m L at the tip and rho x on the field."""
    from flexmodal.closedloop import ClosedLoop
    from flexmodal.plant import galerkin_plant

    sc = paper_scenario()
    loop = ClosedLoop(galerkin_plant(sc.beam, 8), sc)
    p = sc.beam
    assert loop._ffL == p.m * p.L
    np.testing.assert_array_equal(loop._ff, p.rho * loop.x)


def test_paper_claims_are_the_ids_its_claim_modules_produce():
    """The paper's ``claims`` are exactly the ids of the groups it owns, not of every group run.

    The checker also runs groups owned by the plant (``model``) and by other controllers (e.g. the
    boundary controllers' ``boundary`` group), so the ids are attributed by owner, group by group.
    """
    import importlib

    from flexmodal.derivation.checks import claim_groups

    groups = claim_groups()
    owners = {g: o for o, g, _ in groups}
    assert owners["model"] == "plant" and owners["observer"] == "paper"
    assert [(g, f) for o, g, f in groups if o == "paper"] == list(PaperController.claim_modules)
    ids: dict[str, list[str]] = {}
    for owner, _group, spec in groups:
        mod, _, fn = spec.partition(":")
        ids.setdefault(owner, []).extend(c.id for c in getattr(importlib.import_module(mod), fn)())
    assert sorted(PaperController.claims) == sorted(ids["paper"])
    others = {i for owner, got in ids.items() if owner != "paper" for i in got}
    assert not others & set(PaperController.claims)  # no claim of another owner is listed as the paper's
    # every shipped controller declares exactly its groups' ids (`flexmodal verify --only` checks the ids
    # against these declarations and the plant's before it runs the checker), and the plant's are
    # declared_claim_ids()'s
    from flexmodal.derivation.checks import declared_claim_ids

    from flexmodal.controllers import get_controller, list_controllers

    for name in list_controllers():
        ctrl = get_controller(name)
        if ctrl.__module__.startswith("flexmodal."):
            assert sorted(ctrl.claims) == sorted(ids.get(name, [])), name
    shipped = {i for o, got in ids.items() for i in got}
    assert shipped <= set(declared_claim_ids())


def test_cli_controllers_json(capsys):
    from flexmodal.cli import main

    assert main(["controllers", "--json"]) == 0
    recs = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    paper = recs["paper"]
    assert paper["inputs"] == ["u0", "uL", "u"]
    assert "w_xxxx@nodes" in paper["measures"] and "w_xx@root" in paper["measures"]
    assert paper["gains"]["mu5"] == 1.7 and paper["gains"]["k1"] == 15.0
    assert "eq36" in paper["claims"] and "eq14" in paper["claims"]


def _summary(argv, capsys):
    from flexmodal.cli import main

    assert main(["simulate", "--json", *argv]) == 0
    s = json.loads(capsys.readouterr().out)
    s.pop("wall_time_s")
    return s


def test_cli_controller_paper_equals_the_default(capsys):
    base = _summary(["--t-final", "2", "--sample-times", "0,1,2", "--modes", "6"], capsys)
    same = _summary(["--t-final", "2", "--sample-times", "0,1,2", "--modes", "6", "--controller", "paper"],
                    capsys)
    assert same == base
    assert set(base) >= {"samples", "peaks", "margins", "estimation_error_after_2s"}


def test_cli_unknown_controller_is_a_usage_error(capsys):
    from flexmodal.cli import main

    assert main(["simulate", "--controller", "nope", "--json"]) == 2
    assert "unknown controller 'nope'" in capsys.readouterr().err


def test_old_scenario_file_loads_and_runs_unchanged():
    """tests/data/paper_scenario_42edcb7.toml is `flexmodal scenario show paper` of commit 42edcb7
    (a [gains] section, no [controller]): it is the paper scenario and runs identically."""
    from dataclasses import replace

    from flexmodal.scenario_file import dump_scenario, load_scenario
    from flexmodal.simulate import simulate

    old = load_scenario(DATA / "paper_scenario_42edcb7.toml")
    assert old.controller == "paper" and old.to_dict() == paper_scenario().to_dict()
    a = simulate(replace(old, t_final=1.0))
    b = simulate(paper_scenario(t_final=1.0))
    for k in ("theta", "w_tip", "u0", "uL", "u"):
        np.testing.assert_array_equal(a[k], b[k])
    new = dump_scenario(old)
    assert "[controller]\nkind = \"paper\"" in new and "[gains]" not in new


def test_controller_section_and_its_errors():
    from flexmodal.scenario_file import parse_scenario

    sc = parse_scenario('[controller]\nkind = "paper"\nk1 = 20\n')
    assert sc.gains.k1 == 20.0 and sc.controller == "paper"
    with pytest.raises(ValueError, match=r"unknown key 'controller.kp' \(allowed: kind, k1"):
        parse_scenario("[controller]\nkp = 1\n")
    with pytest.raises(ValueError, match=r"'controller.kind': unknown controller 'pid'"):
        parse_scenario('[controller]\nkind = "pid"\n')
    with pytest.raises(ValueError, match="not both"):
        parse_scenario("[controller]\nk1 = 2\n[gains]\nk2 = 3\n")


def test_a_simulation_loads_neither_sympy_nor_the_studies():
    code = ("import sys, flexmodal\n"
            "from flexmodal.simulate import simulate\n"
            "for plant in ('modal', 'fd'):\n"
            "    r = simulate(flexmodal.paper_scenario(t_final=0.05, plant=plant))\n"
            "    assert r.status == 'ok'\n"
            "studies = ('flexmodal.verification', 'flexmodal.benchmarks', 'flexmodal.derivation')\n"
            "bad = [m for m in sys.modules if m.split('.')[0] == 'sympy' or m.startswith(studies)]\n"
            "print(bad)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_bench_writes_to_the_current_directory_by_default():
    from flexmodal.cli.bench import DEFAULT_OUT

    assert not Path(DEFAULT_OUT).is_absolute() and Path(DEFAULT_OUT).name == DEFAULT_OUT
