"""Bad input everywhere: each case through the CLI in a subprocess.

A usage error must exit with code 2 and print exactly one line on stderr that names the
cause, and never a traceback.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def cli(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "flexmodal", *args], capture_output=True, text=True,
                          cwd=cwd, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)


def assert_usage_error(r: subprocess.CompletedProcess, *words: str) -> str:
    """Exit 2, one line on stderr containing every word, no traceback; returns the line."""
    err = r.stderr
    assert r.returncode == 2, (r.returncode, err)
    assert "Traceback" not in err, err
    assert err.endswith("\n") and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)
    return err


@pytest.fixture
def scenario_file(tmp_path):
    """Write a scenario file and return its path."""

    def write(text: str, name: str = "scenario.toml") -> str:
        path = tmp_path / name
        path.write_text(text)
        return str(path)

    return write


SIMULATE = ("simulate", "--t-final", "0.1", "--json", "--no-figures", "--quiet")
# the commands that read a scenario file: `simulate --scenario FILE` and `scenario check FILE`
READERS = {"simulate": lambda f: (*SIMULATE, "--scenario", f), "check": lambda f: ("scenario", "check", f)}


# ---------------------------------------------------------------- physical parameters, modes


def test_modes_negative_EI():
    assert_usage_error(cli("modes", "--EI", "-1"), "EI must be a finite number > 0", "-1")


def test_modes_nan_tip_mass():
    assert_usage_error(cli("modes", "--m", "nan"), "m must be a finite number >= 0", "nan")


def test_modes_infinite_length():
    assert_usage_error(cli("modes", "--L", "inf"), "L must be a finite number > 0", "inf")


def test_modes_zero_modes():
    assert_usage_error(cli("modes", "--modes", "0"), "--modes", ">= 1")


def test_simulate_zero_modes():
    assert_usage_error(cli(*SIMULATE, "--modes", "0"), "--modes", ">= 1")


def test_scenario_file_zero_modes(scenario_file):
    f = scenario_file("[simulation]\nn_modes = 0\n")
    assert_usage_error(cli(*READERS["simulate"](f)), f, "'simulation.n_modes'", ">= 1")


def test_scenario_file_negative_EI(scenario_file):
    f = scenario_file("[beam]\nEI = -2.0\n")
    assert_usage_error(cli(*READERS["check"](f)), f, "'beam.EI'", "EI must be a finite number > 0")


# ------------------------------------------------------------------------------- barriers


@pytest.mark.parametrize("command", sorted(READERS))
def test_initial_error_outside_barrier(scenario_file, command):
    f = scenario_file("theta_d = 0.5\n[bounds]\nB1 = 0.301\n[initial]\ntheta = 0.9\n")
    assert_usage_error(cli(*READERS[command](f)), "initial |theta - theta_d| = 0.4 rad", "B1 = 0.301")


@pytest.mark.parametrize("command", sorted(READERS))
def test_B3_not_positive(scenario_file, command):
    f = scenario_file('[bounds]\nB3 = "x - 0.5"\n')
    assert_usage_error(cli(*READERS[command](f)), f, "'bounds.B3'", "> 0 on (0, L]")


# -------------------------------------------------------------------------- gain conditions


@pytest.fixture
def weak_k1(scenario_file):
    return scenario_file("[gains]\nk1 = 0.5\ngamma1 = 1\n")


def test_gain_condition_warning_without_strict(weak_k1):
    r = cli("scenario", "check", weak_k1)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr and r.stderr.count("\n") == 1
    assert "warning" in r.stderr and "eq39" in r.stderr and "k1 - 1/gamma1" in r.stderr
    assert r.stdout.startswith("OK: ") and "VIOLATED  eq39" in r.stdout


def test_gain_condition_error_with_strict(weak_k1):
    assert_usage_error(cli("scenario", "check", "--strict", weak_k1), "gain condition eq39 violated")


def test_simulate_gain_condition_warning_without_strict(weak_k1):
    r = cli(*SIMULATE, "--scenario", weak_k1)
    assert r.returncode == 0 and "Traceback" not in r.stderr
    assert "eq39" in r.stderr and '"status": "ok"' in r.stdout


def test_simulate_gain_condition_error_with_strict(weak_k1):
    assert_usage_error(cli(*SIMULATE, "--strict", "--scenario", weak_k1), "gain condition eq39 violated")


# ---------------------------------------------------------------------- unreadable files


@pytest.mark.parametrize("command", sorted(READERS))
def test_missing_scenario_file(tmp_path, command):
    f = str(tmp_path / "nope.toml")
    assert_usage_error(cli(*READERS[command](f)), f, "No such file")


@pytest.mark.parametrize("command", sorted(READERS))
def test_scenario_file_is_a_directory(tmp_path, command):
    assert_usage_error(cli(*READERS[command](str(tmp_path))), str(tmp_path), "is a directory")


@pytest.mark.parametrize("command", sorted(READERS))
def test_scenario_file_invalid_toml(scenario_file, command):
    f = scenario_file("[beam]\nrho = 0.2\nEI = \n")
    assert_usage_error(cli(*READERS[command](f)), f, "invalid TOML", "line 3")


def test_scenario_file_not_utf8(tmp_path):
    f = tmp_path / "latin1.toml"
    f.write_bytes(b'name = "caf\xe9"\n')
    assert_usage_error(cli(*READERS["simulate"](str(f))), str(f), "not UTF-8")


def test_show_unknown_scenario():
    assert_usage_error(cli("scenario", "show", "no-such-scenario"), "unknown scenario 'no-such-scenario'")


def test_scenario_unknown_key(scenario_file):
    f = scenario_file("[beam]\nEJ = 2\n")
    assert_usage_error(cli(*READERS["simulate"](f)),
                       f"{f}: unknown key 'beam.EJ' (allowed: rho, L, EI, I_h, m)")


def test_scenario_wrong_type(scenario_file):
    f = scenario_file('[gains]\nk1 = "15"\n')
    assert_usage_error(cli(*READERS["check"](f)), f"{f}: 'gains.k1' must be a number, got string \"15\"")


def test_scenario_bool_is_not_a_number(scenario_file):
    f = scenario_file("[initial]\ntheta = true\n")
    assert_usage_error(cli(*READERS["check"](f)), "'initial.theta' must be a number, got boolean true")


def test_scenario_bad_choice(scenario_file):
    f = scenario_file('[solver]\nmethod = "euler"\n')
    assert_usage_error(cli(*READERS["simulate"](f)), "'solver.method'", "must be one of")


# -------------------------------------------------------------------------- unsafe formulas


@pytest.mark.parametrize("command", sorted(READERS))
def test_unsafe_formula_is_rejected_and_not_executed(scenario_file, tmp_path, command):
    marker = tmp_path / "owned"
    f = scenario_file("[disturbances]\n"
                      f"d0 = \"__import__('os').system('echo owned; touch {marker}')\"\n")
    r = cli(*READERS[command](f), cwd=tmp_path)
    assert_usage_error(r, "'disturbances.d0': formula error", "unknown name '__import__'")
    assert "owned" not in r.stdout and not marker.exists()


def test_formula_syntax_error(scenario_file):
    f = scenario_file('[disturbances]\nd = "0.02*sin(0.5*pi*x*t"\n')
    assert_usage_error(cli(*READERS["simulate"](f)), "'disturbances.d': formula error", "missing ')'")


def test_fd_dt_above_stability_limit():
    r = cli("simulate", "--plant", "fd", "--dx", "0.0125", "--dt", "1e-4", "--t-final", "0.1", "--json")
    assert_usage_error(r, "dt=0.0001 s", "stability limit", "dx=0.0125")


def test_fd_dx_not_dividing_L():
    r = cli("simulate", "--plant", "fd", "--dx", "0.03", "--t-final", "0.1", "--json")
    assert_usage_error(r, "dx=0.03", "divide")


def test_modes_reads_beam_from_scenario(scenario_file):
    path = scenario_file("[beam]\nm = 0.0\n")
    r = cli("modes", "--modes", "1", "--json", "--scenario", path)
    assert r.returncode == 0 and '"m": 0.0' in r.stdout
    r = cli("modes", "--modes", "1", "--scenario", path + ".missing")
    assert_usage_error(r, "cannot read scenario file")


STUDY_COMMANDS = ["flexmodal.verification.fd_studies", "flexmodal.verification.modal_convergence",
                  "flexmodal.benchmarks.report"]


@pytest.mark.parametrize("module", STUDY_COMMANDS)
def test_study_commands_refuse_unknown_arguments(module):
    """The documented ``python -m`` study commands reject an argument they do not take (exit 2, no
    traceback) instead of running the whole study regardless."""
    r = subprocess.run([sys.executable, "-m", module, "--bogus"], capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert "unrecognized arguments: --bogus" in r.stderr and r.stdout == ""
