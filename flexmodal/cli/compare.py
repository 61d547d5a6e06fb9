"""``flexmodal compare [--quick] [--json] [--out FILE]``: the registered controllers side by side on
the paper scenario (study: :mod:`flexmodal.verification.compare`).

Full: 20 s, N = 8, 16, 32 (slow: the boundary loops keep the beam's stiffness and resolve its
highest mode); ``--quick``: 1 s, N = 8, 16.  The table goes to stdout (``--json``: the study), the
study to ``--out`` (default ``flexmodal-compare.json``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import add_study_arguments, print_json, study_progress

HELP = ("compare the registered controllers on the paper scenario: settling, tip deflection, barrier "
        "margins, effort at N = 8, 16, 32, what each measures, which claims hold")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register ``--quick``, ``--json``, ``--out``, ``--quiet``."""
    add_study_arguments(parser, quick="1 s horizon, N = 8 and 16 only", out_default="flexmodal-compare.json",
                        out_metavar="FILE")


def run(args: argparse.Namespace) -> int:
    """Run the comparison, save it, print the table (or the JSON)."""
    from flexmodal.verification.compare import run_comparison, table, write

    study = run_comparison(quick=args.quick, progress=study_progress(args, "compare"))
    path = write(study, Path(args.out))
    if args.json:
        print_json({k: v for k, v in study.items() if k != "figures"})
    else:
        print(table(study))
        print(f"written: {path}")
    return 0
