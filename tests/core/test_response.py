"""Linear response: limits, energy balance, symmetry, coupling, and agreement of methods."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore.fe import assemble
from sbcore.model import (
    Arm,
    Cable,
    Clamp,
    Damper,
    InverseFrequencyDamping,
    Sensor,
    Weight,
    half_model,
    make_arm,
    make_damper,
    mirrored,
)
from sbcore.parameters import with_parameters
from sbcore.response import (
    dissipated_power,
    frequency_response,
    impedance,
    natural_frequencies,
    population_response,
)

from .models import asymmetric

FREQS = np.linspace(3.0, 90.0, 301)


def test_modal_and_direct_solutions_agree_on_a_coupled_mixed_damper():
    d = asymmetric(pitching=40.0)
    a = frequency_response(d, FREQS)
    b = frequency_response(d, FREQS, method="direct")
    for name in d.sensor_names:
        np.testing.assert_allclose(a.acceleration[name], b.acceleration[name], rtol=1e-8)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-8)
    np.testing.assert_allclose(a.clamp_rotation, b.clamp_rotation, rtol=1e-8, atol=1e-14)


def test_static_limit_transmissibility_one_and_force_total_mass():
    d = asymmetric(pitching=40.0)
    r = frequency_response(d, [1e-3])
    for name in d.sensor_names:
        assert abs(r.acceleration[name][0] - 1) < 1e-6
    assert r.force[0].real == pytest.approx(d.total_mass_kg, rel=1e-6)


def test_power_put_in_equals_power_dissipated_in_the_cables():
    d = asymmetric(pitching=40.0)
    acc_amp = 3.0  # m/s^2
    r = frequency_response(d, FREQS)
    p_in = dissipated_power(r, acc_amp)
    # independent: solve the assembled system and sum 1/2 w eta_c q^H K_c q over cables
    asm = assemble(d)
    omega = 2 * np.pi * FREQS
    Z = asm.stiffness(omega) - omega[:, None, None] ** 2 * asm.M
    q = np.linalg.solve(Z, np.broadcast_to(asm.base_load() * acc_amp, (FREQS.size, asm.size))[..., None])[..., 0]
    eta = asm.loss_factors(omega)
    p_cables = sum(
        0.5 * omega * eta[:, c] * np.einsum("fi,ij,fj->f", q.conj(), Kc, q).real
        for c, Kc in enumerate(asm.cable_K)
    )
    assert np.all(p_in > 0)
    np.testing.assert_allclose(p_in, p_cables, rtol=1e-8)


def test_impedance_is_force_over_base_velocity():
    d = asymmetric()
    r = frequency_response(d, FREQS)
    a0 = 2.0
    v0 = a0 / (1j * r.omega_rad_s)
    np.testing.assert_allclose(impedance(r), r.force * a0 / v0)


def _symmetric(clamp_stiffness):
    arm = Arm("r", "right", Cable(0.09, 2.0, 0.42, 8, InverseFrequencyDamping(6.0)), Weight(0.7, 0.02, 0.003))
    return Damper(
        "sym",
        Clamp(0.3, clamp_stiffness, 2e-4),
        (arm, replace(arm, name="l", side="left")),
        (Sensor("sr", "r", 0.09), Sensor("sl", "l", 0.09)),
    )


def test_symmetric_two_arm_damper_on_pitching_clamp_does_not_pitch():
    rigid = frequency_response(_symmetric(None), FREQS)
    soft = frequency_response(_symmetric(5.0), FREQS)
    assert np.max(np.abs(soft.clamp_rotation)) < 1e-12
    np.testing.assert_allclose(soft.acceleration["sr"], rigid.acceleration["sr"], rtol=1e-9)
    np.testing.assert_allclose(soft.acceleration["sl"], soft.acceleration["sr"], rtol=1e-9)
    np.testing.assert_allclose(soft.force, rigid.force, rtol=1e-9)


def test_asymmetric_damper_on_pitching_clamp_couples_the_arms():
    rigid_d = asymmetric(pitching=None)
    soft_d = asymmetric(pitching=20.0)
    rigid = frequency_response(rigid_d, FREQS)
    soft = frequency_response(soft_d, FREQS)
    assert np.max(np.abs(soft.clamp_rotation)) > 1e-3
    # with a rigid clamp, the large arm's accelerations ignore the small arm entirely
    no_small = half_model(rigid_d, "large")
    assert no_small.sensor_names == ("acc1", "acc2")
    half = frequency_response(no_small, FREQS)
    np.testing.assert_allclose(rigid.acceleration["acc1"], half.acceleration["acc1"], rtol=1e-10)
    # ... but the clamp force sums both arms
    assert np.max(np.abs(rigid.force - half.force) / np.abs(rigid.force)) > 0.1
    # with a pitching clamp the small arm's first resonance shows in the large arm's sensor
    f_small = natural_frequencies(Damper("s", rigid_d.clamp, (rigid_d.arms[1],), ()))[0]
    i = np.argmin(np.abs(FREQS - f_small))
    ratio = abs(soft.acceleration["acc2"][i] - rigid.acceleration["acc2"][i]) / abs(rigid.acceleration["acc2"][i])
    assert ratio > 0.05


def test_left_and_right_mirror_images_agree():
    d = asymmetric(pitching=30.0)
    b = frequency_response(mirrored(d), FREQS)
    assert [a.side for a in mirrored(d).arms] == ["left", "right"]
    a = frequency_response(d, FREQS)
    for name in d.sensor_names:
        np.testing.assert_allclose(a.acceleration[name], b.acceleration[name], rtol=1e-10)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-10)
    np.testing.assert_allclose(a.clamp_rotation, -b.clamp_rotation, rtol=1e-9, atol=1e-15)


def test_sensor_on_weight_follows_rigid_body_kinematics():
    d = asymmetric(pitching=30.0)
    arm = d.arm("large")
    at_end = d.replace_sensor("acc2", position_m=arm.cable.length_m, mass_kg=0.0)
    offset = 0.012
    on_weight = at_end.replace_sensor("acc1", position_m=arm.cable.length_m + offset, mass_kg=0.0)
    asm = assemble(on_weight)
    omega = 2 * np.pi * FREQS
    Z = asm.stiffness(omega) - omega[:, None, None] ** 2 * asm.M
    q = np.linalg.solve(Z, np.broadcast_to(asm.base_load(), (FREQS.size, asm.size))[..., None])[..., 0]
    last = asm.elements[arm.cable.elements - 1]
    v_n = q[:, last.dofs[2]]
    th_n = q[:, last.dofs[3]] * last.signs[3]
    r = frequency_response(on_weight, FREQS)
    np.testing.assert_allclose(r.acceleration["acc1"], 1 - omega**2 * (v_n + offset * th_n), rtol=1e-8)
    np.testing.assert_allclose(r.acceleration["acc2"], 1 - omega**2 * v_n, rtol=1e-8)


def test_single_dof_limit_of_a_stiff_massless_cable_on_a_point_weight():
    # cable far lighter than the weight: the first mode is the cantilever spring 3EI/L^3 on m
    length, ei, m = 0.1, 2.0, 1.0
    arm = make_arm("a", length_m=length, bending_stiffness_Nm2=ei, weight_mass_kg=m,
                   mass_per_length_kg_m=1e-6, eta=0.05)
    d = make_damper(arm, sensors=[Sensor("tip", "a", length)], clamp_mass_kg=0.0)
    k = 3 * ei / length**3
    f = np.linspace(5, 60, 50)
    w = 2 * np.pi * f
    # static condensation of the tip rotation with a point mass is exact: T = k*/(k* - m w^2)
    ks = k * (1 + 0.05j)
    expected = ks / (ks - m * w**2)
    np.testing.assert_allclose(frequency_response(d, f).acceleration["tip"], expected, rtol=2e-5)


def test_population_response_equals_member_by_member_response():
    base = asymmetric(pitching=25.0)
    rng = np.random.default_rng(3)
    members = [
        with_parameters(base, {
            "large.bending_stiffness_Nm2": 1.8 * rng.uniform(0.5, 2),
            "large.eta": rng.uniform(0.01, 0.3),
            "small.eta_i_rad_s": rng.uniform(1, 10),
        })
        for _ in range(6)
    ]
    # one member differs in mass too: the population then mixes modal data
    members.append(with_parameters(base, {"small.mass_kg": 0.6, "acc1.mass_kg": 0.03}))
    pop = population_response(members, FREQS)
    for i, m in enumerate(members):
        one = frequency_response(m, FREQS, method="direct")
        np.testing.assert_allclose(pop.force[i], one.force, rtol=1e-8)
        for name in base.sensor_names:
            np.testing.assert_allclose(pop.acceleration[name][i], one.acceleration[name], rtol=1e-8)


def test_population_members_must_share_structure():
    with pytest.raises(ValueError, match="share"):
        population_response([asymmetric(None), asymmetric(20.0)], FREQS)


def test_bad_frequencies_are_refused():
    with pytest.raises(ValueError):
        frequency_response(asymmetric(), [0.0, 1.0])
