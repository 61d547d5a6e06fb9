"""Command-line options of the sensor and actuator models (``flexmodal simulate`` and studies).

They override the scenario's ``[sensors]``, ``[actuators]`` and ``[controller.model]`` sections
key by key (docs/implementation.md):

=================================  ===========================================================
option                             section key
=================================  ===========================================================
``--sample-period TS``             ``sensors.sample_period`` (s; 0 = continuous)
``--noise-std SIGNAL=STD`` ...     ``sensors.noise_std`` (signal's SI unit)
``--quantise SIGNAL=STEP`` ...     ``sensors.quantisation`` (signal's SI unit)
``--seed N``                       ``sensors.seed``
``--delay K``                      ``sensors.delay`` (samples)
``--velocity backward|exact``      ``sensors.velocity``
``--strain-gauges X1,X2,...``      ``sensors.strain_gauges`` (m, in [0, L])
``--deflection point|strain``      ``sensors.deflection``
``--saturate INPUT=LIMIT`` ...     ``actuators.saturation`` (u0 N m, uL N, u N/m)
``--rate-limit INPUT=RATE`` ...    ``actuators.rate_limit`` (input's unit per s)
``--lag INPUT=TAU`` ...            ``actuators.lag`` (s)
``--patches K``                    ``actuators.patches``
``--model KEY=VALUE`` ...          ``[controller.model]`` (the controller's own beam parameter)
=================================  ===========================================================

Every bad value is a ``ValueError`` whose one-line message names the option and what is allowed.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

from .actuation import INPUTS
from .mismatch import MODEL_KEYS

__all__ = ["add_arguments", "apply_arguments", "parse_assignment", "parse_positions"]

_VELOCITY = ("backward", "exact")
_DEFLECTION = ("point", "strain")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options to ``parser`` (an argument group 'sensors and actuators')."""
    g = parser.add_argument_group("sensors and actuators (docs/implementation.md)")
    inputs = ", ".join(INPUTS)
    g.add_argument("--sample-period", type=float, default=None, metavar="TS",
                   help="sampling period of the digital controller in s (0 = continuous, the default)")
    g.add_argument("--noise-std", action="append", default=[], metavar="SIGNAL=STD",
                   help="Gaussian noise std of a signal the controller measures (e.g. theta=1e-4, w_xx=1e-3; "
                        "SI unit of the signal), repeatable; needs --sample-period > 0")
    g.add_argument("--quantise", action="append", default=[], metavar="SIGNAL=STEP",
                   help="quantisation step of a measured signal (its SI unit, e.g. theta=1.5e-3), "
                        "repeatable; needs --sample-period > 0")
    g.add_argument("--seed", type=int, default=None, metavar="N", help="seed of the noise (>= 0)")
    g.add_argument("--delay", default=None, metavar="K",
                   help="transport delay of every reading in samples (integer >= 0); "
                        "needs --sample-period > 0")
    g.add_argument("--velocity", default=None, metavar="|".join(_VELOCITY),
                   help="rates by backward differences of the readings (paper, section 4) or exact rate "
                        "sensors (scenario default: backward)")
    g.add_argument("--strain-gauges", default=None, metavar="X1,X2,...",
                   help="strain-gauge positions in m in [0, L] (at least 2): w_xx, w_xxx, w_xxxx from a "
                        "spline through them; needs --sample-period > 0")
    g.add_argument("--deflection", default=None, metavar="|".join(_DEFLECTION),
                   help="w from point sensors, or from the strain gauges by double integration")
    g.add_argument("--saturate", action="append", default=[], metavar="INPUT=LIMIT",
                   help=f"saturation |input| <= LIMIT of an input ({inputs}), repeatable")
    g.add_argument("--rate-limit", action="append", default=[], metavar="INPUT=RATE",
                   help=f"|d input/dt| <= RATE (input's unit per s) of an input ({inputs}), repeatable; "
                        "needs --sample-period > 0")
    g.add_argument("--lag", action="append", default=[], metavar="INPUT=TAU",
                   help=f"first-order actuator lag with time constant TAU in s of an input ({inputs}), "
                        "repeatable; needs --sample-period > 0")
    g.add_argument("--patches", default=None, metavar="K",
                   help="u(x) from K equal piezo patches, constant on each (integer >= 0; 0 = node by node)")
    g.add_argument("--model", action="append", default=[], metavar="KEY=VALUE",
                   help=f"the controller's own beam parameter ({', '.join(MODEL_KEYS)}), repeatable")


def parse_assignment(option: str, text: str, allowed) -> tuple[str, float]:
    """``"NAME=VALUE"`` -> (name, float); ValueError naming ``option`` and the allowed names."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep:
        raise ValueError(f"{option} expects NAME=VALUE, got {text!r}")
    if name not in allowed:
        raise ValueError(f"{option}: unknown name {name!r} (allowed: {', '.join(allowed)})")
    try:
        v = float(value)
    except ValueError:
        raise ValueError(f"{option} {name}: the value must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{option} {name}: the value must be finite, got {value!r}")
    return name, v


def parse_positions(option: str, text: str, L: float) -> tuple[float, ...]:
    """``"X1,X2,..."`` -> sorted distinct positions in [0, L] (m); ValueError naming ``option``."""
    from .curvature import check_gauges

    values = []
    for item in text.split(","):
        try:
            values.append(float(item))
        except ValueError:
            raise ValueError(f"{option} expects comma-separated positions in m, got {item.strip()!r} "
                             f"in {text!r}") from None
        if not 0.0 <= values[-1] <= L:
            raise ValueError(f"{option}: every position must be in [0, L = {L:g}] m, got {values[-1]:g}")
    return tuple(float(v) for v in check_gauges(values, L, option))


def _count(option: str, text: str) -> int:
    try:
        k = int(text)
    except ValueError:
        raise ValueError(f"{option} must be an integer >= 0, got {text!r}") from None
    if k < 0:
        raise ValueError(f"{option} must be an integer >= 0, got {k}")
    return k


def _choice(option: str, text: str, allowed: tuple[str, ...]) -> str:
    if text not in allowed:
        raise ValueError(f"{option} must be one of {', '.join(allowed)}, got {text!r}")
    return text


def _table(option: str, texts, base, allowed, positive: bool, what: str) -> dict[str, float]:
    """``base`` updated by ``NAME=VALUE`` texts, each value > 0 (``positive``) or >= 0."""
    table = dict(base)
    for text in texts:
        k, v = parse_assignment(option, text, allowed)
        if (v <= 0) if positive else (v < 0):
            raise ValueError(f"{option} {k}: the {what} must be {'> 0' if positive else '>= 0'}, got {v:g}")
        table[k] = v
    return table


def _sensor_changes(sc, args: argparse.Namespace) -> dict:
    """The structural ``[sensors]`` changes (everything but noise and quantisation)."""
    ch: dict = {}
    if getattr(args, "sample_period", None) is not None:
        if args.sample_period < 0 or not math.isfinite(args.sample_period):
            raise ValueError(f"--sample-period must be a finite number >= 0 (s), got {args.sample_period}")
        ch["sample_period"] = args.sample_period
    if getattr(args, "seed", None) is not None:
        if args.seed < 0:
            raise ValueError(f"--seed must be an integer >= 0, got {args.seed}")
        ch["seed"] = args.seed
    if getattr(args, "delay", None) is not None:
        ch["delay"] = _count("--delay", args.delay)
    if getattr(args, "velocity", None) is not None:
        ch["velocity"] = _choice("--velocity", args.velocity, _VELOCITY)
    if getattr(args, "strain_gauges", None) is not None:
        ch["strain_gauges"] = parse_positions("--strain-gauges", args.strain_gauges, sc.beam.L)
    if getattr(args, "deflection", None) is not None:
        ch["deflection"] = _choice("--deflection", args.deflection, _DEFLECTION)
    return ch


_SAMPLED_ONLY = (("--noise-std", "noise_std"), ("--quantise", "quantise"), ("--delay", "delay"),
                 ("--strain-gauges", "strain_gauges"), ("--rate-limit", "rate_limit"), ("--lag", "lag"))


def _needs_sampling(args: argparse.Namespace) -> None:
    """A one-line usage error for a sampled-only option on the continuous loop."""
    for flag, attr in _SAMPLED_ONLY:
        if getattr(args, attr, None):
            raise ValueError(f"{flag} needs a sampled loop: give --sample-period TS > 0 (s) "
                             "(or sensors.sample_period > 0)")


def apply_arguments(sc, args: argparse.Namespace):
    """The scenario with the options applied (ValueError naming the option on bad input)."""
    sens, act = sc.sensors, sc.actuators
    s_changes = _sensor_changes(sc, args)
    gauges = s_changes.get("strain_gauges", sens.strain_gauges)
    if s_changes.get("deflection") == "strain" and len(gauges) < 2:
        raise ValueError("--deflection strain needs strain gauges: give --strain-gauges X1,X2,... (m)")
    Ts = s_changes.get("sample_period", sens.sample_period)
    if Ts == 0.0:
        _needs_sampling(args)
    if getattr(args, "noise_std", None) or getattr(args, "quantise", None):
        from ..controllers import get_controller
        from .sampled_loop import noise_names

        draft = replace(sens, **{**s_changes, "sample_period": Ts or 1.0})  # only for the sensor names
        allowed = noise_names(get_controller(sc.controller), draft)  # the raw sensors these settings give
        if args.noise_std:
            s_changes["noise_std"] = _table("--noise-std", args.noise_std, sens.noise_std, allowed, False,
                                            "std")
        if getattr(args, "quantise", None):
            s_changes["quantisation"] = _table("--quantise", args.quantise, sens.quantisation, allowed, False,
                                               "step")
    changes: dict = {}
    if s_changes:
        changes["sensors"] = replace(sens, **s_changes)
    a_changes: dict = {}
    for flag, attr, key, what in (("--saturate", "saturate", "saturation", "limit"),
                                  ("--rate-limit", "rate_limit", "rate_limit", "rate"),
                                  ("--lag", "lag", "lag", "time constant")):
        if getattr(args, attr, None):
            a_changes[key] = _table(flag, getattr(args, attr), getattr(act, key), tuple(INPUTS), True, what)
    if getattr(args, "patches", None) is not None:
        a_changes["patches"] = _count("--patches", args.patches)
    if a_changes:
        changes["actuators"] = replace(act, **a_changes)
    if getattr(args, "model", None):
        table = dict(sc.controller_model)
        for text in args.model:
            k, v = parse_assignment("--model", text, MODEL_KEYS)
            table[k] = v
        changes["controller_model"] = tuple(sorted(table.items()))
    return replace(sc, **changes) if changes else sc
