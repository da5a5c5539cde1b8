"""The additive noise floor: recovered from synthetic readings with a known floor, not
found where there is none, and never manufactured from a smooth misfit of the model."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore import quality
from sbcore.quality import ChannelNoise, floor_noise


def _response(f: np.ndarray, anti_hz: float = 30.0) -> np.ndarray:
    """A reading with a resonance at 10 Hz and an anti-resonance at ``anti_hz`` (m/s^2)."""
    s = 1j * f
    return 5.0 * (anti_hz**2 - f**2 + 0.4j * f) / (10.0**2 - f**2 + 1.0j * f) * (s / s)


def _readings(rng, f, true, rel, phase_rad, floor):
    noisy = true * (1 + rel * rng.standard_normal(f.size)) * np.exp(
        1j * phase_rad * rng.standard_normal(f.size))
    return noisy + floor * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))


def _estimate(model, data):
    z = np.log(model / data)
    levels = np.sqrt(np.abs(model) * np.abs(data))
    return z, levels


@pytest.mark.parametrize("seed", [1, 2])
def test_recovers_a_known_floor(seed):
    rng = np.random.default_rng(seed)
    f = np.linspace(5, 80, 160)
    floors = (0.05, 0.1, 0.2)  # m/s^2 per component, one per recording
    zs, lv = [], []
    for fl in floors:
        true = _response(f)
        z, levels = _estimate(true, _readings(rng, f, true, 0.005, np.deg2rad(0.3), fl))
        zs.append(z)
        lv.append(levels)
    out = floor_noise([f] * 3, zs, lv)
    for n, fl in zip(out, floors, strict=True):
        assert n.floor == pytest.approx(fl, rel=0.2)
        assert n.floor_rel == pytest.approx(fl / np.median(lv[floors.index(fl)]), rel=0.2)
    assert out[0].magnitude_rel == pytest.approx(0.005, rel=0.4)
    assert out[0].phase_rad == pytest.approx(np.deg2rad(0.3), rel=0.4)


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_no_floor_where_there_is_none(seed):
    rng = np.random.default_rng(seed)
    f = np.linspace(5, 80, 160)
    true = _response(f)
    z, levels = _estimate(true, _readings(rng, f, true, 0.01, np.deg2rad(0.5), 0.0))
    (n,) = floor_noise([f], [z], [levels])
    assert n.floor == 0.0
    assert n.magnitude_rel == pytest.approx(0.01, rel=0.2)


def test_a_smooth_misfit_at_the_antiresonance_is_not_a_floor(monkeypatch):
    """The model's anti-resonance 1.5 % off the data's: large, smooth residuals exactly
    where the readings are small.  Without the whiteness rule the likelihood would take
    them for a floor; with it, none is found."""
    rng = np.random.default_rng(6)
    f = np.linspace(5, 80, 160)
    true = _response(f, 30.0)
    model = _response(f, 30.45)
    zs, lv = [], []
    for _ in range(2):
        z, levels = _estimate(model, _readings(rng, f, true, 0.01, np.deg2rad(0.5), 0.0))
        zs.append(z)
        lv.append(levels)
    assert all(n.floor == 0.0 for n in floor_noise([f] * 2, zs, lv))
    # the whiteness rule alone rejects it (the minimum count of floor-dominated steps off)
    monkeypatch.setattr(quality, "FLOOR_MIN_STEPS", 0)
    assert all(n.floor == 0.0 for n in floor_noise([f] * 2, zs, lv))
    # without it, the significance test alone would take the misfit for a floor
    monkeypatch.setattr(quality, "FLOOR_WHITENESS", 1.0)
    assert all(n.floor > 0 for n in floor_noise([f] * 2, zs, lv))


def test_sigmas_closed_form():
    n = ChannelNoise(0.01, 0.02, 10, floor=0.5)
    sm, sp = n.sigmas(np.array([1.0, 50.0]))
    assert sm == pytest.approx(np.sqrt(0.01**2 + np.array([0.5, 0.01]) ** 2))
    assert sp == pytest.approx(np.sqrt(0.02**2 + np.array([0.5, 0.01]) ** 2))
    sm0, _ = ChannelNoise(0.01, 0.02, 10).sigmas(np.ones(3))
    assert sm0 == pytest.approx(np.full(3, 0.01))
