"""Sweep specifications: parse and validate the TOML, expand the axes, key the runs.

A spec is a TOML file with one table ``[sweep]``::

    [sweep]
    scenario = "paper"                 # a built-in scenario or a scenario file (relative to the spec)
    metrics = ["peaks.uL", "margins.B2", "wall_time_s"]
    backend = "numpy"                  # or "fast": the compiled path (flexmodal.simulate backend)
    [sweep.set]                        # fixed overrides, applied to every run
    "simulation.t_final" = 2.0
    [sweep.grid]                       # full factorial grid (last axis fastest)
    "simulation.n_modes" = [4, 8]
    "beam.EI" = [1.5, 2.0]
    [sweep.random]                     # n seeded random samples (numpy default_rng(seed))
    n = 8
    seed = 1
    "gains.mu1" = {uniform = [2.0, 8.0]}
    [[sweep.cases]]                    # explicit runs: each table sets some paths together
    "simulation.plant" = "fd"
    "simulation.dx" = 0.05
    [sweep.reference]                  # a reference run for the reference.* metrics
    "simulation.n_modes" = 64

Every path is a ``section.key`` of the scenario file (:data:`flexmodal.scenario_file.SECTIONS`).
The runs are the product cases x grid x random samples (a missing family counts as one point).
Random distributions: ``uniform = [lo, hi]``, ``loguniform = [lo, hi]``, ``normal = [mean, sd]``,
``integers = [lo, hi]`` (both ends included) and ``choice = [v1, v2, ...]``; the axes are drawn
in the order they are written, ``n`` values each, from one generator seeded by ``seed``, so the
same spec gives the same samples.

A run's key is the first 16 hex digits of the SHA-256 of its fully resolved scenario dict (and,
when ``reference.*`` metrics are kept, the reference's; and the backend when it is not
``"numpy"``), as canonical JSON: two runs with the same parameters have the same key, whatever
spec or axis order produced them.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .apply import apply_values, base_dict, build_scenario, check_path, check_value, get_value
from .metrics import check_metrics

__all__ = ["SweepSpec", "Run", "load_spec", "parse_spec", "spec_from_dict", "run_key", "check_backend",
           "DISTRIBUTIONS", "BACKENDS"]

#: Names of the random distributions a ``[random]`` axis may use (see the module docstring).
DISTRIBUTIONS = ("uniform", "loguniform", "normal", "integers", "choice")
_SWEEP_KEYS = ("scenario", "metrics", "backend", "set", "grid", "random", "cases", "reference")
#: The simulation backends a sweep may use (``backend`` of :func:`flexmodal.simulate.simulate`).
BACKENDS = ("numpy", "fast")


@dataclass(frozen=True)
class Run:
    """One run: its key, its axis values and its resolved scenario dict."""

    key: str
    values: dict[str, Any]
    scenario: dict[str, Any] = field(repr=False)


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep specification (see the module docstring for the format).

    Attributes
    ----------
    origin : str
        Where it came from (file name), used in messages.
    scenario : str
        Base scenario: a built-in name or a file.
    metrics : tuple of str
    fixed : dict
        Path -> value applied to every run.
    grid : tuple of (path, values)
    random_n, random_seed : int
        Number of random samples and the seed (0 and None without ``[sweep.random]``).
    random : tuple of (path, distribution, parameters)
    cases : tuple of dict
    reference : dict or None
        Path -> value of the reference run (on top of the base and ``fixed``).
    base : dict
        The base scenario dict with ``fixed`` applied.
    backend : str
        ``"numpy"`` or ``"fast"`` (:data:`BACKENDS`): how every run is simulated.  The reference
        run always runs on numpy (LSODA), the reference of the convergence studies.
    """

    origin: str
    scenario: str
    metrics: tuple[str, ...]
    fixed: dict[str, Any]
    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    random_n: int
    random_seed: int | None
    random: tuple[tuple[str, str, tuple[Any, ...]], ...]
    cases: tuple[dict[str, Any], ...]
    reference: dict[str, Any] | None
    base: dict[str, Any] = field(repr=False)
    backend: str = "numpy"

    @property
    def axes(self) -> tuple[str, ...]:
        """The varied paths, in column order: cases, grid, random."""
        seen: dict[str, None] = {}
        for case in self.cases:
            seen.update(dict.fromkeys(case))
        seen.update(dict.fromkeys(p for p, _ in self.grid))
        seen.update(dict.fromkeys(p for p, _, _ in self.random))
        return tuple(seen)

    @property
    def needs_reference(self) -> bool:
        """Whether a ``reference.*`` metric is kept."""
        return any(m.startswith("reference.") for m in self.metrics)

    def reference_dict(self) -> dict[str, Any] | None:
        """The resolved scenario dict of the reference run (None if the metrics need none)."""
        if not self.needs_reference:
            return None
        return apply_values(self.base, self.reference or {}, self.origin)

    def samples(self) -> list[dict[str, Any]]:
        """The random samples, path -> value, ``random_n`` of them (one empty dict if none)."""
        if not self.random:
            return [{}]
        rng = np.random.default_rng(self.random_seed)
        columns = {path: _draw(rng, dist, params, self.random_n) for path, dist, params in self.random}
        return [{p: columns[p][i] for p in columns} for i in range(self.random_n)]

    def runs(self) -> list[Run]:
        """Every run of the sweep, in order (cases, then grid with the last axis fastest, then samples).

        Raises
        ------
        ValueError
            If a sampled value has the wrong type for its path, or two runs coincide.
        """
        ref = self.reference_dict()
        grid_paths = [p for p, _ in self.grid]
        out: list[Run] = []
        seen: dict[str, int] = {}
        cases = list(self.cases) or [{}]
        for case, point, sample in itertools.product(cases, itertools.product(*(v for _, v in self.grid)),
                                                     self.samples()):
            values = {**case, **dict(zip(grid_paths, point, strict=True)), **sample}
            d = apply_values(self.base, values, self.origin)
            key = run_key(d, ref, self.backend)
            if key in seen:
                raise ValueError(f"{self.origin}: runs {seen[key] + 1} and {len(out) + 1} have the same "
                                 f"parameters ({_fmt(values)})")
            seen[key] = len(out)
            resolved = {p: _get(d, p) for p in self.axes}
            out.append(Run(key, resolved, d))
        return out


def run_key(scenario: Mapping[str, Any], reference: Mapping[str, Any] | None = None,
            backend: str = "numpy") -> str:
    """16 hex digits of the SHA-256 of the canonical JSON of the resolved parameters.

    The backend enters the key only when it is not ``"numpy"``, so the keys of numpy runs are
    those of the sweeps written before backends existed (their folders still resume).
    """
    params: dict[str, Any] = {"scenario": scenario, "reference": reference}
    if backend != "numpy":
        params["backend"] = backend
    blob = json.dumps(params, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a spec file (one-line ``ValueError`` starting with the file name)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = getattr(exc, "strerror", None) or exc
        raise ValueError(f"{path}: cannot read the sweep spec: {why}") from None
    return parse_spec(text, str(path), p.parent)


def parse_spec(text: str, origin: str = "<spec>", relative_to: Path | None = None) -> SweepSpec:
    """Parse the text of a spec."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{origin}: invalid TOML: {exc}") from None
    return spec_from_dict(data, origin, relative_to)


def spec_from_dict(data: Mapping[str, Any], origin: str = "<spec>",
                   relative_to: Path | None = None) -> SweepSpec:
    """Validate a spec given as the dict of its TOML."""
    extra = sorted(set(data) - {"sweep"})
    if extra:
        raise ValueError(f"{origin}: unknown table or key {extra[0]!r} (a spec has one table, [sweep])")
    sw = data.get("sweep")
    if not isinstance(sw, Mapping):
        raise ValueError(f"{origin}: missing table [sweep]")
    for k in sw:
        if k not in _SWEEP_KEYS:
            raise ValueError(f"{origin}: unknown key 'sweep.{k}' (allowed: {', '.join(_SWEEP_KEYS)})")
    scenario = sw.get("scenario", "paper")
    if not isinstance(scenario, str):
        raise ValueError(f"{origin}: 'sweep.scenario' must be a string (a built-in name or a file)")
    try:
        base0 = base_dict(scenario, relative_to)
    except ValueError as exc:
        raise ValueError(f"{origin}: 'sweep.scenario': {exc}") from None
    if "metrics" not in sw:
        raise ValueError(f"{origin}: missing 'sweep.metrics' (the summary metrics to keep)")
    metrics = check_metrics(sw["metrics"], origin)
    backend = check_backend(sw.get("backend", "numpy"), f"{origin}: 'sweep.backend'")

    fixed = _table(sw, "set", origin)
    for p, v in fixed.items():
        fixed[p] = check_value(p, v, f"{origin}: 'sweep.set'")
    base = apply_values(base0, fixed, origin)
    try:
        build_scenario(base, f"{origin}: 'sweep.set'")
    except ValueError as exc:
        raise ValueError(str(exc)) from None

    grid = []
    for p, vals in _table(sw, "grid", origin).items():
        where = f"{origin}: 'sweep.grid.\"{p}\"'"
        check_path(p, where)
        if not isinstance(vals, list):
            raise ValueError(f"{where} must be an array of values")
        if not vals:
            raise ValueError(f"{where} is empty (an axis needs at least one value)")
        checked = tuple(check_value(p, v, where) for v in vals)
        grid.append((p, checked))

    rnd = _table(sw, "random", origin)
    random_n, random_seed, random = 0, None, []
    if rnd:
        where = f"{origin}: 'sweep.random'"
        n, seed = rnd.pop("n", None), rnd.pop("seed", None)
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(f"{where}: 'n' must be an integer >= 1 (the number of samples), got {n!r}")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(f"{where}: 'seed' must be an integer >= 0, got {seed!r}")
        if not rnd:
            raise ValueError(f"{where}: no axis (give e.g. \"beam.EI\" = {{uniform = [1.5, 2.5]}})")
        for p, dist in rnd.items():
            random.append((p, *_check_dist(p, dist, f"{where}.\"{p}\"")))
        random_n, random_seed = n, seed

    cases_raw = sw.get("cases", [])
    if not isinstance(cases_raw, list) or not all(isinstance(c, Mapping) for c in cases_raw):
        raise ValueError(f"{origin}: 'sweep.cases' must be an array of tables ([[sweep.cases]])")
    cases = []
    for i, c in enumerate(cases_raw):
        where = f"{origin}: 'sweep.cases[{i}]'"
        if not c:
            raise ValueError(f"{where} is empty")
        cases.append({p: check_value(p, v, where) for p, v in c.items()})

    reference = None
    if "reference" in sw:
        reference = {p: check_value(p, v, f"{origin}: 'sweep.reference'")
                     for p, v in _table(sw, "reference", origin).items()}
    if any(m.startswith("reference.") for m in metrics) and reference is None:
        raise ValueError(f"{origin}: the reference.* metrics need a [sweep.reference] table")

    families = [("sweep.set", list(fixed)), ("sweep.grid", [p for p, _ in grid]),
                ("sweep.random", [p for p, _, _ in random]),
                ("sweep.cases", sorted({p for c in cases for p in c}))]
    owner: dict[str, str] = {}
    for fam, paths in families:
        for p in paths:
            if p in owner:
                raise ValueError(f"{origin}: {p!r} is given in both '{owner[p]}' and '{fam}'")
            owner[p] = fam
    spec = SweepSpec(origin, scenario, metrics, fixed, tuple(grid), random_n, random_seed, tuple(random),
                     tuple(cases), reference, base, backend)
    if spec.needs_reference:
        build_scenario(spec.reference_dict(), f"{origin}: 'sweep.reference'")
    return spec


def check_backend(backend: Any, where: str = "backend") -> str:
    """``backend`` checked against :data:`BACKENDS` (one-line ``ValueError`` naming ``where``)."""
    if backend not in BACKENDS:
        raise ValueError(f"{where} must be one of {', '.join(map(repr, BACKENDS))}, got {backend!r}")
    return backend


def _table(sw: Mapping[str, Any], name: str, origin: str) -> dict[str, Any]:
    t = sw.get(name, {})
    if not isinstance(t, Mapping):
        raise ValueError(f"{origin}: 'sweep.{name}' must be a table ([sweep.{name}])")
    return dict(t)


def _check_dist(path: str, dist: Any, where: str) -> tuple[str, tuple[Any, ...]]:
    check_path(path, where)
    if not isinstance(dist, Mapping) or len(dist) != 1:
        raise ValueError(f"{where} must be a one-key table, e.g. {{uniform = [lo, hi]}} "
                         f"(distributions: {', '.join(DISTRIBUTIONS)})")
    (name, params), = dist.items()
    if name not in DISTRIBUTIONS:
        raise ValueError(f"{where}: unknown distribution {name!r} (allowed: {', '.join(DISTRIBUTIONS)})")
    if not isinstance(params, list) or not params:
        raise ValueError(f"{where}: {name} needs an array of parameters")
    if name == "choice":
        return name, tuple(check_value(path, v, where) for v in params)
    if len(params) != 2 or any(isinstance(v, bool) or not isinstance(v, int | float) for v in params):
        raise ValueError(f"{where}: {name} needs two numbers, got {params!r}")
    a, b = (float(v) for v in params)
    if name in ("uniform", "integers") and not a < b:
        raise ValueError(f"{where}: {name} needs lo < hi, got {params!r}")
    if name == "loguniform" and not 0 < a < b:
        raise ValueError(f"{where}: loguniform needs 0 < lo < hi, got {params!r}")
    if name == "normal" and not b > 0:
        raise ValueError(f"{where}: normal needs a standard deviation > 0, got {params!r}")
    if name == "integers":
        if a != int(a) or b != int(b):
            raise ValueError(f"{where}: integers needs integer bounds, got {params!r}")
        check_value(path, int(a), where)
        return name, (int(a), int(b))
    check_value(path, a, where)
    return name, (a, b)


def _draw(rng: np.random.Generator, dist: str, params: tuple[Any, ...], n: int) -> list[Any]:
    if dist == "uniform":
        return [float(v) for v in rng.uniform(params[0], params[1], n)]
    if dist == "loguniform":
        return [float(v) for v in np.exp(rng.uniform(np.log(params[0]), np.log(params[1]), n))]
    if dist == "normal":
        return [float(v) for v in rng.normal(params[0], params[1], n)]
    if dist == "integers":
        return [int(v) for v in rng.integers(params[0], params[1], n, endpoint=True)]
    idx = rng.integers(0, len(params), n)
    return [params[i] for i in idx]


def _get(d: Mapping[str, Any], path: str) -> Any:
    return get_value(d, path)


def _fmt(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in values.items()) or "no axis values"
