"""The pointwise laws: the clamped-root limit, the channel identity, and the figures made from results."""

import numpy as np
import pytest

from flexmodal.figures import FIGURES, make_figures
from flexmodal.laws.barrier import barrier_log, barrier_ratio, channel
from flexmodal.scenario import paper_scenario
from flexmodal.simulate import simulate


def test_clamped_root_limits():
    """B3(0) = 0 with w(0) = 0: Lam -> ln 2, e^2/(B^2-e^2) -> 0 (w ~ x^2, B3 ~ x): the channel is -d_hat."""
    assert barrier_log(np.array([0.0]), np.array([0.0]))[0] == pytest.approx(np.log(2))
    assert barrier_ratio(np.array([0.0]), np.array([0.0]))[0] == 0.0
    zero = np.array([0.0])
    assert channel(zero, zero, np.array([0.3]), 0.2, 1.7, 1.7, zero)[0] == -0.3
    # the limit is the continuous extension along the clamped beam: e = c x^2, B = 0.02 x
    x = np.array([1e-3, 1e-5, 1e-7])
    vals = channel(3 * x**2, 2 * x**2, 0.3, 0.2, 1.7, 1.7, 0.02 * x)
    assert np.all(np.diff(np.abs(vals + 0.3)) < 0) and abs(vals[-1] + 0.3) < 1e-6


def test_channel_scalar_and_array_paths_agree_and_match_the_formula():
    rng = np.random.default_rng(0)
    for _ in range(20):
        B = rng.uniform(0.01, 1)
        e, ed, dh = rng.uniform(-0.99, 0.99) * B, rng.normal(), rng.normal()
        J, ma, mb = rng.uniform(0.1, 2, size=3)
        S = e + ed
        lam = np.log(2 * B**2 / (B**2 - e**2))
        ref = -dh - J * ed - e - ma * S - mb * S * lam - (e + S / 2 * e**2 / (B**2 - e**2)
                                                          + J * S * e * ed / (B**2 - e**2)) / lam
        assert channel(e, ed, dh, J, ma, mb, B) == pytest.approx(ref, rel=1e-12)
        vec = channel(np.array([e]), np.array([ed]), dh, J, ma, mb, np.array([B]))[0]
        assert vec == pytest.approx(ref, rel=1e-12)


def test_figures_2_to_11_from_a_saved_result(tmp_path):
    r = simulate(paper_scenario(t_final=1.0))
    path = r.save(tmp_path / "r.npz")
    out = make_figures(path, tmp_path / "figs")
    assert [p.stem for p in out] == list(FIGURES.values())
    for p in out:
        assert p.stat().st_size > 10_000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_surface_figures_do_not_warn_on_matplotlibs_padding(tmp_path, monkeypatch):
    """matplotlib pads the surface's shorter edge faces with ``np.empty`` memory (masked, never drawn)
    and projects it: leftover bits there overflowed now and then (a warning that failed the strict
    docs build).  Here every float ``np.empty`` is filled with 1.6e308, so the padding overflows every
    time: the figures are written without any warning.  (The paper's 20 s run: its thinned time grid
    leaves shorter edge faces; the 1 s run's does not.)"""
    import warnings

    r = simulate(paper_scenario())
    real = np.empty

    def huge(shape, dtype=float, order="C", **kw):
        a = real(shape, dtype=dtype, order=order, **kw)
        if a.dtype.kind == "f":
            a.fill(1.6e308)
        return a

    monkeypatch.setattr(np, "empty", huge)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = make_figures(r, tmp_path / "figs")
    assert len(out) == len(FIGURES)
