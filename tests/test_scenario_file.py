"""Scenario files: the TOML format, round trips, keyed errors, and `flexmodal scenario`."""

import json
import pickle
import subprocess
import sys
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from flexmodal.bounds import paper_bounds
from flexmodal.cli import main
from flexmodal.disturbances import constant_disturbances, paper_disturbances
from flexmodal.gains import PAPER_GAINS
from flexmodal.params import BeamParams
from flexmodal.scenario import InitialConditions, SolverSettings, paper_scenario
from flexmodal.scenario_file import SECTIONS, dump_scenario, load_scenario, parse_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
PAPER_TEXT = dump_scenario(paper_scenario())


# ----------------------------------------------------------------------------- round trips


def test_paper_round_trip_to_dict():
    sc = paper_scenario()
    assert parse_scenario(PAPER_TEXT).to_dict() == sc.to_dict()


def test_dump_parse_dump_is_byte_identical():
    assert dump_scenario(parse_scenario(PAPER_TEXT)) == PAPER_TEXT


def test_from_dict_accepts_to_dict():
    sc = paper_scenario(solver=SolverSettings(method="rk4", dt=1e-3))
    assert scenario_from_dict(sc.to_dict()).to_dict() == sc.to_dict()


def test_round_trip_of_a_modified_scenario():
    sc = paper_scenario(
        name='lab "A"\\1\tä', theta_d=-0.25, t_final=1 / 3,
        beam=BeamParams(rho=0.1 + 0.2, L=1.25, EI=2e-7, I_h=12345.678901234567, m=0.0),
        gains=replace(PAPER_GAINS, mu5=2 / 3, gamma3=1e300),
        n_modes=5, plant="fd", dx=0.05, theta_ddot="estimate",
        disturbances=constant_disturbances(0.1, -0.2, 0.3),
        initial=parse_scenario('[initial]\ntheta = -0.1\nw0 = "0.001*x**2"\nw_t0 = 0').initial,
        solver=SolverSettings(method="rk4", dt=1e-4, dt_out=0.02, n_x_out=11),
    )
    text = dump_scenario(sc)
    back = parse_scenario(text)
    assert back.to_dict() == sc.to_dict()
    assert dump_scenario(back) == text
    assert back.initial.sources == {"w0": "0.001*x**2", "w_t0": "0.0"}


def test_dump_is_complete_commented_and_valid_toml():
    data = tomllib.loads(PAPER_TEXT)
    assert set(data) == set(SECTIONS)
    lines = PAPER_TEXT.splitlines()
    for section, keys in SECTIONS.items():
        for key in keys:
            found = [ln for ln in lines if ln.lstrip("# ").startswith(f"{key} = ")]
            assert len(found) >= 1 and "  # " in found[0], (section, key)
    # the unset keys are written as comments, everything else as values
    assert set(data["solver"]) == set(SECTIONS["solver"]) - {"dt"}
    assert set(data["initial"]) == set(SECTIONS["initial"]) - {"w0", "w_t0"}
    assert "N m^2" in PAPER_TEXT and "kg m^2" in PAPER_TEXT


def test_shipped_paper_toml_is_the_dump():
    shipped = resources.files("flexmodal").joinpath("scenarios/paper.toml").read_text("utf-8")
    assert shipped == PAPER_TEXT


def test_formulas_evaluate_like_the_paper_functions():
    sc, ref_d, ref_b = parse_scenario(PAPER_TEXT), paper_disturbances(), paper_bounds()
    x = np.linspace(0.0, 1.0, 41)
    for t in (0.0, 0.37, 5.0, 19.9):
        got, want = sc.disturbances.at(t, x), ref_d.at(t, x)
        np.testing.assert_allclose(got[0], want[0], rtol=1e-15)
        np.testing.assert_allclose(got[1], want[1], rtol=1e-15)
        np.testing.assert_allclose(got[2], want[2], rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(sc.bounds.B3_at(x), ref_b.B3_at(x), rtol=1e-14, atol=1e-18)


# ------------------------------------------------------------------------- partial files


def test_missing_keys_take_the_paper_defaults():
    sc = parse_scenario("")
    ref = paper_scenario().to_dict()
    assert sc.to_dict() == {**ref, "name": "custom"}


def test_top_level_simulation_keys_ints_and_numbers_for_formulas():
    sc = parse_scenario('theta_d = 1\nn_modes = 4\n[gains]\nk1 = 20\n[disturbances]\nd = 0.5\n'
                        '[bounds]\nB3 = 2\n[solver]\nmethod = "rk4"\ndt = 1e-3\n')
    assert sc.theta_d == 1.0 and isinstance(sc.theta_d, float) and sc.n_modes == 4
    assert sc.gains.k1 == 20.0 and sc.gains.k2 == 15.0
    assert sc.disturbances.sources["d"] == "0.5" and sc.disturbances.sources["d0"].startswith("0.2 +")
    np.testing.assert_array_equal(sc.disturbances.d(np.zeros(3), 1.0), [0.5, 0.5, 0.5])
    assert sc.bounds.B3_source == "2.0" and sc.solver.dt == 1e-3


def test_formula_callables_and_sources_reach_the_results():
    from flexmodal.simulate import simulate

    sc = parse_scenario('t_final = 0.05\nn_modes = 3\n[disturbances]\nd0 = "0.1*sin(2*t)"\n'
                        'd = "0.01*x*t"\n[initial]\nw0 = "0.0005*x**2"\n')
    x = np.array([0.0, 0.5, 1.0])
    np.testing.assert_allclose(sc.disturbances.d(x, 2.0), 0.01 * x * 2.0)
    np.testing.assert_allclose(float(sc.disturbances.d0(0.3)), 0.1 * np.sin(0.6))
    np.testing.assert_allclose(sc.initial.w0(x), 0.0005 * x**2)
    result = simulate(sc)
    assert result.status == "ok"
    meta = result.meta["scenario"]
    assert meta["disturbances"]["d0"] == "0.1*sin(2*t)" and meta["initial"]["w0"] == "0.0005*x**2"
    assert abs(result["w_tip"][0] - 0.0005) < 1e-5  # w0 was used


def test_parsed_functions_pickle():
    sc = parse_scenario('[disturbances]\nd = "0.02*sin(0.5*pi*x*t)"')
    d = pickle.loads(pickle.dumps(sc.disturbances.d))
    np.testing.assert_allclose(d(np.array([1.0]), 1.0), [0.02])


# -------------------------------------------------------------------------------- errors


ERRORS = [
    ("[beam]\nEJ = 2", "unknown key 'beam.EJ' (allowed: rho, L, EI, I_h, m)"),
    ("[gains]\nk1 = \"15\"", "'gains.k1' must be a number, got string \"15\""),
    ("[gains]\nk1 = true", "'gains.k1' must be a number, got boolean true"),
    ("[beam]\nEI = -1", "'beam.EI': EI must be a finite number > 0"),
    ("[beam]\nm = nan", "'beam.m': m must be a finite number >= 0, got nan"),
    ("[beam]\nrho = inf", "'beam.rho': rho must be a finite number > 0"),
    ("n_modes = 0", "'n_modes': n_modes must be an integer >= 1"),
    ("[simulation]\nn_modes = 8.0", "'simulation.n_modes' must be an integer, got float 8.0"),
    ("[simulation]\nplant = \"pde\"", "'simulation.plant': plant must be one of modal, fd"),
    ("[simulation]\nname = 3", "'simulation.name' must be a string, got integer 3"),
    ("theta_d = 1\n[simulation]\ntheta_d = 2", "'theta_d' is given both at the top level"),
    ("[extra]\na = 1", "unknown section 'extra'"),
    ("extra = 1", "unknown key 'extra'"),
    ("[beam.sub]\na = 1", "unknown section 'beam.sub'"),
    ("beam = 1", "'beam' must be a table"),
    ("[disturbances]\nd = \"x*y\"", "'disturbances.d': formula error: unknown name 'y'"),
    ("[disturbances]\nd0 = \"x\"", "'disturbances.d0': formula error: variable 'x' is not allowed"),
    ("[disturbances]\nd0 = \"__import__('os').system('echo owned')\"",
     "'disturbances.d0': formula error: unknown name '__import__'"),
    ("[disturbances]\ndL = \"1/(t - 2)\"", "'disturbances.dL': formula error: '1/(t - 2)' evaluates to inf"),
    ("[disturbances]\nd = [1, 2]", "'disturbances.d' must be a formula (a string) or a number, got an array"),
    ("[bounds]\nB3 = \"x - 0.5\"", "'bounds.B3': B3 must be finite and > 0 on (0, L]"),
    ("[bounds]\nB3 = \"sqrt(x - 0.5)\"", "'bounds.B3': formula error:"),
    ("[bounds]\nB1 = 0", "'bounds.B1': B1 must be a finite number > 0"),
    ("[initial]\nw0 = \"sin(t)\"", "'initial.w0': formula error: variable 't' is not allowed"),
    ("[initial]\ntheta = 1979-05-27", "'initial.theta' must be a number, got date/time 1979-05-27"),
    ("[solver]\nmethod = \"rk4\"", "'solver.method': solver method 'rk4' needs a fixed step dt"),
    ("[solver]\nmethod = \"rk4\"\ndt = -1", "'solver.dt': dt must be a finite number > 0"),
    ("[solver]\nn_x_out = 1", "'solver.n_x_out': n_x_out must be an integer >= 2"),
    ("[beam\nrho = 1", "invalid TOML: "),
    ("rho = = 1", "invalid TOML: "),
]


@pytest.mark.parametrize(("text", "expected"), ERRORS)
def test_errors_are_one_line_and_name_the_key(text, expected):
    with pytest.raises(ValueError) as info:
        parse_scenario(text, "scenario.toml")
    msg = str(info.value)
    assert msg.startswith("scenario.toml: ") and "\n" not in msg
    assert expected in msg


def test_invalid_toml_names_the_line():
    with pytest.raises(ValueError, match=r"scenario.toml: invalid TOML: .*line 3"):
        parse_scenario("[beam]\nrho = 0.2\nL = \n", "scenario.toml")


def test_error_only_for_the_bad_key_when_b3_and_l_interact():
    # B3 = 1.5 - x is positive on (0, 1] but not on (0, 2]: blamed on B3, which is checked against L.
    parse_scenario('[bounds]\nB3 = "1.5 - x"')
    with pytest.raises(ValueError, match=r"'bounds.B3': B3 must be finite and > 0"):
        parse_scenario('[beam]\nL = 2\n[bounds]\nB3 = "1.5 - x"')


def test_load_errors(tmp_path):
    with pytest.raises(ValueError, match="cannot read scenario file: No such file"):
        load_scenario(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="cannot read scenario file: is a directory"):
        load_scenario(tmp_path)
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(ValueError, match=r"latin1.toml: not UTF-8 text \(byte 0xe9"):
        load_scenario(bad)
    good = tmp_path / "s.toml"
    good.write_text("[gains]\nk1 = 0\n")
    with pytest.raises(ValueError, match=r"^.*s\.toml: 'gains.k1': k1 must be"):
        load_scenario(good)


def test_dump_refuses_functions_without_source():
    sc = paper_scenario(bounds=replace(paper_bounds(), B3_source=""))
    with pytest.raises(ValueError, match="cannot write 'bounds.B3'"):
        dump_scenario(sc)
    sc = paper_scenario(initial=InitialConditions(w0=lambda x: 0 * x))
    with pytest.raises(ValueError, match="cannot write 'initial.w0'"):
        dump_scenario(sc)
    bad = paper_disturbances()
    sc = paper_scenario(disturbances=replace(bad, sources={**bad.sources, "d": "np.sin(x)"}))
    with pytest.raises(ValueError, match="cannot write 'disturbances.d': its source does not parse"):
        dump_scenario(sc)


# ------------------------------------------------------------------------------------ CLI


def test_cli_show_paper(capsys):
    assert main(["scenario", "show", "paper"]) == 0
    assert capsys.readouterr().out == PAPER_TEXT


def test_cli_show_file_normalizes(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text("[gains]\nk1 = 20\n")
    assert main(["scenario", "show", str(f)]) == 0
    out = capsys.readouterr().out
    assert "k1 = 20.0  " in out and parse_scenario(out).gains.k1 == 20.0


def test_cli_check_ok(tmp_path, capsys):
    f = tmp_path / "paper.toml"
    f.write_text(PAPER_TEXT)
    assert main(["scenario", "check", str(f), "--strict"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"OK: {f}: scenario 'paper'")
    assert sum("ok " in ln for ln in out) == 6 and not any("VIOLATED" in ln for ln in out)


def test_shown_paper_scenario_simulates_unchanged(tmp_path):
    shown = subprocess.run([sys.executable, "-m", "flexmodal", "scenario", "show", "paper"],
                           capture_output=True, text=True, cwd=ROOT, check=True).stdout
    f = tmp_path / "paper.toml"
    f.write_text(shown)
    r = subprocess.run([sys.executable, "-m", "flexmodal", "simulate", "--scenario", str(f),
                        "--t-final", "0.5", "--json", "--no-figures"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["status"] == "ok"


def test_builtin_paper_fd_round_trips_and_is_the_paper_fd_config():
    from flexmodal.verification.fd_config import PAPER_FD

    from flexmodal.scenario import paper_fd_scenario
    from flexmodal.scenario_file import dump_scenario, parse_scenario

    sc = paper_fd_scenario()
    expected = ("fd", PAPER_FD.dx, PAPER_FD.method, PAPER_FD.dt)
    assert (sc.plant, sc.dx, sc.solver.method, sc.solver.dt) == expected
    text = dump_scenario(sc)
    assert parse_scenario(text).to_dict() == sc.to_dict()


def test_initial_deflection_as_modal_amplitudes():
    import numpy as np
    from flexmodal.verification.fd_plant import fd_plant

    from flexmodal.modes import clamped_modes
    from flexmodal.plant import galerkin_plant
    from flexmodal.scenario_file import dump_scenario, parse_scenario

    sc = parse_scenario("[initial]\nw0_modes = [0.002, -0.0002]\nw_t0_modes = [0.0, 0.001]\n")
    assert sc.initial.w0_modes == (0.002, -0.0002) and sc.initial.w0 is None
    assert parse_scenario(dump_scenario(sc)).to_dict() == sc.to_dict()
    w0, wt0 = sc.initial.fields(sc.beam)
    x = np.linspace(0, 1, 4001)
    ms = clamped_modes(sc.beam, 2)
    peaks = np.abs(ms.shapes(x)).max(axis=1)
    phi = ms.shapes(x)
    np.testing.assert_allclose(w0(x), 0.002 / peaks[0] * phi[0] - 0.0002 / peaks[1] * phi[1], atol=1e-15)
    # the modal plant represents the field exactly: q = a_i / peak_i on modes 1 and 2
    pl = galerkin_plant(sc.beam, 6)
    y = pl.initial_state(0.2, 0.0, w0, wt0)
    np.testing.assert_allclose(y[1:7], [0.002 / peaks[0], -0.0002 / peaks[1], 0, 0, 0, 0], atol=1e-13)
    # and the FD plant samples the same field at its nodes
    fd = fd_plant(sc.beam)
    m = fd.measure(fd.initial_state(0.2, 0.0, w0, wt0))
    np.testing.assert_allclose(m.w, w0(m.x), atol=1e-15)


@pytest.mark.parametrize(("text", "words"), [
    ('[initial]\nw0_modes = 0.1\n', ("initial.w0_modes", "array of numbers")),
    ('[initial]\nw0_modes = [0.1, true]\n', ("initial.w0_modes[1]", "must be a number")),
    ('[initial]\nw0 = "0.001*x"\nw0_modes = [0.001]\n', ("initial.w0", "either w0 or w0_modes")),
])
def test_modal_amplitude_errors(text, words):
    from flexmodal.scenario_file import parse_scenario

    with pytest.raises(ValueError) as exc:
        parse_scenario(text, "s.toml")
    for w in words:
        assert w in str(exc.value)


# ---- the schema comes from the dataclasses ---------------------------------------------------------------
def _sections(text: str) -> dict[str, str]:
    out, name = {}, "header"
    for line in text.splitlines():
        if line.startswith("["):
            name = line.strip("[]")
        out[name] = out.get(name, "") + line + "\n"
    return out


def test_derived_schema_writes_the_hand_listed_sections_of_before():
    """tests/data/paper_scenario_5a4de10.toml is `flexmodal scenario show paper` of 5a4de10, when
    [simulation], [bounds], [disturbances] and [initial] were listed by hand: the sections derived
    from the dataclass fields and their metadata are the same text, key for key and comment for comment.
    [solver] (derived already then) has since gained the method "etd4" and the key divergence_limit, so
    there only the old keys' lines are held (each still written, same value and comment)."""
    old = _sections((Path(__file__).parent / "data" / "paper_scenario_5a4de10.toml").read_text())
    new = _sections(dump_scenario(paper_scenario()))
    for section in ("header", "simulation", "beam", "controller", "bounds", "disturbances", "initial"):
        assert new[section] == old[section], section
    new_solver = new["solver"].splitlines()
    for line in old["solver"].splitlines():
        if not line.startswith("method "):  # its comment lists the methods, which grew by "etd4"
            assert line in new_solver, line
    assert parse_scenario("".join(old.values())).to_dict() == paper_scenario().to_dict()


def test_a_documented_field_is_a_key():
    from dataclasses import dataclass, field

    from flexmodal.scenario_file import keys_of

    @dataclass(frozen=True)
    class Section:
        a: float = field(default=1.0, metadata={"doc": "m, a length"})
        n: int = field(default=2, metadata={"doc": "a count"})
        f: object = field(default=None, metadata={"doc": "N, a force", "formula": ("t",), "optional": True})
        v: tuple[float, ...] = field(default=(), metadata={"doc": "m, amplitudes"})
        hidden: str = ""  # no doc: not a key of the file

    keys = keys_of(Section, documented_only=True)
    assert list(keys) == ["a", "n", "f", "v"]
    assert [(k.kind, k.variables, k.optional) for k in keys.values()] == [
        ("number", (), False), ("integer", (), False), ("formula", ("t",), True), ("numbers", (), False)]
    assert keys["f"].doc == "N, a force"
    from flexmodal.bounds import Bounds
    from flexmodal.disturbances import Disturbances

    for section, cls in (("bounds", Bounds), ("disturbances", Disturbances), ("initial", InitialConditions)):
        assert SECTIONS[section] == keys_of(cls, documented_only=True)


def test_unknown_key_still_names_the_derived_keys():
    with pytest.raises(ValueError, match=r"unknown key 'bounds\.B4' \(allowed: B1, B2, B3\)"):
        parse_scenario("[bounds]\nB4 = 1.0\n", "s.toml")
    with pytest.raises(ValueError, match=r"unknown key 'initial\.w1' \(allowed: theta, theta_dot, w0, w_t0, "
                                         r"w0_modes, w_t0_modes, d0_hat, dL_hat, d_hat\)"):
        parse_scenario("[initial]\nw1 = 1.0\n", "s.toml")
    with pytest.raises(ValueError, match=r"'disturbances\.d0': formula error: variable 'x' is not allowed"):
        parse_scenario('[disturbances]\nd0 = "x"\n', "s.toml")
