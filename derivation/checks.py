"""Run every check once (cached): the plant's claims, then each registered controller's.

Claim groups are discovered, not listed here: :data:`PLANT_GROUPS` are the checker's own
(the plant model), and every controller registered in :mod:`flexmodal.controllers` contributes
its ``claim_modules`` (``(group, "module:function")``), in registry order.
"""

from __future__ import annotations

import importlib
import time
from functools import cache

from .claims import Claim

__all__ = ["run_all", "claims_by_id", "timings", "claim_groups", "declared_claim_ids", "PLANT_GROUPS",
           "STANDALONE_GROUPS"]

#: Claim groups about the plant model (independent of any controller).
PLANT_GROUPS: tuple[tuple[str, str], ...] = (("model", "flexmodal.derivation.model_checks:model_claims"),)

#: Claim groups about controllers that have no plug-in of their own yet (owner, group, spec); empty
#: since the boundary controllers are registered (their groups come from their ``claim_modules``).
STANDALONE_GROUPS: tuple[tuple[str, str, str], ...] = ()

_TIMINGS: dict[str, float] = {}


def claim_groups() -> list[tuple[str, str, str]]:
    """``(owner, group, "module:function")`` for the plant and every registered controller."""
    from flexmodal.controllers import get_controller, list_controllers

    out = [("plant", g, f) for g, f in PLANT_GROUPS]
    names = sorted(list_controllers(), key=lambda n: (n != "paper", n))  # the paper's first (report order)
    for name in names:
        out += [(name, g, f) for g, f in get_controller(name).claim_modules]
    claimed = {f for _o, _g, f in out}
    out += [grp for grp in STANDALONE_GROUPS if grp[2] not in claimed]
    return out


def declared_claim_ids() -> tuple[str, ...]:
    """Every claim id the checker can report, without running the controllers' checks: the plant's
    groups (run: about 1 s) and each registered controller's declared ``claims`` (a test holds the
    declarations to the ids their ``claim_modules`` produce).  For checking ``--only`` before the work."""
    from flexmodal.controllers import get_controller, list_controllers

    ids = [c.id for _g, spec in PLANT_GROUPS for c in _load(spec)()]
    for name in list_controllers():
        ids += list(get_controller(name).claims)
    return tuple(dict.fromkeys(ids))


def _load(spec: str):
    mod, _, fn = spec.partition(":")
    return getattr(importlib.import_module(mod), fn)


@cache
def run_all() -> tuple[Claim, ...]:
    """All claims, in report order (model, then the controllers' groups: observer, stability, gaps)."""
    out: list[Claim] = []
    for _owner, name, spec in claim_groups():
        t0 = time.perf_counter()
        out.extend(_load(spec)())
        _TIMINGS[name] = time.perf_counter() - t0
    ids = [c.id for c in out]
    if len(ids) != len(set(ids)):
        raise RuntimeError(f"duplicate claim ids: {ids}")
    return tuple(out)


def claims_by_id() -> dict[str, Claim]:
    """``{id: Claim}`` of :func:`run_all`."""
    return {c.id: c for c in run_all()}


def timings() -> dict[str, float]:
    """Wall time per check group of the last :func:`run_all` (seconds)."""
    return dict(_TIMINGS)
