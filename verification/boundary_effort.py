"""Effort convergence of the boundary controllers and the paper's on the 20 s paper scenario.

Runs the commands of ``docs/controllers.md``'s effort table, ``flexmodal simulate --controller NAME
(--modes N | --plant fd --dx DX) --json``, each in its own process with the controller's preferred
integrator (``etd4`` for the boundary loops, LSODA for the paper), keeps each summary as
``DIR/NAME-PLANT-SIZE.json`` (a run whose summary is there is not repeated) and writes the table's
data, ``docs/controllers/effort.json``.

``python -m flexmodal.verification.boundary_effort [--dir DIR] [--only NAME ...]``
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["CONTROLLERS", "SIZES", "RESULTS", "command", "run", "main"]

#: Controllers of the table (registry names), in order.
CONTROLLERS: tuple[str, ...] = ("boundary_pd", "boundary_pd_shear", "boundary_barrier", "paper", "paper_no_u")
#: (plant, size) pairs: modal N = 16, 32 and FD dx = 0.05, 0.025.
SIZES: tuple[tuple[str, float], ...] = (("modal", 16), ("modal", 32), ("fd", 0.05), ("fd", 0.025))
#: The saved table (read by flexmodal.derivation.controllers_report).
RESULTS = Path(__file__).resolve().parents[1] / "docs" / "controllers" / "effort.json"

NOTE = ("The full paper scenario (20 s), default gains, each controller's preferred integrator (etd4, the "
        "exponential RK4 of flexmodal/exponential.py, for the boundary loops and paper_no_u; LSODA for the "
        "paper), written by `python -m flexmodal.verification.boundary_effort`; wall times on the shared "
        "2-core machine.")


def command(name: str, plant: str, size) -> list[str]:
    """The CLI arguments of one row (after ``flexmodal``)."""
    where = ["--modes", str(size)] if plant == "modal" else ["--plant", "fd", "--dx", str(size)]
    return ["simulate", "--controller", name, *where, "--json"]


def run(name: str, plant: str, size, folder: Path) -> dict:
    """One row: the summary of the command (run unless ``folder`` already holds it)."""
    path = folder / f"{name}-{plant}-{size}.json"
    if not path.exists():
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-m", "flexmodal", *command(name, plant, size), "--quiet"],
                             capture_output=True, text=True, check=False)
        if out.returncode not in (0, 1):  # 1: the run stopped (barrier, non-finite); still a summary
            raise RuntimeError(f"{' '.join(command(name, plant, size))} failed: {out.stderr.strip()}")
        summary = json.loads(out.stdout)
        summary["process_wall_s"] = time.perf_counter() - t0
        path.write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    s = json.loads(path.read_text(encoding="utf-8"))
    return {"controller": name, "plant": plant, "size": size,
            "command": "flexmodal " + " ".join(command(name, plant, size)), "status": s["status"],
            "peaks": s["peaks"], "margins": s.get("margins", {}), "wall_time_s": s["wall_time_s"]}


def main(argv: list[str] | None = None) -> int:
    """Run the table (missing rows only) and write ``docs/controllers/effort.json`` (or ``--out``)."""
    p = argparse.ArgumentParser(prog="python -m flexmodal.verification.boundary_effort")
    p.add_argument("--dir", default="flexmodal-effort", help="folder of the per-run summaries")
    p.add_argument("--only", nargs="*", default=None, help="controllers to run (default: all)")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    folder = Path(a.dir)
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in CONTROLLERS:
        for plant, size in SIZES:
            if a.only is not None and name not in a.only:
                continue
            r = run(name, plant, size, folder)
            print(f"{name:<20} {plant:<5} {size:<6} {r['status']:<16} u0 {r['peaks'].get('u0')!s:<22} "
                  f"uL {r['peaks'].get('uL')!s:<22} {r['wall_time_s']:.1f} s", flush=True)
            rows.append(r)
    out = Path(a.out or RESULTS)
    out.write_text(json.dumps({"note": NOTE, "runs": rows}, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
