import json
import subprocess
import sys

import numpy as np

from flexmodal.cli import main


def test_modes_json(capsys):
    assert main(["modes", "--modes", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("clamped_omega", "free_hub_omega_exact", "free_hub_omega_galerkin"):
        assert len(d[key]) == 4
    np.testing.assert_allclose(d["free_hub_omega_galerkin"], d["free_hub_omega_exact"], rtol=1e-8)
    assert d["params"]["m"] == 0.6


def test_modes_table(capsys):
    assert main(["modes", "--modes", "3", "--m", "0"]) == 0
    out = capsys.readouterr().out
    assert "1.8751040687" in out  # beta_1 L without tip mass


def test_bad_value_exit_2_one_line_no_traceback():
    r = subprocess.run([sys.executable, "-m", "flexmodal", "modes", "--EI", "-2"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "EI" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run([sys.executable, "-m", "flexmodal", "modes", "--modes", "0"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--modes" in r.stderr
