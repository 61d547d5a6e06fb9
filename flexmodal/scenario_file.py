"""Scenario files: a :class:`~flexmodal.scenario.Scenario` as commented TOML.

A scenario file has the sections ``[simulation]``, ``[beam]``, ``[controller]``, ``[bounds]``,
``[disturbances]``, ``[initial]`` and ``[solver]``; the ``[simulation]`` keys may also be
given at the top level (before any section).  ``[controller]`` names a registered controller
(``kind``, default ``"paper"``) and holds its gains, whose keys, units and defaults come from the
controller's ``Gains`` dataclass (fields and their ``metadata["doc"]``).  Files written before
controllers were plug-ins have a ``[gains]`` section instead: it is read as the gains of the
selected controller (the paper's), so they load and run unchanged.  Every key is optional: a missing key takes
the value of the paper's section 5 (:func:`~flexmodal.scenario.paper_scenario`), and a
missing ``name`` is ``"custom"``.  ``flexmodal scenario show paper`` prints a complete file
with the unit of every key.  The format (:data:`SECTIONS`) is derived from the dataclasses: a
section's keys are its dataclass's fields (for ``[simulation]``, ``[bounds]``, ``[disturbances]``
and ``[initial]`` those with a ``metadata["doc"]``), typed by their annotation, commented by
``metadata["doc"]``, formulas in the variables ``metadata["formula"]`` (see ``keys_of``).

Formulas (``bounds.B3``, ``disturbances.*``, ``initial.w0``, ``initial.w_t0``) are strings
in the restricted language of :mod:`flexmodal.formula` (never ``eval``); a plain number is
accepted wherever a formula is.  The formula text is kept in the scenario's ``sources`` /
``B3_source`` fields, so results carry it.

Every problem is a one-line :class:`ValueError` that starts with the file name and names
the key, e.g. ``scenario.toml: unknown key 'beam.EJ' (allowed: rho, L, EI, I_h, m)``.

Examples
--------
>>> from flexmodal.scenario import paper_scenario
>>> sc = parse_scenario('[gains]\\nk1 = 20\\n[disturbances]\\nd0 = "0.1*sin(t)"')
>>> sc.gains.k1, sc.disturbances.sources["d0"], float(sc.disturbances.d0(0.0))
(20.0, '0.1*sin(t)', 0.0)
>>> parse_scenario(dump_scenario(paper_scenario())).to_dict() == paper_scenario().to_dict()
True
"""

from __future__ import annotations

import datetime
import math
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from .bounds import Bounds, paper_bounds
from .controllers import get_controller
from .disturbances import Disturbances, paper_disturbances
from .formula import Formula, FormulaError, constant, parse_formula
from .params import PAPER_BEAM
from .scenario import InitialConditions, Scenario, SolverSettings

__all__ = ["SECTIONS", "gains_keys", "load_scenario", "parse_scenario", "scenario_from_dict", "dump_scenario"]


# ------------------------------------------------------------------------------- format


@dataclass(frozen=True)
class _Key:
    """One key of the format: its kind, its documentation and, for formulas, its variables."""

    kind: str  # "number", "integer", "string", "numbers" (array of numbers) or "formula"
    doc: str  # unit and meaning (the comment written by dump_scenario)
    variables: tuple[str, ...] = ()
    optional: bool = False  # may be unset (no default value): solver.dt, initial.w0, initial.w_t0


_NUM, _INT, _STR, _NUMS = "number", "integer", "string", "numbers"


_KINDS = {"float": _NUM, "int": _INT, "str": _STR, "tuple": _NUMS}


def gains_keys(kind: str = "paper") -> dict[str, _Key]:
    """The ``[controller]`` keys of a registered controller: ``kind`` and one per field of its
    ``Gains`` dataclass (type from the annotation, comment from ``metadata["doc"]``)."""

    keys = {"kind": _Key(_STR, "registered controller (flexmodal controllers), default \"paper\"")}
    return {**keys, **keys_of(get_controller(kind).Gains)}


def keys_of(cls: type, documented_only: bool = False) -> dict[str, _Key]:
    """The keys of a frozen dataclass section, in field order: one per field (with ``documented_only``,
    per field with a ``metadata["doc"]``); the type from the annotation (float, int, str, tuple of
    floats), the comment from ``metadata["doc"]``, a formula in the variables ``metadata["formula"]``,
    ``metadata["optional"]`` for fields that may be unset (None)."""
    from dataclasses import fields

    out = {}
    for f in fields(cls):
        if documented_only and "doc" not in f.metadata:
            continue
        typ = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
        kind = "formula" if "formula" in f.metadata else _KINDS.get(typ.split("|")[0].split("[")[0].strip(),
                                                                     _NUM)
        out[f.name] = _Key(kind, f.metadata.get("doc", ""), tuple(f.metadata.get("formula", ())),
                           bool(f.metadata.get("optional")))
    return out


#: The format: section -> key -> description, in the order written by :func:`dump_scenario`; every
#: section from its dataclass (``[simulation]``: the documented scalar fields of :class:`Scenario`).
SECTIONS: dict[str, dict[str, _Key]] = {
    "simulation": keys_of(Scenario, documented_only=True),
    "beam": keys_of(PAPER_BEAM.__class__),
    "controller": gains_keys("paper"),
    "bounds": keys_of(Bounds, documented_only=True),
    "disturbances": keys_of(Disturbances, documented_only=True),
    "initial": keys_of(InitialConditions, documented_only=True),
    "solver": keys_of(SolverSettings),
}
#: The pre-plug-in ``[gains]`` section (still read: the gains of the selected controller).
LEGACY_GAINS = "gains"

_HEADER = """\
# flexmodal scenario file (TOML).  Units are SI; every key is optional and a missing key
# takes the value of the paper's section 5.  The [simulation] keys may also be given at
# the top level.  Formulas are strings of numbers, + - * / ** ( ), pi, the functions
# sin cos exp tanh sqrt abs and the variables named in the comment (t in s, x in m);
# a plain number is accepted wherever a formula is.
"""


# ------------------------------------------------------------------------------- reading


def load_scenario(path: str | PathLike[str]) -> Scenario:
    """Read a scenario file.

    Parameters
    ----------
    path : str or path-like
        The TOML file.

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        If the file cannot be read, is not UTF-8 or not TOML, or any key is unknown, of the
        wrong type or has an invalid value; the one-line message starts with ``path``.
    """
    origin = str(path)
    try:
        data = Path(path).read_bytes()
    except IsADirectoryError:
        raise ValueError(f"{origin}: cannot read scenario file: is a directory") from None
    except OSError as exc:
        raise ValueError(f"{origin}: cannot read scenario file: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{origin}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                         f"{exc.start})") from None
    return parse_scenario(text, origin)


def parse_scenario(text: str, origin: str = "<string>") -> Scenario:
    """Parse the text of a scenario file.

    Parameters
    ----------
    text : str
        TOML text.
    origin : str, optional
        Name used at the start of error messages (the file name).

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        For invalid TOML (the message gives tomllib's line and column) and for everything
        :func:`scenario_from_dict` rejects.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{origin}: invalid TOML: {exc}") from None
    return scenario_from_dict(data, origin)


def scenario_from_dict(d: Mapping[str, Any], origin: str = "<dict>") -> Scenario:
    """Build a scenario from a nested mapping with the layout of a scenario file.

    Besides what TOML can express, ``None`` is accepted for the keys that may be unset
    (``solver.dt``, ``initial.w0``, ``initial.w_t0``), so that the output of
    :meth:`Scenario.to_dict` (simulation keys at the top level) is accepted back.

    Parameters
    ----------
    d : mapping
        Section name -> mapping of keys, and/or top-level simulation keys.
    origin : str, optional
        Name used at the start of error messages.

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        One line naming the offending key: unknown section or key, wrong type, formula
        error, or a value the dataclasses reject.
    """
    if not isinstance(d, Mapping):
        raise ValueError(f"{origin}: a scenario must be a table, got {_describe(d)}")
    from .implementation.config import pop_sections

    d = dict(d)
    implementation = pop_sections(d, origin)  # [sensors], [actuators], [controller.model]
    values = _read_all(d, origin)
    beam = _build(PAPER_BEAM, values["beam"], origin)
    ctl = dict(values["controller"])
    kind = ctl.pop("kind", (None, "paper"))[1]
    if ctl and values[LEGACY_GAINS]:
        raise ValueError(f"{origin}: give the gains in [controller] or in [gains] (old files), not both")
    gains = _build(get_controller(kind).Gains(), ctl or values[LEGACY_GAINS], origin)
    bounds = _with_formulas(paper_bounds(), values["bounds"], origin, "B3_source")
    try:
        bounds.validate(beam.L)
    except ValueError as exc:
        raise _key_error(origin, values["bounds"].get("B3", ("bounds.B3", None))[0], exc) from None
    disturbances = _with_formulas(paper_disturbances(), values["disturbances"], origin, "sources")
    initial = _with_formulas(InitialConditions(), values["initial"], origin, "sources")
    # "method" last: its check ("rk4" needs dt) depends on dt.
    solver_values = dict(values["solver"])
    if "method" in solver_values:
        solver_values["method"] = solver_values.pop("method")
    solver = _build(SolverSettings(), solver_values, origin)
    sc = Scenario(beam=beam, gains=gains, bounds=bounds, disturbances=disturbances,
                  initial=initial, solver=solver, controller=kind)
    sc = _build(sc, values["simulation"], origin)
    if implementation:
        try:
            sc = replace(sc, **implementation)
        except ValueError as exc:
            raise ValueError(f"{origin}: {exc}") from None
    _probe(sc, values, origin)
    return sc


def _read_all(d: Mapping[str, Any], origin: str) -> dict[str, dict[str, tuple[str, Any]]]:
    """Check names and types; return section -> key -> (label, converted value)."""
    sim = SECTIONS["simulation"]
    out: dict[str, dict[str, tuple[str, Any]]] = {s: {} for s in (*SECTIONS, LEGACY_GAINS)}
    for name, value in d.items():
        if name == "controller":
            _read_controller(value, out["controller"], origin)
        elif name in SECTIONS or name == LEGACY_GAINS:
            section = SECTIONS.get(name) or _legacy_gains(d, origin)
            if not isinstance(value, Mapping):
                raise ValueError(f"{origin}: '{name}' must be a table ([{name}]), got {_describe(value)}")
            for key, v in value.items():
                label = f"{name}.{key}"
                if key not in section:
                    what = "section" if isinstance(v, Mapping) else "key"
                    raise ValueError(f"{origin}: unknown {what} '{label}' (allowed: "
                                     f"{', '.join(section)})")
                if key in out[name]:
                    raise ValueError(f"{origin}: '{key}' is given both at the top level and as '{label}'")
                out[name][key] = (label, _convert(section[key], label, v, origin))
        elif name in sim:
            if name in out["simulation"]:
                raise ValueError(f"{origin}: '{name}' is given both at the top level and as "
                                 f"'simulation.{name}'")
            out["simulation"][name] = (name, _convert(sim[name], name, value, origin))
        else:
            what = "section" if isinstance(value, Mapping) else "key"
            raise ValueError(f"{origin}: unknown {what} '{name}' (sections: {', '.join(SECTIONS)}; "
                             f"top-level keys: {', '.join(sim)})")
    return out


def _kind_of(d: Mapping[str, Any], origin: str) -> str:
    """The controller kind a mapping selects (default ``"paper"``), checked to be registered."""
    c = d.get("controller")
    kind = c if isinstance(c, str) else (c.get("kind", "paper") if isinstance(c, Mapping) else "paper")
    if not isinstance(kind, str):
        raise ValueError(f"{origin}: 'controller.kind' must be a string, got {_describe(kind)}")
    try:
        get_controller(kind)
    except ValueError as exc:
        raise ValueError(f"{origin}: 'controller.kind': {exc}") from None
    return kind


def _legacy_gains(d: Mapping[str, Any], origin: str) -> dict[str, _Key]:
    keys = dict(gains_keys(_kind_of(d, origin)))
    keys.pop("kind")
    return keys


def _read_controller(value: Any, out: dict[str, tuple[str, Any]], origin: str) -> None:
    """``[controller]`` (a table: kind and gains) or a top-level ``controller = "NAME"``."""
    if isinstance(value, str):
        _kind_of({"controller": value}, origin)
        out["kind"] = ("controller", value)
        return
    if not isinstance(value, Mapping):
        raise ValueError(f"{origin}: 'controller' must be a table ([controller]) or a name, got "
                         f"{_describe(value)}")
    keys = gains_keys(_kind_of({"controller": value}, origin))
    for key, v in value.items():
        label = f"controller.{key}"
        if key not in keys:
            what = "section" if isinstance(v, Mapping) else "key"
            raise ValueError(f"{origin}: unknown {what} '{label}' (allowed: {', '.join(keys)})")
        out[key] = (label, _convert(keys[key], label, v, origin))


def _convert(spec: _Key, label: str, value: Any, origin: str) -> Any:
    """The value of one key, type-checked (numbers: int -> float; formulas -> Formula)."""
    if value is None and spec.optional:
        return None
    is_number = isinstance(value, int | float) and not isinstance(value, bool)
    if spec.kind == _NUM:
        if not is_number:
            raise ValueError(f"{origin}: '{label}' must be a number, got {_describe(value)}")
        try:
            return float(value)
        except OverflowError:
            raise ValueError(f"{origin}: '{label}' is too large: {value}") from None
    if spec.kind == _INT:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{origin}: '{label}' must be an integer, got {_describe(value)}")
        return value
    if spec.kind == _NUMS:
        if not isinstance(value, list | tuple):
            raise ValueError(f"{origin}: '{label}' must be an array of numbers, got {_describe(value)}")
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"{origin}: '{label}[{i}]' must be a number, got {_describe(v)}")
            out.append(float(v))
        return tuple(out)
    if spec.kind == _STR:
        if not isinstance(value, str):
            raise ValueError(f"{origin}: '{label}' must be a string, got {_describe(value)}")
        return value
    # formula
    try:
        if is_number:
            return constant(value, spec.variables, name=label)
        if isinstance(value, str):
            return parse_formula(value, spec.variables, name=label)
    except OverflowError:
        raise ValueError(f"{origin}: '{label}' is too large: {value}") from None
    except FormulaError as exc:
        raise _key_error(origin, label, exc) from None
    raise ValueError(f"{origin}: '{label}' must be a formula (a string) or a number, got "
                     f"{_describe(value)}")


def _key_error(origin: str, label: str, exc: Exception) -> ValueError:
    """``origin: 'label': message`` (formula errors without the parser's own label)."""
    msg = str(exc)
    if isinstance(exc, FormulaError):
        msg = msg.removeprefix(f"formula {label!r}: ").removeprefix(f"formula {label!r} ")
        return ValueError(f"{origin}: '{label}': formula error: {msg}")
    return ValueError(f"{origin}: '{label}': {msg}")


def _build(obj: Any, values: Mapping[str, tuple[str, Any]], origin: str) -> Any:
    """Apply the values one key at a time, so that a rejected value is blamed on its key."""
    for key, (label, value) in values.items():
        try:
            obj = replace(obj, **{key: value})
        except ValueError as exc:
            raise _key_error(origin, label, exc) from None
    return obj


def _with_formulas(obj: Any, values: Mapping[str, tuple[str, Any]], origin: str, source_field: str) -> Any:
    """Like :func:`_build`, with formulas wrapped as callables and their text kept as sources."""
    plain, funcs = {}, {}
    for key, (label, value) in values.items():
        spec = _spec_of(label)
        (funcs if spec.kind == "formula" else plain)[key] = (label, value)
    obj = _build(obj, plain, origin)
    if source_field == "B3_source":  # Bounds: one formula with its own source field
        if "B3" in funcs:
            f = funcs["B3"][1]
            obj = replace(obj, B3=_Wrapped(f), B3_source=f.source)
        return obj
    changes: dict[str, Any] = {}
    sources = dict(getattr(obj, source_field))
    for key, (_label, f) in funcs.items():
        changes[key] = None if f is None else _Wrapped(f)
        if f is None:
            sources.pop(key, None)
        else:
            sources[key] = f.source
    if not funcs:
        return obj
    try:
        return replace(obj, **changes, **{source_field: sources})
    except ValueError as exc:  # e.g. a formula and modal amplitudes for the same field
        raise _key_error(origin, next(iter(funcs.values()))[0], exc) from None


def _spec_of(label: str) -> _Key:
    section, _, key = label.rpartition(".")
    if section in ("controller", LEGACY_GAINS) or label == "controller":
        return _Key(_NUM, "")
    return SECTIONS[section or "simulation"][key]


def _probe(sc: Scenario, values: Mapping[str, Mapping[str, tuple[str, Any]]], origin: str) -> None:
    """Evaluate the given formulas on a grid of (0..L) x (0..t_final): report NaN/inf now."""
    x = np.linspace(0.0, sc.beam.L, 101)
    t = np.linspace(0.0, sc.t_final, 201)
    grids = {("t",): {"t": t}, ("x",): {"x": x}, ("x", "t"): {"x": x[:, None], "t": t[None, :]}}
    for section in ("disturbances", "initial"):
        for label, f in values[section].values():
            if isinstance(f, Formula):
                try:
                    f(**grids[_spec_of(label).variables])
                except FormulaError as exc:
                    raise _key_error(origin, label, exc) from None


@dataclass(frozen=True)
class _Wrapped:
    """A :class:`Formula` as the positional callable the dataclasses expect (picklable)."""

    formula: Formula

    def __call__(self, *args: Any) -> np.ndarray:
        names = ("x", "t") if len(args) == 2 else tuple(self.formula.variables)
        return self.formula(**dict(zip(names, args, strict=True)))

    def __repr__(self) -> str:
        return f"<formula {self.formula.source!r}>"


def _describe(value: Any) -> str:
    """A value as the TOML type and text an error message shows, e.g. ``string "15"``."""
    if isinstance(value, bool):
        return f"boolean {'true' if value else 'false'}"
    if isinstance(value, str):
        return f"string {_toml_string(value)}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"float {_toml_float(value) if math.isfinite(value) else value}"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list | tuple):
        return "an array"
    if isinstance(value, datetime.datetime | datetime.date | datetime.time):
        return f"date/time {value.isoformat()}"
    return type(value).__name__


# ------------------------------------------------------------------------------- writing


def dump_scenario(scenario: Scenario) -> str:
    """A complete, commented TOML text of ``scenario`` (every key, with its unit).

    :func:`parse_scenario` of the text gives a scenario with the same :meth:`Scenario.to_dict`;
    keys that are unset (``solver.dt``, ``initial.w0``, ``initial.w_t0`` when None) are
    written as comments.

    Raises
    ------
    ValueError
        If a function of the scenario has no formula source that :func:`parse_formula`
        accepts (a callable built in Python cannot be written).
    """
    values = _values_of(scenario)
    lines = [_HEADER.rstrip("\n")]
    sections = {**SECTIONS, "controller": gains_keys(scenario.controller)}
    for section, keys in sections.items():
        lines += ["", f"[{section}]"]
        for key, spec in keys.items():
            value = values[section][key]
            if value is None:
                lines.append(_line(f"# {key} = (not set)", spec.doc + _unset_note(section, key)))
            else:
                lines.append(_line(f"{key} = {_toml_value(value)}", spec.doc))
    from .implementation.config import toml_lines

    lines += toml_lines(scenario.sensors, scenario.actuators, scenario.controller_model)
    return "\n".join(lines) + "\n"


def _unset_note(section: str, key: str) -> str:
    return "; not set: adaptive methods need none" if key == "dt" else "; not set: zero"


def _line(assignment: str, comment: str) -> str:
    return f"{assignment:<22}  # {comment}"


def _values_of(sc: Scenario) -> dict[str, dict[str, Any]]:
    """Section -> key -> value (str for formulas, None for unset) of a scenario."""
    ini, dist = sc.initial, sc.disturbances
    for sources, section in ((dist.sources, "disturbances"), (ini.sources, "initial")):
        extra = sorted(set(sources) - {k for k, spec in SECTIONS[section].items() if spec.kind == "formula"})
        if extra:
            raise ValueError(f"cannot write sources {extra}: not keys of the scenario format")
    out: dict[str, dict[str, Any]] = {"beam": sc.beam.to_dict(),
                                      "controller": {"kind": sc.controller, **asdict(sc.gains)}}
    b3 = {"B3": sc.bounds.B3_source or None}
    for section, obj, sources in (("simulation", sc, {}), ("bounds", sc.bounds, b3), ("disturbances", dist,
                                  dist.sources), ("initial", ini, ini.sources), ("solver", sc.solver, {})):
        out[section] = {}
        for key, spec in SECTIONS[section].items():
            value, label = getattr(obj, key), f"{section}.{key}"
            if spec.kind == "formula":
                if value is None and sources.get(key) is not None:
                    raise ValueError(f"cannot write '{label}': it has a source {sources[key]!r} but no "
                                     "function")
                value = None if value is None else _source(label, value, sources.get(key))
            out[section][key] = value
    return out


def _source(label: str, fun: Any, src: str | None) -> str:
    """The formula text to write for a function, checked to parse back."""
    if src is None:
        raise ValueError(f"cannot write '{label}': the function {fun!r} has no formula source")
    try:
        parse_formula(src, _spec_of(label).variables, name=label)
    except FormulaError as exc:
        raise ValueError(f"cannot write '{label}': its source does not parse: {exc}") from None
    return src


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        raise TypeError("booleans are not part of the scenario format")
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_float(float(v)) for v in value) + "]"
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _toml_float(value)
    raise TypeError(f"cannot write {value!r} as a scenario value")


def _toml_float(v: float) -> str:
    """``repr`` of a finite float, which is also a TOML float that reads back exactly."""
    if not math.isfinite(v):
        raise ValueError(f"cannot write the non-finite number {v!r}")
    return repr(float(v))


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_string(s: str) -> str:
    """A TOML basic string (control characters escaped)."""
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'
