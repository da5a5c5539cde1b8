"""Natural frequencies against closed forms, and the h^4 convergence of Hermite elements."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

from sbcore.response import modes, natural_frequencies

from .models import asymmetric, cantilever

BETA_L = np.array([1.875104068711961, 4.694091132974175, 7.854757438237613])


def cantilever_exact(length=0.1, ei=2.0, rho_a=0.4) -> np.ndarray:
    return BETA_L**2 * np.sqrt(ei / (rho_a * length**4)) / (2 * np.pi)


def test_cantilever_first_three_modes_within_0p1_percent_with_8_elements():
    f = natural_frequencies(cantilever(elements=8))[:3]
    np.testing.assert_allclose(f, cantilever_exact(), rtol=1e-3)


def test_cantilever_frequencies_converge_at_rate_h4():
    exact = cantilever_exact()
    errors = np.array(
        [natural_frequencies(cantilever(elements=n))[1:3] / exact[1:3] - 1 for n in (8, 16, 32)]
    )
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(errors > 0)  # consistent mass, conforming: upper bounds
    np.testing.assert_allclose(rates, 4.0, atol=0.1)


def _tip_mass_equation(bl: float, ratio: float) -> float:
    return (
        1
        + np.cos(bl) * np.cosh(bl)
        + ratio * bl * (np.cos(bl) * np.sinh(bl) - np.sin(bl) * np.cosh(bl))
    )


@pytest.mark.parametrize("ratio", [1.0, 0.3, 4.0])
def test_tip_mass_frequency_equation(ratio):
    length, ei, rho_a = 0.1, 2.0, 0.4
    bl = scipy.optimize.brentq(_tip_mass_equation, 0.3, 1.87, args=(ratio,))
    if ratio == 1.0:
        assert bl == pytest.approx(1.2479, abs=1e-4)
    exact = bl**2 * np.sqrt(ei / (rho_a * length**4)) / (2 * np.pi)
    f = natural_frequencies(cantilever(length, ei, rho_a, 8, tip_mass=ratio * rho_a * length))
    assert f[0] == pytest.approx(exact, rel=1e-4)


def test_sensor_mass_shifts_modes_as_first_order_perturbation_predicts():
    base = asymmetric()
    ms = modes(base.replace_sensor("acc2", mass_kg=0.0))
    dm = 0.004
    heavy = natural_frequencies(base.replace_sensor("acc2", mass_kg=dm))
    row = ms.assembly.sensor_rows["acc2"]
    phi = row @ ms.shapes  # mass-normalised modal deflection at the sensor
    predicted = ms.frequency_hz * (1 - 0.5 * dm * phi**2)
    for k in range(4):
        shift, expected = heavy[k] - ms.frequency_hz[k], predicted[k] - ms.frequency_hz[k]
        assert shift < 0
        # first order: the error is O(dm^2), far below the shift itself
        assert shift == pytest.approx(expected, rel=0.05)


def test_mode_shape_interpolation_follows_hermite_and_rigid_weight():
    d = asymmetric()
    ms = modes(d)
    arm = d.arm("large")
    length = arm.cable.length_m
    on_weight = ms.deflection("large", np.array([length, length + 0.01]))
    # on the weight the deflection is v_n + d theta_n: linear in d
    end = ms.deflection("large", np.array([length]))[0]
    c = ms.assembly.elements[arm.cable.elements - 1]
    theta_n = c.signs[3] * ms.shapes[c.dofs[3]]
    np.testing.assert_allclose(on_weight[1], end + 0.01 * theta_n, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(on_weight[0], end)
    # at the root the relative deflection vanishes
    np.testing.assert_allclose(ms.deflection("large", np.array([0.0]))[0], 0.0, atol=1e-14)
