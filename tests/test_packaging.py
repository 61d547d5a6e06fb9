"""Packaging: one top-level import name (``flexmodal``), every package folder installed.

The repository keeps ``derivation/``, ``verification/`` and ``benchmarks/`` at the top, and
``pyproject.toml`` maps them to ``flexmodal.derivation`` and so on; these tests hold the map against
the folders and build the wheel to see what site-packages would get.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = {"flexmodal": "flexmodal", "derivation": "flexmodal.derivation",
           "verification": "flexmodal.verification", "benchmarks": "flexmodal.benchmarks"}


def _config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]


def test_every_package_folder_is_listed_under_the_flexmodal_name():
    cfg = _config()
    want = set()
    for folder, name in FOLDERS.items():
        assert cfg["package-dir"][name] == folder
        for init in (ROOT / folder).rglob("__init__.py"):
            if "__pycache__" in init.parts:
                continue
            want.add(".".join((name, *init.parent.relative_to(ROOT / folder).parts)))
    assert set(cfg["packages"]) == want


def test_the_studies_import_under_the_flexmodal_namespace():
    code = ("import flexmodal.derivation.checks, flexmodal.verification.convergence, "
            "flexmodal.benchmarks.runner, sys; "
            "print(sorted({m.split('.')[0] for m in sys.modules}\n"
            "             & {'derivation', 'verification', 'benchmarks'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT / "tests",
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"   # no generic top-level module was loaded


def test_the_wheel_has_one_top_level_package(tmp_path):
    pytest.importorskip("setuptools")
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                        "-w", str(tmp_path), str(ROOT)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    (wheel,) = tmp_path.glob("flexmodal-*.whl")
    tops = {name.split("/")[0] for name in zipfile.ZipFile(wheel).namelist()}
    assert {t for t in tops if not t.endswith(".dist-info")} == {"flexmodal"}
    names = zipfile.ZipFile(wheel).namelist()
    assert "flexmodal/derivation/checks.py" in names and "flexmodal/verification/convergence.py" in names


_IMPORT_EACH = """
import importlib, pkgutil, sys
import flexmodal
names = sorted(m.name for m in pkgutil.walk_packages(flexmodal.__path__, "flexmodal.")
               if not m.name.endswith("__main__"))
bad = []
for name in names:
    for k in [k for k in sys.modules if k == "flexmodal" or k.startswith("flexmodal.")]:
        del sys.modules[k]  # each module imported first, as a user's script would
    try:
        importlib.import_module(name)
    except Exception as exc:
        bad.append(f"{name}: {exc!r}")
print(len(names))
print("\\n".join(bad))
"""


def test_every_module_imports_on_its_own():
    """Each module of the installed package imports as the first flexmodal import of a process (an
    import cycle only shows in one order: ``import flexmodal.lyapunov`` alone once failed)."""
    out = subprocess.run([sys.executable, "-c", _IMPORT_EACH], capture_output=True, text=True, timeout=300,
                         cwd=ROOT)
    assert out.returncode == 0, out.stderr
    count, *bad = out.stdout.strip().split("\n")
    assert int(count) > 90 and not [b for b in bad if b], bad
