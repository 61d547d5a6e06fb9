import math

import pytest

from flexmodal import PAPER_BEAM, BeamParams


def test_paper_preset_values():
    assert (PAPER_BEAM.rho, PAPER_BEAM.L, PAPER_BEAM.EI, PAPER_BEAM.I_h, PAPER_BEAM.m) == (
        0.2, 1.0, 2.0, 0.5, 0.6)


@pytest.mark.parametrize("field", ["rho", "L", "EI", "I_h"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "1", None, True])
def test_positive_fields_reject_bad_values(field, bad):
    with pytest.raises(ValueError, match=rf"^{field} must be a finite number > 0"):
        BeamParams(**{field: bad})


@pytest.mark.parametrize("bad", [-0.1, math.nan, -math.inf])
def test_tip_mass_rejects_negative_and_nonfinite(bad):
    with pytest.raises(ValueError, match=r"^m must be a finite number >= 0"):
        BeamParams(m=bad)


def test_zero_tip_mass_allowed_and_frozen():
    p = BeamParams(m=0)
    assert p.m == 0.0 and isinstance(p.m, float)
    with pytest.raises(AttributeError):
        p.m = 1.0  # type: ignore[misc]
