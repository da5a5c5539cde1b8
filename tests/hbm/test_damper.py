"""Damper nonlinearities on the FE model (strand friction, cubic stiffness, friction damping)."""

from __future__ import annotations

import numpy as np
import pytest

import sbcore
from sbcore.hbm import damper as hd
from sbcore.model import Arm, Cable, Clamp, Damper, InverseFrequencyDamping, Sensor, Weight

from ..core.models import asymmetric


def one_arm() -> Damper:
    arm = Arm("large", "right", Cable(0.095, 1.8, 0.42, 8, InverseFrequencyDamping(6.0)),
              Weight(0.8, 0.02, 0.004))
    return Damper("one", Clamp(0.35), (arm,), (Sensor("acc1", "large", 0.0475),
                                              Sensor("acc2", "large", 0.11)))


F_HZ = np.linspace(5.0, 17.0, 49)


@pytest.mark.parametrize("pitching", [None, 40.0])
def test_all_coefficients_zero_equals_linear_engine(pitching):
    d = asymmetric(pitching)
    f = np.linspace(5, 40, 30)
    lin = sbcore.frequency_response(d, f)
    nl = (hd.StrandFriction("large", 0.0, 0.01), hd.StrandFriction("small", 0.3, 1e12),
          hd.CubicStiffness("small", 0.0), hd.CubicStiffness("large", 0.0, node=3, rotation=True),
          hd.FrictionDamping("large", 0.0, node=4, velocity_scale=1e-3))
    for H in (1, 3):
        r = hd.nonlinear_frequency_response(d, f, 2.0, nl, harmonics=H)
        assert r.converged.all()
        for name, a in lin.acceleration.items():
            assert np.allclose(r.acceleration[name], a, rtol=1e-8, atol=0)
        assert np.allclose(r.force, lin.force, rtol=1e-8, atol=0)


def _peak_hz(r, name="acc2"):
    a = np.abs(r.acceleration[name])
    j = int(np.argmax(a))
    # parabola through the peak for sub-step resolution
    y = np.log(a[j - 1:j + 2])
    c = np.polyfit([-1, 0, 1], y, 2)
    return F_HZ[j] - c[1] / (2 * c[0]) * (F_HZ[1] - F_HZ[0]), a[j]


def test_strand_friction_softens_and_damps_with_amplitude():
    d = one_arm()
    sf = hd.StrandFriction("large", 0.5, 0.05)
    f_lin, a_lin = _peak_hz(sbcore.frequency_response(d, F_HZ))
    peaks = []
    for e_mm in (0.01, 0.25, 0.75, 1.5):
        r = hd.nonlinear_frequency_response(d, F_HZ, hd.cam_base_acceleration(F_HZ, e_mm * 1e-3), sf)
        assert r.converged.all() and np.all(r.residual < 1e-9)
        peaks.append(_peak_hz(r))
    fp = np.array([p[0] for p in peaks])
    # tiny amplitude: sliders stick -> the linear damper
    assert fp[0] == pytest.approx(f_lin, rel=1e-3)
    assert np.all(np.diff(fp) < 0)  # the resonance falls as the amplitude rises
    assert fp[-1] < 0.9 * f_lin
    # the peak transmissibility first drops (friction damping), as for the paper's Table 1
    assert peaks[1][1] < a_lin


def test_strand_friction_fully_slipped_limit_is_reduced_stiffness():
    """At large curvature the sliders saturate: the response tends to that of the damper with
    the slipping part of the constant-curvature stiffness removed."""
    d = one_arm()
    sf = hd.StrandFriction("large", 0.4, 1e-4)
    system, asm = hd.damper_system(d, sf)
    w = 2 * np.pi * F_HZ
    q_red = np.array([np.linalg.solve(system.dynamic_stiffness(x), system.force) for x in w])
    acc_red = 1 - w**2 * (q_red @ asm.sensor_rows["acc2"])
    r = hd.nonlinear_frequency_response(d, F_HZ, hd.cam_base_acceleration(F_HZ, 2e-3), sf)
    assert r.converged.all()
    f_red = F_HZ[np.argmax(np.abs(acc_red))]
    f_nl = F_HZ[np.argmax(np.abs(r.acceleration["acc2"]))]
    assert abs(f_nl - f_red) <= 0.5
    assert f_red < sbcore.natural_frequencies(d)[0]


def test_multi_harmonic_strand_friction_close_to_describing_function():
    d = one_arm()
    sf = hd.StrandFriction("large", 0.5, (0.03, 0.06, 0.12))
    acc = hd.cam_base_acceleration(F_HZ, 0.75e-3)
    r1 = hd.nonlinear_frequency_response(d, F_HZ, acc, sf, harmonics=1, samples=256)
    r5 = hd.nonlinear_frequency_response(d, F_HZ, acc, sf, harmonics=5, samples=256)
    assert r1.converged.all() and r5.converged.all()
    a1, a5 = np.abs(r1.acceleration["acc2"]), np.abs(r5.acceleration["acc2"])
    assert np.max(np.abs(a1 - a5)) < 0.03 * a5.max()
    assert np.max(np.abs(a1 - a5)) > 1e-6 * a5.max()  # the higher harmonics do something


def test_cubic_stiffness_hardens():
    d = one_arm()
    cs = hd.CubicStiffness("large", 5e7)
    fp = []
    for e_mm in (0.01, 1.0):
        r = hd.nonlinear_frequency_response(d, F_HZ, hd.cam_base_acceleration(F_HZ, e_mm * 1e-3), cs)
        assert r.converged.all()
        fp.append(_peak_hz(r)[0])
    assert fp[1] > fp[0] * 1.02


def test_non_convergence_is_reported_per_point():
    d = one_arm()
    sf = hd.StrandFriction("large", 0.5, 0.05)
    r = hd.nonlinear_frequency_response(d, F_HZ, hd.cam_base_acceleration(F_HZ, 1.5e-3), sf,
                                        max_iter=1)
    assert not r.converged.all()
    assert np.all(r.residual[~r.converged] > 1e-9)
    assert r.converged.shape == r.residual.shape == F_HZ.shape


def test_measured_base_acceleration_per_point_and_sweep_order():
    d = one_arm()
    sf = hd.StrandFriction("large", 0.5, 0.05)
    acc = hd.cam_base_acceleration(F_HZ, 0.5e-3)
    up = hd.nonlinear_frequency_response(d, F_HZ, acc, sf)
    down = hd.nonlinear_frequency_response(d, F_HZ[::-1], acc[::-1], sf)
    assert np.allclose(down.frequency_hz, F_HZ[::-1])
    # friction (softening without jumps here): both directions give the same curve
    assert np.allclose(down.acceleration["acc2"][::-1], up.acceleration["acc2"], rtol=1e-6)
