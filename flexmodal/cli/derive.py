"""``flexmodal derive [--latex] [--system ...]``: equations of motion from Hamilton's principle."""

from __future__ import annotations

import argparse

HELP = "derive the PDE, boundary conditions and hub equation from the energies (Hamilton)"

SYSTEMS = {"paper": {}, "no-tip-mass": {"tip_mass": False},
           "tip-inertia": {"tip_mass": True, "tip_inertia": True}}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register ``--latex`` and ``--system``."""
    parser.add_argument("--latex", action="store_true", help="print LaTeX instead of text")
    parser.add_argument("--system", default="paper",
                        help=f"energy to derive from: {', '.join(SYSTEMS)} (default paper)")


def run(args: argparse.Namespace) -> int:
    """Print the derived equations."""
    import sympy as sp

    from derivation.report import derived_equations

    if args.system not in SYSTEMS:
        raise ValueError(f"--system must be one of {', '.join(SYSTEMS)}, got {args.system!r}")
    eqs = derived_equations(**SYSTEMS[args.system])
    for name, eq in eqs.items():
        text = sp.latex(eq) if args.latex else sp.sstr(eq)
        print(f"{name}: {text}")
    if args.system == "paper":
        from derivation.frequency import clamped_frequency_equation, free_hub_frequency_equation

        for name, f in (("frequency equation, hub clamped (z = beta L, mu = m/(rho L))",
                         clamped_frequency_equation()),
                        ("frequency equation, hub free (eta = I_h/(rho L^3))",
                         free_hub_frequency_equation())):
            text = sp.latex(sp.Eq(f, 0)) if args.latex else f"{sp.sstr(f)} = 0"
            print(f"{name}: {text}")
    return 0
