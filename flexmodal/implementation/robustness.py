"""The robustness study: each controller against sensor noise, sampling period and model mismatch.

For every registered controller (the paper's first) and every case, one simulation of the paper's
scenario on a shortened horizon (each controller with its own default gains), reduced to

* ``tip_rms``: RMS of the tip deflection w(L, t) over the second half of the run (m),
* ``theta_rms``: RMS of theta - theta_d over the second half (rad),
* ``effort_u0``, ``effort_uL``: RMS of the hub torque (N m) and tip force (N) over the run,
* ``effort_u``: RMS of u(x, t) over the field nodes and time (N/m; ``None`` for a controller
  without a distributed input),
* ``barrier``: whether a bound was reached (the run stops there; the metrics are over what ran),
* ``diverged``: whether the run stopped on a non-finite signal, or its tip deflection exceeded the
  beam's length L (a linear beam model is meaningless there; the run is kept to its end),
* ``t_diverged``: when it diverged (s; the first |w(L)| > L, or where the run stopped), else None,
* ``t_reached``: how far the run got (s).

RMS values are computed over the finite samples and scaled by their largest magnitude first, so a
diverging run's huge (finite) values give a huge RMS, never an overflow.

Axes (each varied alone from the baseline):

* **noise**: a level nu scaling the base std ``BASE_NOISE`` on every raw sensor the controller has,
  sampled at Ts = 1 ms with backward-difference velocities, several seeds;
* **Ts**: the sampling period, no noise;
* **mismatch**: the controller's EI over the plant's, continuous loop (Ts = 0).
"""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..scenario import paper_scenario
from .sensing import SensorSettings

__all__ = ["BASE_NOISE", "controllers", "study_cases", "metrics", "rms", "run_case", "run_study",
           "write_study", "table", "pivot", "tables", "figures"]

#: Std of each signal's noise at level nu = 1 (SI): a good encoder, a good tip sensor, curvature
#: sensing of a few micro-strain on a thin beam.  The deflection along the beam gets far less
#: (1e-8 m): B3(x) vanishes at the clamped root (9e-6 m at the first node), and a *measured*
#: |w| >= B3 makes the barrier law singular (the run stops at once; docs/implementation.md).
BASE_NOISE = {"theta": 1e-5, "w": 1e-8, "w_tip": 1e-5, "w_xx": 1e-4, "w_xxx": 1e-3, "w_xxxx": 1e-2}

_FULL = {"t_final": 4.0, "noise": (0.0, 0.1, 1.0, 10.0), "seeds": (1, 2, 3),
         "Ts": (1e-4, 3e-4, 1e-3, 3e-3, 1e-2), "EI_ratio": (0.8, 0.95, 1.0, 1.01, 1.05)}
_QUICK = {"t_final": 1.0, "noise": (0.0, 1.0, 10.0), "seeds": (1, 2),
          "Ts": (1e-3, 1e-2), "EI_ratio": (0.9, 1.0, 1.01)}


def controllers(only=None) -> tuple[str, ...]:
    """The controllers the study compares: every registered one, the paper's first.

    Parameters
    ----------
    only : sequence of str, optional
        A subset (in this order); ValueError naming the unknown ones and the registered names.
    """
    from ..controllers import list_controllers

    names = list_controllers()
    if only is not None:
        if not only:
            raise ValueError(f"--controllers needs at least one name (registered: {', '.join(names)})")
        bad = [n for n in only if n not in names]
        if bad:
            raise ValueError(f"--controllers: unknown controller(s) {', '.join(bad)} "
                             f"(registered: {', '.join(names)})")
        return tuple(only)
    return tuple(["paper"] + [n for n in names if n != "paper"])


def study_cases(quick: bool = False) -> list[dict]:
    """Every case: axis, value, seed and the scenario changes."""
    c = _QUICK if quick else _FULL
    cases = []
    for nu in c["noise"]:
        for seed in (c["seeds"] if nu > 0 else (0,)):
            cases.append({"axis": "noise", "value": nu, "seed": seed,
                          "sensors": {"sample_period": 1e-3,
                                      "noise_std": {k: v * nu for k, v in BASE_NOISE.items()} if nu else {},
                                      "seed": seed}})
    for Ts in c["Ts"]:
        cases.append({"axis": "Ts", "value": Ts, "seed": 0, "sensors": {"sample_period": Ts}})
    for ratio in c["EI_ratio"]:
        cases.append({"axis": "mismatch", "value": ratio, "seed": 0, "sensors": {},
                      "model": {"EI": ratio * paper_scenario().beam.EI}})
    return cases


def _scenario(controller: str, case: dict, t_final: float):
    sc = paper_scenario(t_final=t_final)
    if controller != "paper":  # the paper's scenario closed by another controller, its default gains
        from ..controllers import get_controller

        sc = replace(sc, controller=controller, gains=get_controller(controller).Gains())
    changes = {}
    if case["sensors"]:
        from ..controllers import get_controller
        from .sampled_loop import noise_names

        sens = SensorSettings(**{k: v for k, v in case["sensors"].items() if k != "noise_std"})
        allowed = noise_names(get_controller(sc.controller), sens)  # the sensors this controller has
        noise = {k: v for k, v in case["sensors"].get("noise_std", {}).items() if k in allowed}
        changes["sensors"] = replace(sens, noise_std=noise)
    if case.get("model"):
        changes["controller_model"] = tuple(sorted(case["model"].items()))
    return replace(sc, **changes)


def metrics(result) -> dict:
    """The case's numbers from a result (each defined, with its unit, in the module docstring).

    Parameters
    ----------
    result : SimulationResult
        One run; needs the signals ``theta`` (rad), ``w_tip`` (m), ``u0`` (N m), ``uL`` (N) and
        ``u`` (N/m), and ``meta["scenario"]["theta_d"]`` (rad, 0 if absent).

    Returns
    -------
    dict
        ``status``, ``barrier``, ``t_reached`` (s), ``tip_rms`` (m), ``theta_rms`` (rad),
        ``effort_u0`` (N m), ``effort_uL`` (N), ``effort_u`` (N/m).
    """
    s, t = result.signals, result.t
    late = t >= t[-1] / 2
    theta_d = result.meta.get("scenario", {}).get("theta_d", 0.0)
    L = result.meta.get("scenario", {}).get("beam", {}).get("L", 1.0)
    w_tip = np.asarray(s["w_tip"], dtype=float)
    far = ~np.isfinite(w_tip) | (np.abs(np.nan_to_num(w_tip, nan=np.inf)) > L)
    diverged = result.status in ("non_finite", "diverged") or bool(far.any())
    return {
        "status": result.status, "barrier": result.status == "barrier_violated",
        "diverged": diverged,
        "t_diverged": (float(t[np.argmax(far)]) if far.any() else float(t[-1])) if diverged else None,
        "t_reached": float(t[-1]),
        "tip_rms": rms(w_tip[late]),
        "theta_rms": rms(np.asarray(s["theta"])[late] - theta_d),
        "effort_u0": rms(s["u0"]) if "u0" in s else None,
        "effort_uL": rms(s["uL"]) if "uL" in s else None,
        "effort_u": rms(s["u"]) if "u" in s else None,
    }


def rms(values) -> float:
    """Root mean square of the finite entries, scaled first (no overflow for huge finite values).

    Parameters
    ----------
    values : array_like
        Any shape; non-finite entries are left out.

    Returns
    -------
    float
        The RMS in the unit of ``values`` (0.0 for no finite entry).
    """
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return 0.0
    scale = float(np.abs(v).max())
    if scale == 0.0:
        return 0.0
    return scale * float(np.sqrt(np.mean((v / scale) ** 2)))


def run_case(controller: str, case: dict, t_final: float) -> dict:
    """One simulation, reduced to :func:`metrics`, with the case description."""
    from ..simulate import simulate

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # a diverging run is a result
        res = simulate(_scenario(controller, case, t_final))
    return {"controller": controller, "axis": case["axis"], "value": case["value"], "seed": case["seed"],
            **metrics(res), "wall_time_s": float(res.meta.get("wall_time_s", np.nan))}


def run_study(quick: bool = False, quiet: bool = True, progress=None, only=None) -> dict:
    """All controllers (or ``only`` these) x all cases."""
    c = _QUICK if quick else _FULL
    rows = []
    cases = study_cases(quick)
    ctrls = controllers(only)
    for name in ctrls:
        for i, case in enumerate(cases):
            rows.append(run_case(name, case, c["t_final"]))
            if progress is not None:
                progress(f"{name}: {i + 1}/{len(cases)} {case['axis']} = {case['value']:g}")
    return {"quick": quick, "t_final": c["t_final"], "controllers": list(ctrls), "base_noise": BASE_NOISE,
            "grid": {k: list(v) if isinstance(v, tuple) else v for k, v in c.items()},
            "units": {"tip_rms": "m", "theta_rms": "rad", "effort_u0": "N m", "effort_uL": "N",
                      "effort_u": "N/m", "t_reached": "s", "value": "noise: level nu; Ts: s; "
                      "mismatch: EI_model / EI"},
            "rows": rows}


def _aggregate(rows: list[dict]) -> list[dict]:
    """Mean over seeds per (controller, axis, value); ``barrier``, ``diverged``: the fraction of seeds
    that hit one / diverged; the metrics are means over the seeds that did not diverge (None if all
    did), ``t_diverged`` the mean over those that did."""
    out = []
    keys = sorted({(r["controller"], r["axis"], r["value"]) for r in rows},
                  key=lambda k: (k[0], ("noise", "Ts", "mismatch").index(k[1]), k[2]))
    for key in keys:
        rs = [r for r in rows if (r["controller"], r["axis"], r["value"]) == key]
        agg = {"controller": key[0], "axis": key[1], "value": key[2], "n_seeds": len(rs),
               "barrier": float(np.mean([r["barrier"] for r in rs])),
               "diverged": float(np.mean([r.get("diverged", False) for r in rs]))}
        agg["t_reached"] = float(np.mean([r["t_reached"] for r in rs]))
        kept = [r for r in rs if not r.get("diverged", False)]
        for m in ("tip_rms", "theta_rms", "effort_u0", "effort_uL", "effort_u"):
            vals = [r[m] for r in kept if r.get(m) is not None]
            agg[m] = float(np.mean(vals)) if vals else None
        t_div = [r["t_diverged"] for r in rs if r.get("diverged", False)]
        agg["t_diverged"] = float(np.mean(t_div)) if t_div else None
        out.append(agg)
    return out


def _g(v) -> str:
    return "-" if v is None else f"{v:.3g}"


def _cell(a: dict, metric: str) -> str:
    """The seed mean of ``metric``, marked " B" (a barrier was reached) and " D" (diverged), with the
    fraction of seeds when not all; a case where every seed diverged: "D at T s"."""
    if a["diverged"] == 1:
        return f"D at {a['t_diverged']:.3g} s"
    out = _g(a[metric])
    for key, mark in (("barrier", "B"), ("diverged", "D")):
        f = a[key]
        if f > 0:
            out += f" {mark}" if f == 1 else f" {mark} {f:.0%}"
    return out


def table(study: dict) -> str:
    """A markdown table of the seed-averaged metrics (one row per controller, axis and value)."""
    lines = ["| controller | axis | value | seeds | barrier hit | diverged | t reached (s) | tip RMS (m) "
             "| theta RMS (rad) | RMS u0 (N m) | RMS uL (N) | RMS u (N/m) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for a in _aggregate(study["rows"]):
        lines.append(f"| {a['controller']} | {a['axis']} | {a['value']:g} | {a['n_seeds']} | "
                     f"{a['barrier']:.0%} | {a['diverged']:.0%} | {a['t_reached']:.3g} | "
                     f"{_g(a['tip_rms'])} | {_g(a['theta_rms'])} | "
                     f"{_g(a['effort_u0'])} | {_g(a['effort_uL'])} | {_g(a['effort_u'])} |")
    return "\n".join(lines)


def pivot(study: dict, metric: str = "tip_rms") -> str:
    """A markdown table: one row per (axis, value), one column per controller, the seed mean of
    ``metric``, marked B (a barrier was reached) and D (diverged) with the fraction of seeds."""
    agg = _aggregate(study["rows"])
    names = list(study["controllers"])
    keys = []
    for a in agg:
        if (a["axis"], a["value"]) not in keys:
            keys.append((a["axis"], a["value"]))
    keys.sort(key=lambda k: (("noise", "Ts", "mismatch").index(k[0]), k[1]))
    by = {(a["controller"], a["axis"], a["value"]): a for a in agg}
    lines = ["| axis | value | " + " | ".join(names) + " |", "| --- | --- |" + " --- |" * len(names)]
    for axis, value in keys:
        cells = []
        for n in names:
            a = by.get((n, axis, value))
            cells.append("" if a is None else _cell(a, metric))
        lines.append(f"| {axis} | {value:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def tables(study: dict) -> str:
    """The study's tables as ``docs/implementation.md`` prints them (``robustness_tables.md``)."""
    t = study["t_final"]
    return "\n".join([
        f"### Tip RMS (m) over the second half of a {t:g} s run, mean over seeds",
        "",
        "B: a barrier was reached (the run stopped there; the RMS is over what ran); D: the run diverged "
        "(a non-finite signal, or |w(L)| > L; \"D at T s\": every seed did, on average at T). A percentage: "
        "the fraction of seeds; the numbers are means over the seeds that did not diverge.",
        "",
        pivot(study, "tip_rms"),
        "",
        "### RMS hub torque u0 (N m)",
        "",
        pivot(study, "effort_u0"),
        "",
        "### RMS tip force uL (N)",
        "",
        pivot(study, "effort_uL"),
        "",
        "### Every metric",
        "",
        table(study),
    ])


def write_study(study: dict, out: Path) -> list[Path]:
    """robustness.json, robustness.csv (one row per run), robustness_tables.md and the figures, in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "robustness.json", out / "robustness.csv", out / "robustness_tables.md"]
    paths[0].write_text(json.dumps(study, indent=2) + "\n")
    with paths[1].open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(study["rows"][0]))
        w.writeheader()
        w.writerows(study["rows"])
    paths[2].write_text(tables(study) + "\n")
    paths += figures(study, out)
    return paths


_AXES = (("noise", "noise level nu (x base std)", "symlog"), ("Ts", "sampling period Ts (s)", "log"),
         ("mismatch", "controller EI / plant EI", "linear"))


def _panel(ax, agg: list[dict], names, axis: str, metric: str) -> None:
    """One axis of the study on one panel: the seed means of ``metric`` per controller; a barrier hit as
    a red x at its value, a diverged case as a black triangle at the top of the panel."""
    top = [a[metric] for a in agg if a["axis"] == axis and a[metric] is not None and not a["diverged"]
           and a[metric] > 0]
    y_top = max(top) * 3 if top else 1.0
    for name in names:
        pts = [a for a in agg if a["controller"] == name and a["axis"] == axis]
        ok = [a for a in pts if not a["diverged"] and a[metric] is not None]
        if not ok and not any(a["diverged"] for a in pts):
            continue  # the controller has no such input
        line, = ax.plot([a["value"] for a in ok], [a[metric] for a in ok], "o-", label=name)
        hit = [(a["value"], a[metric]) for a in ok if a["barrier"] > 0]
        if hit:
            ax.plot(*zip(*hit, strict=True), "x", color="red", ms=10)
        div = [a["value"] for a in pts if a["diverged"]]
        if div:
            ax.plot(div, [y_top] * len(div), "^", color=line.get_color(), mec="black", ms=9)


def figures(study: dict, out: Path) -> list[Path]:
    """fig_robustness_tip.png, fig_robustness_effort.png (u0, uL) and fig_robustness_field.png (u(x, t),
    controllers with a distributed input): each metric against each axis, one line per controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    agg = _aggregate(study["rows"])
    names = study["controllers"]
    specs = (("fig_robustness_tip.png", (("tip_rms", "tip RMS, second half (m)"),)),
             ("fig_robustness_effort.png", (("effort_u0", "RMS hub torque u0 (N m)"),
                                            ("effort_uL", "RMS tip force uL (N)"))),
             ("fig_robustness_field.png", (("effort_u", "RMS of u(x, t) (N/m)"),)))
    paths = []
    for fname, metrics_ in specs:
        fig, axs = plt.subplots(len(metrics_), 3, figsize=(13, 3.8 * len(metrics_)), squeeze=False)
        for row, (metric, ylabel) in zip(axs, metrics_, strict=True):
            for ax, (axis, xlabel, scale) in zip(row, _AXES, strict=True):
                _panel(ax, agg, names, axis, metric)
                if scale == "symlog":
                    ax.set_xscale("symlog", linthresh=0.1)
                elif scale == "log":
                    ax.set_xscale("log")
                ax.set_yscale("log")
                ax.set_xlabel(xlabel)
                ax.set_ylabel(ylabel)
                ax.grid(True, which="both", alpha=0.3)
        handles, labels = axs[0, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
        fig.suptitle(f"robustness, paper scenario, {study['t_final']:g} s horizon "
                     "(x: barrier reached; triangle at the top: diverged)")
        fig.tight_layout(rect=(0, 0.06 / len(metrics_), 1, 1))
        p = out / fname
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    return paths
