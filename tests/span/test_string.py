"""The exact damper--string power against an independent finite-difference string."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from sbcore.response import dissipated_power, frequency_response, impedance
from sbcore.span import damper_on_string, small_damper_power

T, M = 27795.0, 1.571
C, Z0 = np.sqrt(T / M), np.sqrt(T * M)


def fd_string(f_hz: float, Z: complex, x_m: float, *, per_wavelength: int = 4000, wavelengths: float = 3.0):
    """A finite-difference taut string on [0, S], fixed at 0, driven y(S) = 1, with a lumped
    impedance Z at s = x.  Returns the damper power per unit |y(S)| and the incident and
    reflected wave amplitudes beyond the damper (from the discrete dispersion relation)."""
    w = 2 * np.pi * f_hz
    lam = C / f_hz
    h = lam / per_wavelength
    nx = int(round(x_m / h))
    h = x_m / nx  # the damper sits on a node
    n = nx + int(round(wavelengths * lam / h))
    # unknowns y_1..y_{n-1}; y_0 = 0, y_n = 1
    main = np.full(n - 1, -2 * T / h + M * w * w * h, dtype=complex)
    main[nx - 1] -= 1j * w * Z
    off = np.full(n - 2, T / h, dtype=complex)
    ab = np.zeros((3, n - 1), dtype=complex)
    ab[0, 1:], ab[1], ab[2, :-1] = off, main, off
    rhs = np.zeros(n - 1, dtype=complex)
    rhs[-1] = -T / h
    y = np.concatenate([[0.0], scipy.linalg.solve_banded((1, 1), ab, rhs), [1.0]])
    kh = np.arccos(1 - (w / C * h) ** 2 / 2) / h  # discrete wavenumber
    s = h * np.arange(n + 1)
    far = slice(nx + 10, n + 1)
    basis = np.stack([np.exp(1j * kh * s[far]), np.exp(-1j * kh * s[far])], axis=1)
    (a_in, a_out), *_ = np.linalg.lstsq(basis, y[far], rcond=None)
    power = 0.5 * Z.real * w * w * abs(y[nx]) ** 2
    return power, abs(a_in), abs(a_out), abs(y[nx])


CASES = [
    (20.0, Z0, 1.3),                 # matched at |Z| = Z0
    (20.0, 150.0 + 120.0j, 1.3),     # resonant-damper size, mass-like
    (12.0, 30.0 - 250.0j, 1.3),      # stiffness-like, |Z| > Z0
    (35.0, 400.0 + 50.0j, 0.9),
    (8.0, 5.0 + 2.0j, 2.2),          # small damper
]


@pytest.mark.parametrize(("f", "Z", "x"), CASES)
def test_power_and_reflection_match_finite_difference_string(f, Z, x):
    p_fd, a_in, a_out, clamp = fd_string(f, complex(Z), x)
    Y = a_in + a_out
    exact = damper_on_string(Y, f, Z, x, tension_N=T, mass_per_length_kg_m=M)
    assert exact.power_W == pytest.approx(p_fd, rel=5e-3)
    assert exact.reflection == pytest.approx(a_out / a_in, rel=5e-3, abs=1e-4)
    assert exact.clamp_amplitude_m == pytest.approx(clamp, rel=5e-3)
    # energy flux through the string equals the damper's dissipation (FD side)
    w = 2 * np.pi * f
    assert 0.5 * Z0 * w * w * (a_in**2 - a_out**2) == pytest.approx(p_fd, rel=5e-3)


def test_the_undisturbed_wave_assumption_fails_for_a_damper_comparable_to_z0():
    """The finite-difference check has teeth: the small-damper formula (pallas-dohl's
    assumption that the damper does not disturb the standing wave) misses by far more."""
    for f, Z, x in ((12.0, 30.0 - 250.0j, 1.3), (35.0, 400.0 + 50.0j, 0.9)):
        p_fd, a_in, a_out, _ = fd_string(f, Z, x)
        approx = small_damper_power(a_in + a_out, f, Z, x, tension_N=T, mass_per_length_kg_m=M)
        assert approx / p_fd > 2.5


def test_energy_flux_identity_for_random_passive_impedances():
    rng = np.random.default_rng(16)
    Z = rng.uniform(0, 3 * Z0, 200) + 1j * rng.uniform(-3 * Z0, 3 * Z0, 200)
    f = rng.uniform(5, 60, 200)
    x = rng.uniform(0.3, 3.0, 200)
    r = damper_on_string(0.01, f, Z, x, tension_N=T, mass_per_length_kg_m=M)
    w = 2 * np.pi * f
    np.testing.assert_allclose(r.power_W, 0.5 * Z0 * w**2 * (r.incident_m**2 - r.reflected_m**2),
                               rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(r.incident_m + r.reflected_m, 0.01, rtol=1e-12)
    assert np.all(r.reflected_m <= r.incident_m + 1e-15)


def test_small_damper_limit_is_approached_linearly():
    f, x, Y = 20.0, 1.3, 0.005
    errors = []
    for eps in (1e-2, 5e-3, 2.5e-3):
        Z = eps * Z0 * (1 + 0.7j)
        exact = damper_on_string(Y, f, Z, x, tension_N=T, mass_per_length_kg_m=M).power_W
        approx = small_damper_power(Y, f, Z, x, tension_N=T, mass_per_length_kg_m=M)
        errors.append(abs(exact / approx - 1))
    assert errors[0] < 0.03
    assert errors[0] / errors[1] == pytest.approx(2, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(2, rel=0.05)


def test_a_damper_at_a_node_does_nothing_and_z0_at_an_antinode_absorbs_everything():
    f = 20.0
    k = 2 * np.pi * f / C
    node, antinode = np.pi / k, np.pi / (2 * k)
    at_node = damper_on_string(0.01, f, Z0, node, tension_N=T, mass_per_length_kg_m=M)
    assert at_node.power_W == pytest.approx(0, abs=1e-20)
    assert at_node.reflection == pytest.approx(1, abs=1e-12)
    assert at_node.end_amplitude_m == pytest.approx(0.01, rel=1e-12)
    at_antinode = damper_on_string(0.01, f, Z0, antinode, tension_N=T, mass_per_length_kg_m=M)
    assert at_antinode.reflection == pytest.approx(0, abs=1e-12)
    # all of the incident flux goes into the damper: Y = A_inc
    w = 2 * np.pi * f
    assert at_antinode.power_W == pytest.approx(0.5 * Z0 * w * w * 0.01**2, rel=1e-12)
    # and the finite-difference string agrees
    p_fd, a_in, a_out, _ = fd_string(f, complex(Z0), antinode)
    assert a_out / a_in < 2e-3
    p_fd_node, a_in, a_out, _ = fd_string(f, complex(Z0), node)
    assert p_fd_node / (0.5 * Z0 * w * w * (a_in + a_out) ** 2) < 1e-6
    assert a_out / a_in == pytest.approx(1, abs=1e-5)


def test_model_impedance_is_force_over_velocity_and_passive(sample_damper):
    """Z = F/v (N s/m), not F/u; its real part is the dissipating part and is >= 0 --
    so that 1/2 Re(Z) |v|^2 is the power the exciter puts in (pallas-dohl used Re(F/u))."""
    f = np.linspace(5, 60, 221)
    r = frequency_response(sample_damper, f)
    Z = impedance(r)
    assert np.all(Z.real > 0)
    w = 2 * np.pi * f
    v = 0.01
    np.testing.assert_allclose(0.5 * Z.real * v**2, dissipated_power(r, w * v), rtol=1e-10)
    z_disp = Z * 1j * w  # F/u
    assert np.mean(z_disp.real < 0) > 0.3  # the wrong part is negative over much of the band


def test_sweep_positions_refuses_a_sweep_too_long_or_not_finite_before_allocating() -> None:
    import pytest

    from sbcore.errors import InputError
    from sbcore.span.solve import MAX_SWEEP_POSITIONS, sweep_positions

    assert len(sweep_positions(0.5, 3.0, 0.05)) == 51
    with pytest.raises(InputError, match=f"more than {MAX_SWEEP_POSITIONS}"):
        sweep_positions(0.5, 3.0, 1e-9)  # what a GUI user could type: 2.5e9 distances
    with pytest.raises(InputError, match="finite"):
        sweep_positions(0.5, float("inf"), 0.1)
