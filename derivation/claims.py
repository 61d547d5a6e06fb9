"""Result records of the checker: claims about the paper's equations, and errata."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = ["Claim", "Erratum"]


@dataclass(frozen=True)
class Claim:
    """The outcome of one machine check.

    Parameters
    ----------
    id : str
        Short name, e.g. ``"eq14"``, ``"eq36_mu2"``.
    holds : bool
        Computed verdict (never typed in): identity simplified to 0, sign certificate proven,
        or False with a counterexample found by evaluation.
    statement : str
        What was checked, in one sentence.
    assumptions : tuple of str
        Modelling assumptions used (e.g. Assumption 3, classical solution).
    conditions : tuple of str
        Parameter / state conditions under which ``holds`` is asserted.
    detail : str
        How it was decided, and the key formulas (plain text).
    counterexample : dict or None
        Point (symbol name -> value) violating the claim, with the violating value.
    """

    id: str
    holds: bool
    statement: str
    assumptions: tuple[str, ...] = ()
    conditions: tuple[str, ...] = ()
    detail: str = ""
    counterexample: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        d = asdict(self)
        d["assumptions"] = list(self.assumptions)
        d["conditions"] = list(self.conditions)
        return d


@dataclass(frozen=True)
class Erratum:
    """A printed equation that is wrong or incomplete, or a gap in the argument.

    Parameters
    ----------
    equation : str
        Equation number (``"14"``) or place (``"Theorem 2"``, ``"sec. 5"``).
    kind : str
        ``"typo"``, ``"loose"`` (true but not sharp), ``"gap"`` (unstated assumption or
        missing step), or ``"transcription?"`` (possibly an artefact of the text extraction).
    printed : str
        The printed form.
    corrected : str
        The corrected form (or what is missing).
    affects_result : bool
        Whether the printed form breaks a claimed result (checked by the claim ``claim``).
    claim : str
        Id of the claim that decided it.
    note : str
        Counterexample or explanation.
    """

    equation: str
    kind: str
    printed: str
    corrected: str
    affects_result: bool
    claim: str = ""
    note: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)
