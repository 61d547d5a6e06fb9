"""``flexmodal robustness``: each controller against sensor noise, sampling period and model mismatch."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import add_study_arguments, print_json, study_progress

HELP = "robustness study: tip error, effort and barrier hits vs noise, sampling period and EI mismatch"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_study_arguments(parser, quick="small version (1 s horizon, fewer cases)",
                        out_default="flexmodal-robustness",
                        out_help="output directory (default ./flexmodal-robustness; docs/robustness "
                                 "makes the page's tables and figures)")
    parser.add_argument("--controllers", metavar="NAME,NAME", default=None,
                        help="only these registered controllers (default: all, the paper's first)")


def run(args: argparse.Namespace) -> int:
    from flexmodal.implementation.robustness import controllers, run_study, tables, write_study
    from flexmodal.output import open_output

    only = None
    if args.controllers is not None:
        only = [n.strip() for n in args.controllers.split(",") if n.strip()]
        controllers(only)  # an unknown name: ValueError naming the option -> exit 2
    open_output(Path(args.out), "robustness", force=True)  # a file or unwritable folder: exit 2 first

    study = run_study(quick=args.quick, progress=study_progress(args, "robustness"), only=only)
    paths = write_study(study, Path(args.out))
    if args.json:
        print_json(study)
    else:
        print(tables(study))
        print("written: " + ", ".join(str(p) for p in paths))
    return 0
