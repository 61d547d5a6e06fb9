"""``flexmodal simulate``: run a scenario (default: the paper's section 5), write results and figures.

Order of work, so that nothing computed is lost: the options and the scenario are checked, the
results' size is estimated (:mod:`flexmodal.sizes`) and the output folder is checked
(:mod:`flexmodal.output`) before anything is integrated; then results.npz and summary.json are
written (atomically), then the figures, then manifest.json.  Ctrl-C (SIGINT) stops the
integration, keeps the samples so far (status ``interrupted``) and exits 130.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from dataclasses import replace

from flexmodal.scenario import BUILTIN_SCENARIOS, METHODS, paper_scenario
from flexmodal.sizes import DEFAULT_MAX_OUTPUT_MB

from ._common import add_beam_arguments, beam_from_args, print_json

HELP = "simulate the closed loop (default: the paper's scenario), write results, figures and a summary"

#: Exit code of a run stopped by SIGINT (128 + 2, the shell convention).
EXIT_INTERRUPTED = 130


def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = paper_scenario()
    parser.add_argument("--scenario", metavar="FILE",
                        help="scenario TOML file, or a built-in name: paper (the default), paper-fd")
    parser.add_argument("--controller", default=None, metavar="NAME",
                        help="registered controller (flexmodal controllers; default: the scenario's, paper)")
    parser.add_argument("--backend", choices=["numpy", "fast"], default="numpy",
                        help="numpy (default) or fast: the compiled path (needs numba, the [fast] extra; "
                             "otherwise the numpy path with a one-line notice)")
    parser.add_argument("--modes", type=int, default=None, metavar="N",
                        help=f"modes of the modal plant (default {d.n_modes}; modal plant only)")
    parser.add_argument("--t-final", type=float, default=None, metavar="T",
                        help=f"horizon in s (default {d.t_final:g})")
    parser.add_argument("--theta-ddot", choices=["true", "estimate"], default=None,
                        help=f"joint acceleration used by uL and u(x) (default {d.theta_ddot})")
    from flexmodal.plants import plant_names

    parser.add_argument("--plant", choices=list(plant_names()), default=None,
                        help=f"plant model (default {d.plant})")
    parser.add_argument("--dx", type=float, default=None,
                        help=f"FD grid step in m (default {d.dx:g}; FD plant only)")
    parser.add_argument("--method", choices=METHODS, default=None,
                        help=f"time integrator (default {d.solver.method}, or rk4 when --dt is given, or the "
                             "--controller's preferred method, e.g. etd4 for the boundary controllers)")
    parser.add_argument("--dt", type=float, default=None,
                        help="fixed step in s of --method rk4 (FD paper setting: 1e-4; implied when no "
                             "--method is given) or etd4 (default dt-out/20)")
    parser.add_argument("--dt-out", type=float, default=None, metavar="DT",
                        help=f"output sampling interval in s (default {d.solver.dt_out:g})")
    parser.add_argument("--n-x-out", type=int, default=None, metavar="N",
                        help=f"points of the output grid on [0, L] (default {d.solver.n_x_out})")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="output directory (default ./flexmodal-out; with --json only if given)")
    parser.add_argument("--force", action="store_true",
                        help="write into a folder holding another run's results (stale files are removed)")
    parser.add_argument("--max-output-mb", type=float, default=DEFAULT_MAX_OUTPUT_MB, metavar="MB",
                        help="refuse runs whose results are estimated above this size "
                             f"(default {DEFAULT_MAX_OUTPUT_MB:g})")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--sample-times", default=None, metavar="T1,T2,...",
                        help="times (s) at which the summary samples theta, w_tip, w_max "
                             "(default 0,1,2,5,10,20 up to t_final)")
    parser.add_argument("--no-figures", action="store_true", help="write results but no figures")
    parser.add_argument("--strict", action="store_true", help="violated gain conditions are errors")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_beam_arguments(parser, scenario=False)
    from flexmodal.implementation.cli_options import add_arguments as add_implementation_arguments

    add_implementation_arguments(parser)


def _sample_times(text: str | None, t_final: float):
    from flexmodal.summary import DEFAULT_SAMPLE_TIMES

    if text is None:
        return [t for t in DEFAULT_SAMPLE_TIMES if t <= t_final]
    try:
        ts = [float(v) for v in text.split(",") if v.strip()]
    except ValueError as exc:
        raise ValueError(f"--sample-times must be comma-separated numbers, got {text!r}") from exc
    if not ts or any(not (0 <= t <= t_final) for t in ts):
        raise ValueError(f"--sample-times must lie in [0, t_final = {t_final:g}] s, got {text!r}")
    return ts


def _warn(text: str) -> None:
    print(f"flexmodal simulate: warning: {text}", file=sys.stderr)


def build_scenario(args: argparse.Namespace):
    """The scenario given by the options (file, then overrides); warns about flags that do not apply."""
    if args.scenario in BUILTIN_SCENARIOS:
        sc = BUILTIN_SCENARIOS[args.scenario]()
    elif args.scenario:
        from flexmodal.scenario_file import load_scenario

        sc = load_scenario(args.scenario)
    else:
        sc = paper_scenario()
    changes = {}
    if args.modes is not None:
        if args.modes < 1:
            raise ValueError(f"--modes must be an integer >= 1, got {args.modes}")
        changes["n_modes"] = args.modes
    for opt, key in (("t_final", "t_final"), ("theta_ddot", "theta_ddot"), ("plant", "plant"), ("dx", "dx")):
        if getattr(args, opt) is not None:
            changes[key] = getattr(args, opt)
    method = getattr(args, "method", None)
    if args.dt is not None and method not in (None, "rk4", "etd4"):
        raise ValueError(f"--dt is the fixed step of --method rk4 or etd4; it does not apply to the adaptive "
                         f"method {method} (use --dt-out for the output sampling)")
    solver = {}
    if args.dt is not None:
        solver.update(method=method or "rk4", dt=args.dt)
    elif method is not None:
        solver["method"] = method
        if method not in ("rk4", "etd4"):
            solver["dt"] = None
    if getattr(args, "dt_out", None) is not None:
        solver["dt_out"] = args.dt_out
    if getattr(args, "n_x_out", None) is not None:
        solver["n_x_out"] = args.n_x_out
    if solver:
        for k, v in solver.items():
            if k in ("dt", "dt_out") and v is not None and not v > 0:
                raise ValueError(f"--{k.replace('_', '-')} must be a finite number > 0, got {v:g}")
        changes["solver"] = replace(sc.solver, **solver)
    beam = beam_from_args(args, sc.beam, read_scenario=False)
    if beam is not sc.beam:
        changes["beam"] = beam
    if args.controller is not None and args.controller != sc.controller:
        from flexmodal.controllers import get_controller

        cls = get_controller(args.controller)  # ValueError naming the registered ones
        changes["controller"] = args.controller
        changes["gains"] = cls.Gains()
    sc = replace(sc, **changes) if changes else sc
    if args.controller is not None and method is None and args.dt is None:
        from flexmodal.controllers import get_controller

        preferred = get_controller(sc.controller).solver_method  # e.g. "etd4" for the stiff boundary loops
        if preferred is not None and preferred != sc.solver.method:
            sc = replace(sc, solver=replace(sc.solver, method=preferred, dt=None))
    if sc.plant == "modal" and args.dx is not None:
        _warn("--dx is the FD grid step; it does not apply to the modal plant and is ignored")
    if sc.plant == "fd" and args.modes is not None:
        _warn("--modes is the modal plant's order; it does not apply to the FD plant and is ignored")
    from flexmodal.implementation.cli_options import apply_arguments as apply_implementation_arguments

    return apply_implementation_arguments(sc, args)


def _progress(sc, quiet: bool):
    """Progress callback: one start line (also when stderr is not a terminal), then, on a terminal,
    a line rewritten in place every 5 % of the horizon."""
    if quiet:
        return None, lambda: None
    tty = sys.stderr.isatty()
    last = [-1.0]
    state = {"open": False}

    def progress(t):
        if last[0] < 0:
            print(f"[simulate] integrating to t_final = {sc.t_final:g} s", file=sys.stderr, flush=True)
            last[0] = 0.0
        if tty and t - last[0] >= max(sc.t_final / 20, 1e-9):
            last[0] = t
            state["open"] = True
            print(f"\r[simulate] t = {t:7.3f} / {sc.t_final:g} s", end="", file=sys.stderr, flush=True)

    def close():
        if state["open"]:
            print(file=sys.stderr, flush=True)
            state["open"] = False

    return progress, close


def run(args: argparse.Namespace) -> int:
    import warnings
    from pathlib import Path

    import numpy as np

    from flexmodal.output import open_output
    from flexmodal.sizes import check_size

    from ._common import check_fd_range, check_solver_range

    with np.errstate(all="ignore"):  # extreme values: the checks below name them, no numpy warnings
        sc = build_scenario(args)
    if sc.plant == "modal":
        check_solver_range(sc.beam, sc.n_modes)
    else:
        check_fd_range(sc.beam, sc.dx)
    check_size(sc, args.max_output_mb)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sc.gains.check(strict=args.strict)
    for w in caught:
        _warn(str(w.message))
    ts = _sample_times(args.sample_times, sc.t_final)
    out_path = Path(args.out) if args.out else (None if args.json else Path("flexmodal-out"))
    folder = open_output(out_path, "simulate", force=args.force) if out_path is not None else None
    # Python leaves SIGINT ignored if it was ignored at start (background jobs): make Ctrl-C and
    # `kill -INT` always reach the integrator, which stops and keeps the samples so far.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    from flexmodal.simulate import simulate  # scipy and the plants: only after the checks above
    from flexmodal.summary import summarize

    progress, close = _progress(sc, args.quiet)
    try:
        result = simulate(sc, progress=progress, backend=args.backend)
    finally:
        close()
    summary = summarize(result, [t for t in ts if t <= result.t[-1] + 1e-12])
    written = "results and summary"
    if folder is not None:
        folder.save_result(result)
        folder.write_text("summary.json", json.dumps(summary, indent=2) + "\n")
        try:
            if not args.no_figures and result.status != "interrupted":
                from flexmodal.figures import make_figures

                make_figures(result, folder.path, writer=folder)
                written = "results, summary and figures"
        finally:
            folder.finish(result.status)
    if result.status == "interrupted":
        where = f"; {written} up to it in {folder.path}/" if folder is not None else ""
        print(f"flexmodal simulate: interrupted at t = {summary['t_final_reached']:.6g} s{where}",
              file=sys.stderr)
        if args.json:
            print_json(summary)
        return EXIT_INTERRUPTED
    if args.json:
        print_json(summary)
    else:
        _print_text(sc, summary, written, folder)
    if result.status == "diverged":  # the one-line reason, on stderr whatever the output format
        where = f"; {written} up to it in {folder.path}/" if folder is not None else ""
        print(f"flexmodal simulate: {summary['message']}{where}", file=sys.stderr)
    return 0 if result.status == "ok" else 1


def _print_text(sc, summary: dict, written: str, folder) -> None:
    v = summary["violation"]
    print(f"scenario {sc.name}: controller {sc.controller}, plant {sc.plant}"
          + (f", N = {sc.n_modes} modes" if sc.plant == "modal" else f", dx = {sc.dx:g} m")
          + f", theta_ddot = {sc.theta_ddot}, t_final = {sc.t_final:g} s")
    print(f"status: {summary['status']}" + (f" ({v['bound']} at t = {v['t']:.4g} s)" if v else ""))
    if summary["status"] != "ok":
        print(f"  {summary['message']}; results up to t = {summary['t_final_reached']:.4g} s are kept")
    smp = summary["samples"]
    for t, th, wt in zip(smp["t"], smp["theta"], smp["w_tip"], strict=True):
        print(f"  t = {t:6.2f} s   theta = {th:.6f} rad   w(L) = {wt: .3e} m")
    m = summary["margins"]
    if set(m) == {"B1", "B2", "B3"}:
        print(f"min margins: B1-|e1| = {m['B1']:.4g} rad, B2-|e2| = {m['B2']:.4g} m, "
              f"min_x B3-|e3| = {m['B3']:.3g} m")
    p = summary["peaks"]
    units = {"u0": ("|u0|", "N m"), "uL": ("|uL|", "N"), "u": ("|u(x,t)|", "N/m")}
    print("peaks: " + ", ".join(f"{units[k][0]} = {v:.4g} {units[k][1]}" for k, v in p.items()))
    where = f"; {written} in {folder.path}/" if folder is not None else ""
    print(f"wall time {summary['wall_time_s']:.2f} s{where}")
