"""``flexmodal verify [--json] [--strict]``: run the symbolic checks of the paper's equations and proof.

Exit code: 0 when the checks ran, whatever their verdicts (a claim that fails is a finding about
the paper, reported as data); with ``--strict``, 1 when any listed claim fails (for CI); 2 for a
usage error (e.g. an unknown ``--only`` id).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

HELP = ("check the paper's model, observer and Lyapunov proof symbolically (claims + errata); "
        "exit 0, or with --strict 1 if any claim fails")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register ``--json`` and ``--only``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--only", default=None,
                        help="comma-separated claim ids to show (all are still computed; default: all)")
    parser.add_argument("--strict", action="store_true",
                        help="exit 1 if any (listed) claim fails, for CI "
                             "(default: exit 0, verdicts are data)")
    parser.add_argument("--controller", default=None, metavar="NAME",
                        help="show only the claims about one registered controller (the ids its "
                             "plug-in declares in `claims`, else those with the id prefix NAME.)")


def run(args: argparse.Namespace) -> int:
    """Run all checks; exit code 0 (verdicts are data), or 1 under ``--strict`` if a claim fails."""
    from flexmodal.derivation.checks import declared_claim_ids, timings
    from flexmodal.derivation.report import verify_payload

    want: set[str] = set()
    if args.only:  # checked before the work (the full check takes seconds)
        want = {s.strip() for s in args.only.split(",") if s.strip()}
        unknown = sorted(want - set(declared_claim_ids()))
        if unknown:
            raise ValueError(f"unknown claim id(s): {', '.join(unknown)}")
    t0 = time.perf_counter()
    payload = verify_payload()
    wall = time.perf_counter() - t0
    if args.only:
        payload["claims"] = [c for c in payload["claims"] if c["id"] in want]
    if args.controller:
        from flexmodal.controllers import get_controller, list_controllers

        known = list_controllers()
        if args.controller not in known:
            raise ValueError(f"--controller must be one of {', '.join(known)}, "
                             f"got {args.controller!r}")
        ids = set(get_controller(args.controller).claims)
        payload["claims"] = [c for c in payload["claims"]
                             if (c["id"] in ids if ids else c["id"].startswith(args.controller + "."))]
    payload["timing_s"] = {"total": round(wall, 3), **{k: round(v, 3)
                                                       for k, v in timings().items()}}
    failed = [c["id"] for c in payload["claims"] if not c["holds"]]
    code = 1 if getattr(args, "strict", False) and failed else 0
    if args.json:
        print(json.dumps(payload, indent=1))
        return code
    for c in payload["claims"]:
        mark = "holds " if c["holds"] else "FAILS "
        cond = f"  [if {'; '.join(c['conditions'])}]" if c["conditions"] else ""
        print(f"{mark} {c['id']:<28} {c['statement']}{cond}")
        if c.get("counterexample"):
            print(f"{'':35}counterexample: {json.dumps(c['counterexample'])}")
    print(f"\nerrata ({len(payload['errata'])}):")
    for e in payload["errata"]:
        tag = "AFFECTS RESULT" if e["affects_result"] else "no effect"
        print(f"  ({e['equation']}) [{e['kind']}, {tag}] {e['printed']}  ->  {e['corrected']}")
    print(f"\n{sum(c['holds'] for c in payload['claims'])}/{len(payload['claims'])} claims "
          f"hold; wall time {wall:.2f} s")
    if code:
        print(f"--strict: {len(failed)} claim(s) fail: {', '.join(failed)}", file=sys.stderr)
    return code
