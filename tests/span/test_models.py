"""Wind input and self-damping functions against their sources and their own derivations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from sbcore.span import (
    cigre_fnc,
    diana_falco_fnc,
    foti_martinelli_power,
    lilien_k,
    power_law_power,
    turbulence_factor,
    wind_power_per_m,
)
from sbcore.span.self_damping import NOISEUX_EXPONENTS
from sbcore.span.wind import CIGRE_Y_MAX

# EPRI Transmission Line Reference Book, Wind-Induced Conductor Motion (2009), table of
# reduced wind power fnc(Y/D) [W/(m Hz^3 m^4)] measured by Diana & Falco (1971), as
# transcribed in rte-france/pallas-dohl's wind_power_data.yaml.
EPRI_DIANA_FALCO_Y = [0.03, 0.06, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80]
EPRI_DIANA_FALCO_FNC = [0.23, 0.70, 1.80, 5.00, 9.00, 14.00, 18.00, 20.00, 21.00, 20.00]


def test_diana_falco_polynomial_reproduces_the_epri_table():
    fit = diana_falco_fnc(np.array(EPRI_DIANA_FALCO_Y))
    rel = fit / np.array(EPRI_DIANA_FALCO_FNC) - 1
    assert np.max(np.abs(rel)) < 0.12  # the polynomial's own fit quality
    assert np.sqrt(np.mean(rel**2)) < 0.07
    # zero outside the fit's validity, and ~3.13 y for small y
    assert diana_falco_fnc(0.9) == 0.0
    assert diana_falco_fnc(1e-4) == pytest.approx(3.12858e-4, rel=1e-2)


def test_cigre_polynomial_its_zero_and_clipping():
    assert cigre_fnc(0.0) == pytest.approx(0.2256)
    assert cigre_fnc(0.5) == pytest.approx(-99.73 * 0.125 + 101.62 * 0.25 + 0.1627 * 0.5 + 0.2256)
    assert CIGRE_Y_MAX == pytest.approx(1.0227, abs=5e-4)
    assert abs(cigre_fnc(CIGRE_Y_MAX)) < 1e-9
    assert cigre_fnc(1.1) == 0.0  # negative polynomial clipped: the wind never removes energy
    assert np.all(cigre_fnc(np.linspace(0, CIGRE_Y_MAX, 200)) >= -1e-12)


def test_wind_power_scaling_and_turbulence():
    D = 0.03105
    p = wind_power_per_m(0.3 * D, 20.0, D)
    assert p == pytest.approx(20.0**3 * D**4 * cigre_fnc(0.3))
    assert wind_power_per_m(0.3 * D, 40.0, D) == pytest.approx(8 * p)
    assert turbulence_factor(0.09) == pytest.approx(1 / np.sqrt(2))
    assert wind_power_per_m(0.3 * D, 20.0, D, turbulence_intensity=0.09) == pytest.approx(p / np.sqrt(2))


ASTER = {"mass_per_length_kg_m": 1.571, "tension_N": 27795.0, "rts_N": 185300.0,
         "bending_stiffness_max_Nm2": 2155.0, "alpha_per_m": 0.140652}


def _fm_parts(Y, f):
    m, T, EI = ASTER["mass_per_length_kg_m"], ASTER["tension_N"], ASTER["bending_stiffness_max_Nm2"]
    chi0 = ASTER["alpha_per_m"] * T / ASTER["rts_N"]
    p_ms = 128 * np.pi**5 * m**3 * EI * Y**3 * f**7 / (chi0 * T**3)
    p_gs = 4 * np.pi**3 * m**2 * EI * Y**2 * f**5 / T**2
    lam = np.sqrt(T / m) / f
    chi_max = 4 * np.pi**2 * Y / lam**2  # curvature at the antinode
    return p_ms, p_gs, chi0 / chi_max


@pytest.mark.parametrize(("Y", "f"), [(1e-4, 10.0), (2e-3, 20.0), (5e-3, 30.0), (0.02, 40.0), (1e-3, 50.0)])
def test_foti_martinelli_weights_equal_the_integrals_over_the_wave(Y, f):
    """G1 = 1/2 int_0^asin r sin^3, G2 = 4 int_asin r^pi/2 sin^2: micro-slip where the
    curvature chi_max |sin| is below chi0, gross slip where it is above (quadrature)."""
    p_ms, p_gs, r = _fm_parts(Y, f)
    phi = np.arcsin(min(r, 1.0))
    g1 = 0.5 * quad(lambda t: np.sin(t) ** 3, 0, phi)[0]
    g2 = 4 * quad(lambda t: np.sin(t) ** 2, phi, np.pi / 2)[0]
    assert foti_martinelli_power(Y, f, **ASTER) == pytest.approx(g1 * p_ms + g2 * p_gs, rel=1e-10)


def test_foti_martinelli_limits():
    f = 20.0
    # tiny amplitude: curvature below chi0 everywhere -> pure micro-slip, P_ms / 3
    p_ms, p_gs, r = _fm_parts(1e-5, f)
    assert r > 1
    assert foti_martinelli_power(1e-5, f, **ASTER) == pytest.approx(p_ms / 3, rel=1e-12)
    # huge amplitude: gross slip almost everywhere -> pi P_gs
    p_ms, p_gs, r = _fm_parts(10.0, f)
    assert foti_martinelli_power(10.0, f, **ASTER) == pytest.approx(np.pi * p_gs, rel=1e-3)
    # continuous and increasing through the micro/gross boundary
    Y = np.geomspace(1e-5, 0.05, 2000)
    p = foti_martinelli_power(Y, f, **ASTER)
    assert np.all(np.diff(p) > 0)
    assert np.max(np.abs(np.diff(np.log(p)))) < 0.02


def test_power_law_and_lilien_constant():
    # Noiseux (1991) exponents as tabulated in CIGRE TB 273 / EPRI (2009)
    assert NOISEUX_EXPONENTS == (2.44, 5.63, 2.76)
    k = lilien_k(0.03105, 1.571, 185300.0)
    assert k == pytest.approx(31.05 / np.sqrt(1.571 * 185.3))
    l, m, n = NOISEUX_EXPONENTS  # noqa: E741 -- the literature's names
    p = power_law_power(0.01, 20.0, tension_N=27795.0, k=k, l=l, m=m, n=n)
    assert p == pytest.approx(k * 0.01**l * 20.0**m / 27.795**n)
