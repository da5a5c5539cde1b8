"""Clamp bending: wavenumbers, shape, strain, Y_b and Poffenberger--Swart."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.span import (
    YB_DISTANCE_M,
    bending_amplitude_pkpk,
    clamp_shape,
    clamp_strain,
    poffenberger_swart_strain,
    poffenberger_swart_stress,
    wavenumbers,
)

T, M, EI, d = 27795.0, 1.571, 28.28, 0.00345
KW = {"tension_N": T, "mass_per_length_kg_m": M, "bending_stiffness_Nm2": EI}


def test_wavenumbers_solve_the_tensioned_beam_dispersion_relation():
    f = np.array([5.0, 20.0, 60.0, 200.0])
    b, a = wavenumbers(f, **KW)
    w = 2 * np.pi * f
    np.testing.assert_allclose(EI * b**4 + T * b**2, M * w**2, rtol=1e-12)
    np.testing.assert_allclose(EI * a**4 - T * a**2, M * w**2, rtol=1e-10)
    # string limit: the propagating wave has the string's wavelength c/f (pallas-dohl's is
    # 25-27 % short)
    b0, _ = wavenumbers(f, tension_N=T, mass_per_length_kg_m=M, bending_stiffness_Nm2=1e-6)
    np.testing.assert_allclose(2 * np.pi / b0, np.sqrt(T / M) / f, rtol=1e-8)


def test_clamp_shape_is_clamped_and_has_the_stated_curvature():
    Y, f = 0.004, 25.0
    h = 1e-5
    y = lambda x: clamp_shape(x, Y, f, **KW)  # noqa: E731
    assert y(0.0) == pytest.approx(0, abs=1e-15)
    assert (y(h) - y(0)) / h == pytest.approx(0, abs=2e-4 * Y / h * h)  # zero slope
    curvature = (y(2 * h) - 2 * y(h) + y(0)) / h**2
    strain = clamp_strain(Y, f, outer_wire_diameter_m=d, **KW)
    assert strain == pytest.approx(0.5 * d * curvature, rel=2e-3)
    # far from the clamp the envelope is the antinode amplitude Y
    x = np.linspace(5, 20, 4001)
    assert np.max(np.abs(y(x))) == pytest.approx(Y, rel=1e-4)


def test_strain_approaches_pi_d_f_y_sqrt_m_over_ei():
    Y = 0.003
    for f, tol in ((5.0, 1e-4), (50.0, 1e-2)):
        closed = np.pi * d * f * Y * np.sqrt(M / EI)
        assert clamp_strain(Y, f, outer_wire_diameter_m=d, **KW) == pytest.approx(closed, rel=tol)


def test_poffenberger_swart_from_the_clamp_shape_converges_at_low_frequency():
    """PS assumes y(x) = y''(0)/p^2 (e^{-px} - 1 + px): the clamp shape tends to it when
    b x_b -> 0, so the strain PS gives from the shape's Y_b (peak-to-peak) tends to the
    shape's own strain -- and would be off by 2x with a zero-to-peak Y_b."""
    Y = 0.003
    errors = []
    for f in (0.5, 1.0, 2.0):
        yb = bending_amplitude_pkpk(Y, f, **KW)
        ps = poffenberger_swart_strain(yb, tension_N=T, bending_stiffness_Nm2=EI, outer_wire_diameter_m=d)
        exact = clamp_strain(Y, f, outer_wire_diameter_m=d, **KW)
        errors.append(abs(ps / exact - 1))
    assert errors[0] < 0.01
    assert errors[0] < errors[1] < errors[2]
    assert errors[1] / errors[0] == pytest.approx(4, rel=0.05)  # second order in f
    # at aeolian frequencies PS is an engineering estimate: within 20 % at 10 Hz
    f = 10.0
    yb = bending_amplitude_pkpk(Y, f, **KW)
    ps = poffenberger_swart_strain(yb, tension_N=T, bending_stiffness_Nm2=EI, outer_wire_diameter_m=d)
    assert ps / clamp_strain(Y, f, outer_wire_diameter_m=d, **KW) == pytest.approx(1, abs=0.2)


def test_poffenberger_swart_closed_form():
    p = np.sqrt(T / EI)
    px = p * YB_DISTANCE_M
    K = 6.8e10 * d * p**2 / (4 * (np.exp(-px) - 1 + px))
    assert poffenberger_swart_stress(1e-3, tension_N=T, bending_stiffness_Nm2=EI, outer_wire_diameter_m=d,
                                     wire_modulus_Pa=6.8e10) == pytest.approx(K * 1e-3, rel=1e-12)
