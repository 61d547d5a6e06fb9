"""Options shared by several commands."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace

from flexmodal.params import PAPER_BEAM, BeamParams

__all__ = ["add_beam_arguments", "beam_from_args", "print_json", "check_solver_range", "check_fd_range",
           "add_study_arguments", "study_progress", "MU_MAX", "ETA_MAX"]

#: Largest tip-mass ratio m/(rho L) and hub ratio I_h/(rho L^3) the mode solvers are tested for
#: (beyond them the frequency equations' roots crowd together and the Brent brackets fail:
#: mu = 1e7 or eta = 5e8 on the paper beam).
MU_MAX = 1e6
ETA_MAX = 1e8

_BEAM_OPTIONS = (("rho", "rho", "kg/m"), ("EI", "EI", "N m^2"), ("L", "L", "m"),
                 ("Ih", "I_h", "kg m^2"), ("m", "m", "kg"))


def add_beam_arguments(parser: argparse.ArgumentParser, scenario: bool = True) -> None:
    """Add ``--rho --EI --L --Ih --m`` (overrides of the paper's values) and, optionally, ``--scenario``."""
    g = parser.add_argument_group("beam parameters (default: the paper's section 5)")
    if scenario:
        g.add_argument("--scenario", metavar="FILE", default=None,
                       help="take the beam parameters from a scenario TOML file (options below override)")
    for opt, field, unit in _BEAM_OPTIONS:
        g.add_argument(f"--{opt}", dest=f"beam_{field}", type=float, default=None, metavar="VALUE",
                       help=f"{field} in {unit} (default {getattr(PAPER_BEAM, field):g})")


def beam_from_args(args: argparse.Namespace, base: BeamParams = PAPER_BEAM, *,
                   read_scenario: bool = True) -> BeamParams:
    """The beam parameters given on the command line (``ValueError`` names a bad one).

    With ``read_scenario``, ``--scenario FILE`` gives the base values; otherwise ``base`` does."""
    if read_scenario and getattr(args, "scenario", None):
        from flexmodal.scenario_file import load_scenario

        base = load_scenario(args.scenario).beam
    overrides = {field: getattr(args, f"beam_{field}") for _, field, _ in _BEAM_OPTIONS
                 if getattr(args, f"beam_{field}", None) is not None}
    return replace(base, **overrides) if overrides else base


def add_study_arguments(parser: argparse.ArgumentParser, *, quick: str, out_default: str,
                        out_metavar: str = "DIR", out_help: str | None = None) -> None:
    """Add a study command's ``--quick``, ``--json``, ``--out``, ``--quiet``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    quick : str
        What ``--quick`` runs (help text).
    out_default : str
        Default of ``--out`` (a folder or file name, relative to the working directory).
    out_metavar : str
        ``DIR`` or ``FILE``.
    out_help : str, optional
        Help of ``--out``; default "where to save the study (default ./OUT_DEFAULT)".
    """
    parser.add_argument("--quick", action="store_true", help=quick)
    parser.add_argument("--json", action="store_true", help="print the study as JSON")
    parser.add_argument("--out", metavar=out_metavar, default=out_default,
                        help=out_help or f"where to save the study (default ./{out_default})")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def study_progress(args: argparse.Namespace, command: str):
    """A progress callback ``msg -> None`` printing ``[command] msg`` on stderr (nothing with --quiet)."""

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"[{command}] {msg}", file=sys.stderr, flush=True)

    return progress


def print_json(obj: object) -> None:
    """Write ``obj`` as JSON to stdout (non-finite floats are refused)."""
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def check_fd_range(params: BeamParams, dx: float) -> None:
    """``ValueError`` if the FD grid's highest frequency, about ``4 sqrt(EI/rho) / dx^2``, is not
    representable (its square overflows): valid but extreme EI, rho, dx."""
    p = params
    top = 16.0 * (p.EI / p.rho) / dx**4
    if not (0.0 < top < 1e280):
        raise ValueError(f"the FD grid's highest frequency squared, 16 EI/(rho dx^4) = {top:.3g} 1/s^2, is "
                         f"outside floating point's safe range (EI={p.EI:g} N m^2, rho={p.rho:g} kg/m, "
                         f"dx={dx:g} m)")


def check_solver_range(params: BeamParams, n_modes: int) -> None:
    """``ValueError`` with a clear message if valid but extreme parameters are outside the range
    the mode solvers handle (instead of a SciPy root-finder message later).

    The problem depends on the ratios ``mu = m/(rho L)``, ``eta = I_h/(rho L^3)`` and the
    frequency scale ``c = sqrt(EI/(rho L^4))``, 1/s: ``omega_n ~ (n pi)^2 c`` must be representable.
    """
    p = params
    mu, eta = p.m / (p.rho * p.L), p.I_h / (p.rho * p.L**3)
    c2 = p.EI / p.rho / p.L**4
    what = (f"(rho={p.rho:g} kg/m, L={p.L:g} m, EI={p.EI:g} N m^2, I_h={p.I_h:g} kg m^2, m={p.m:g} kg)")
    if not mu <= MU_MAX:
        raise ValueError(f"tip-mass ratio m/(rho L) = {mu:.3g} is above {MU_MAX:g}, the range the mode "
                         f"solver supports {what}")
    if not eta <= ETA_MAX:
        raise ValueError(f"hub ratio I_h/(rho L^3) = {eta:.3g} is above {ETA_MAX:g}, the range the mode "
                         f"solver supports {what}")
    top = c2 * (n_modes * 3.1416) ** 4
    if not (1e-280 < c2 and top < 1e280):
        raise ValueError(f"frequency scale EI/(rho L^4) = {c2:.3g} 1/s^2 gives omega^2 up to {top:.3g} for "
                         f"{n_modes} modes, outside floating point's safe range {what}")
