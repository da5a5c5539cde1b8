"""Parts of the diagnosis: noise estimate, BIC, model transformations, report, CLI, jobs."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from sbcore.cli import main
from sbcore.diagnosis import Diagnoser, Diagnosis, DiagnosisProgress, diagnose, diagnose_iter
from sbcore.diagnosis.campaign import make_campaign
from sbcore.diagnosis.effects import clamp_compliance, damping_law, missing_arm, sensor_mass
from sbcore.diagnosis.fits import bic
from sbcore.diagnosis.report import CURVE_COLUMNS
from sbcore.errors import InputError
from sbcore.quality import estimate_noise, robust_sigma
from sbcore.recordings import save_steppedsine
from sbcore.response import frequency_response, natural_frequencies
from sbcore.testing import CamTest, Noise, Truth, simulate_campaign

from .suite import half, sample_damper


@pytest.fixture(scope="module")
def paper_campaign():
    full = sample_damper()
    recs = simulate_campaign(Truth(full), [CamTest(0.5), CamTest(1.5)], rng=5)
    return full, half(full), recs


# -- noise --------------------------------------------------------------------------
@pytest.mark.parametrize("sigma", [0.005, 0.02, 0.05])
def test_noise_of_white_sequence(sigma: float) -> None:
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 400) ** 2 + sigma * rng.standard_normal(400)
    assert robust_sigma(x) == pytest.approx(sigma, rel=0.15)


def test_noise_ignores_a_resonance() -> None:
    full = sample_damper()
    f = np.arange(5, 17.001, 0.05)
    t = frequency_response(full, f).acceleration["acc2"]
    rng = np.random.default_rng(4)
    noisy = t * (1 + 0.02 * rng.standard_normal(f.size)) * np.exp(
        1j * np.deg2rad(1.0) * rng.standard_normal(f.size))
    n = estimate_noise(f, noisy)
    assert n.magnitude_rel == pytest.approx(0.02, rel=0.25)
    assert n.phase_deg == pytest.approx(1.0, rel=0.25)


def test_noise_is_floored_for_exact_data() -> None:
    full = sample_damper()
    f = np.arange(5, 17.001, 0.25)
    n = estimate_noise(f, frequency_response(full, f).acceleration["acc1"])
    assert n.magnitude_rel > 0 and n.phase_rad > 0


def test_bic_penalises_parameters() -> None:
    assert bic(100.0, 100, 3) - bic(100.0, 100, 2) == pytest.approx(np.log(100))
    assert bic(50.0, 100, 2) < bic(100.0, 100, 2)


# -- model transformations -------------------------------------------------------------
def test_sensor_mass_lowers_modes() -> None:
    hm = half(sample_damper())
    heavy = sensor_mass.extend(hm, "acc2", 0.05)
    assert heavy.sensor("acc2").mass_kg == 0.05
    assert natural_frequencies(heavy)[0] < natural_frequencies(hm)[0]


def test_clamp_spring_couples_and_softens() -> None:
    full = sample_damper()
    soft = clamp_compliance.extend(full, 200.0)
    assert soft.clamp.pitching
    assert np.all(natural_frequencies(soft)[:2] < natural_frequencies(full)[:2])


def test_damping_law_swap_keeps_loss_at_reference() -> None:
    hm = half(sample_damper())
    w = 2 * np.pi * 8.0
    new = damping_law.extend(hm, "constant", w)
    assert new.arms[0].cable.damping.law == "constant"
    assert new.arms[0].cable.damping.loss_factor(w) == pytest.approx(
        hm.arms[0].cable.damping.loss_factor(w))


def test_missing_arm_adds_the_other_side() -> None:
    hm = half(sample_damper())
    two = missing_arm.extend(hm, 0.55, 0.07)
    assert len(two.arms) == 2 and two.arms[1].side == "left"
    assert two.arms[1].cable.bending_stiffness_Nm2 == hm.arms[0].cable.bending_stiffness_Nm2
    assert two.total_mass_kg == pytest.approx(hm.total_mass_kg + 0.55 + 0.07 * 0.42)


def test_calibration_is_bounded(paper_campaign) -> None:
    from sbcore.fitting import Problem
    from sbcore.fitting.problem import MAX_GAIN_PHASE_DEG, MAX_GAIN_REL
    from sbcore.fitting.spec import ParameterLayout

    full, _hm, recs = paper_campaign
    camp = make_campaign(full, recs)
    layout = ParameterLayout.fixed(full, camp.labels)
    # a 10 % / 5 deg calibration error on acc1 of the first recording: more than the bound
    bad = replace(recs[0], channels={**recs[0].channels,
                                     "acc1": recs[0].channels["acc1"] * 1.1 * np.exp(0.087j)})
    recs2 = (bad,) + tuple(recs[1:])
    raw = Problem(layout, recs2, camp.channels, calibration=False).model_channels(np.zeros((1, 0)))
    cal = Problem(layout, recs2, camp.channels, calibration=True).model_channels(np.zeros((1, 0)))
    ratio = cal[0]["acc1"] / raw[0]["acc1"]
    # the profiled factor is pinned at its bound in magnitude and phase: exercised
    assert np.allclose(np.abs(ratio), np.exp(MAX_GAIN_REL), rtol=1e-9)
    assert np.allclose(np.angle(ratio), np.deg2rad(MAX_GAIN_PHASE_DEG), rtol=1e-9)
    # the untouched channel of that recording gets its own factor, inside the bounds
    inner = cal[0]["acc2"] / raw[0]["acc2"]
    assert np.all(np.abs(np.abs(inner) - 1) < 0.9 * MAX_GAIN_REL)
    assert np.all(np.abs(np.angle(inner)) < 0.9 * np.deg2rad(MAX_GAIN_PHASE_DEG))
    assert camp.n_residuals == 2 * sum(c.size for c in camp.channels)


# -- the paper's situation through the command line --------------------------------------
def test_cli_report_and_curves(tmp_path, paper_campaign) -> None:
    _full, hm, recs = paper_campaign
    from sbcore.modelfile import save_damper

    model = tmp_path / "half.json"
    save_damper(hm, model)
    files = []
    for r, name in zip(recs, ("cam_0p5mm.csv", "cam_1p5mm.csv"), strict=True):
        save_steppedsine(r, tmp_path / name)
        files.append(str(tmp_path / name))
    report, curves = tmp_path / "REPORT.json", tmp_path / "CURVES.csv"
    rc = main(["diagnose", str(model), *files, "--report", str(report), "--curves", str(curves),
               "--seed", "3", "--quiet"])
    assert rc == 0
    rep = json.loads(report.read_text())
    assert rep["format"] == "sbcore-diagnosis/2"
    assert rep["verdict"] == "missing_arm"
    assert [e["effect"] for e in rep["effects"]][:1] == ["missing_arm"]
    assert {"mass_kg", "length_m"} <= set(rep["effects"][0]["parameters"])
    assert rep["effects"][0]["error_after"] < rep["baseline"]["error"]
    assert isinstance(rep["unexplained"], list)
    assert all(set(u) >= {"dataset", "channel", "f_low_hz", "f_high_hz", "description",
                          "excess"} for u in rep["unexplained"])
    assert {"mass_kg", "length_m"} <= set(rep["best"]["parameters"])
    assert set(rep["baseline"]) >= {"parameters", "error", "bic"}
    assert rep["best"]["error"] < rep["baseline"]["error"]
    assert all(set(c) >= {"effect", "parameters", "error", "bic", "delta_bic"}
               for c in rep["candidates"])
    assert all(set(m) >= {"dataset", "channel", "f_low_hz", "f_high_hz", "description"}
               for m in rep["mismatch"])
    assert rep["mismatch"] and rep["explanation"]
    with open(curves, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0])[:len(CURVE_COLUMNS)] == CURVE_COLUMNS
    n_points = sum(r.frequency_hz.size * (len(r.channels) + 1) for r in recs)
    assert len(rows) == n_points
    assert {r["dataset"] for r in rows} == {"cam_0p5mm.csv", "cam_1p5mm.csv"}
    assert {r["channel"] for r in rows} == {"acc1", "acc2", "force"}


def test_cli_bad_input_exits_2(tmp_path, capsys) -> None:
    model = tmp_path / "m.json"
    model.write_text("{}")
    data = tmp_path / "d.csv"
    data.write_text("# format: sbcore-steppedsine/1\n")
    assert main(["diagnose", str(model), str(data), "--report", str(tmp_path / "r.json")]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()


def test_unknown_sensor_is_input_error(paper_campaign) -> None:
    full, hm, recs = paper_campaign
    renamed = replace(hm, sensors=(replace(hm.sensors[0], name="other"),))
    with pytest.raises(InputError):
        diagnose(renamed, recs)


# -- the job -------------------------------------------------------------------------
def test_progress_then_result(paper_campaign) -> None:
    full, _hm, recs = paper_campaign
    items = list(diagnose_iter(full, recs, seed=2))
    assert all(isinstance(i, DiagnosisProgress) for i in items[:-1])
    assert isinstance(items[-1], Diagnosis)
    fractions = [i.fraction for i in items[:-1]]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert items[-1].verdict == "none"  # the full model explains the full damper


def test_cancel_gives_no_result(paper_campaign) -> None:
    _full, hm, recs = paper_campaign
    job = Diagnoser(hm, recs, seed=1)
    for p in job:
        if p.stage == "baseline":
            job.stop()
    assert job._result is None
    with pytest.raises(RuntimeError):
        _ = job.result


def test_same_seed_same_diagnosis(paper_campaign) -> None:
    _full, hm, recs = paper_campaign
    a, b = diagnose(hm, recs, seed=4), diagnose(hm, recs, seed=4)
    assert a.verdict == b.verdict
    assert a.best is not None and b.best is not None
    assert a.best.fit.values == b.best.fit.values


def test_noise_level_does_not_fake_an_effect() -> None:
    # a loud null campaign: larger noise must not turn into missing physics
    full = sample_damper()
    recs = simulate_campaign(Truth(full), [CamTest(0.5), CamTest(1.0), CamTest(1.5)], rng=9,
                             noise=Noise(0.05, 2.5, 0.02, 1.0))
    assert diagnose(full, recs, seed=1).verdict == "none"


@pytest.mark.parametrize("steps", [(8.0,), (7.5, 8.0, 8.5)])
def test_too_little_data_is_not_called_a_fit(steps) -> None:
    from sbcore.testing import CamTest as Cam
    from sbcore.testing import simulate

    hm = half(sample_damper())
    rec = simulate(Truth(hm), Cam(0.5, frequencies_hz=steps), rng=1, force=False)
    d = diagnose(hm, [rec], seed=1)
    assert not d.decision.judged and d.verdict == "none" and d.candidates == ()
    assert d.explanation.startswith("Verdict: too little data to judge")
    assert "explains" not in d.explanation
    assert d.to_dict()["judged"] is False


# -- effects as data ------------------------------------------------------------------
def test_hypotheses_and_problems_are_plain_picklable_data(paper_campaign) -> None:
    import pickle

    from sbcore.diagnosis.effects import EFFECTS, Evidence
    from sbcore.diagnosis.fits import problem_of
    from sbcore.fitting.spec import resolve_parameters

    full, hm, recs = paper_campaign
    camp = make_campaign(hm, recs[:1])
    hyps = [h for e in EFFECTS.values() for h in e.hypotheses(hm, Evidence(camp))]
    assert {h.effect for h in hyps} == set(EFFECTS)  # every effect proposes one here
    for h in hyps:
        back = pickle.loads(pickle.dumps(h))
        assert back.effect == h.effect and back.damper == h.damper and back.free == h.free
        layout = resolve_parameters(h.damper, list(h.free), camp.labels)
        problem = problem_of(layout, camp, h.harmonic_balance, True)
        again = pickle.loads(pickle.dumps(problem))
        x = layout.to_physical(layout.start())[None]
        if not h.nonlinear:  # (the nonlinear ones are slow; their data pickle the same way)
            np.testing.assert_array_equal(again.residuals(x).values, problem.residuals(x).values)


def test_effects_extend_a_model_by_named_values() -> None:
    from sbcore.diagnosis.effects import EFFECTS
    from sbcore.nonlinear import CubicStiffness, StrandFriction

    hm = half(sample_damper())
    assert EFFECTS["sensor_mass"].extend(hm, {"acc2.mass_kg": 0.05}) == \
        sensor_mass.extend(hm, "acc2", 0.05)
    pitch = EFFECTS["clamp_compliance"].extend(
        hm, {"clamp.rotational_stiffness_Nm_per_rad": 200.0})
    assert pitch == clamp_compliance.extend(hm, 200.0)
    law = EFFECTS["damping_law"].extend(hm, {"large.eta": 0.07})
    assert law.arms[0].cable.damping.law == "constant" and \
        law.arms[0].cable.damping.loss_factor(10.0) == pytest.approx(0.07)
    two = EFFECTS["missing_arm"].extend(hm, {"other.mass_kg": 0.55, "other.length_m": 0.07})
    assert two == missing_arm.extend(hm, 0.55, 0.07, name="other")
    fr = EFFECTS["friction_hysteresis"].extend(
        hm, {"large.strand_slip_fraction": 0.3, "large.strand_slip_curvature_per_m": 0.1})
    (e,) = fr.nonlinear
    assert isinstance(e, StrandFriction) and e.slip_fraction == 0.3
    assert tuple(e.thresholds) == pytest.approx((0.05, 0.1, 0.2))
    cu = EFFECTS["cubic_stiffness"].extend(hm, {"large.cubic_k3_N_per_m3": -4e6})
    assert cu.nonlinear == (CubicStiffness("large", -4e6),)


def test_held_parameters_stay_put_in_a_refit(paper_campaign) -> None:
    """The held-out check's refits at later steps: a held parameter keeps its value fitted
    to all data, the others move (decide.held_at_fitted)."""
    import threading

    from sbcore.diagnosis.decide import held_at_fitted
    from sbcore.diagnosis.effects.base import baseline_parameters
    from sbcore.diagnosis.fits import refit
    from sbcore.parameters import get_parameter

    full, model, recs = paper_campaign
    campaign = make_campaign(model, recs)
    free = baseline_parameters(model)
    f = fits_fit(model, free, campaign)
    ei = free[0].name
    held = held_at_fitted(f, {ei})
    assert held.p == f.p - 1 and held.values == f.values
    assert chi2_of(held, campaign) == pytest.approx(chi2_of(f, campaign), rel=1e-9)
    one = campaign.rows_subset([np.full(c.size, c.recording == 0) for c in campaign.channels])
    moved = refit(f, one, cancel=threading.Event())
    kept = refit(held, one, cancel=threading.Event())
    assert ei not in kept.values  # not searched
    assert get_parameter(kept.damper, ei) == pytest.approx(f.values[ei], rel=1e-12)
    assert moved.values[ei] != pytest.approx(f.values[ei], rel=1e-6)
    others = [p.name for p in free[1:] if p.name in kept.values]
    assert others and any(kept.values[n] != pytest.approx(f.values[n], rel=1e-6)
                          for n in others)


def fits_fit(model, free, campaign):
    import threading

    from sbcore.diagnosis.fits import fit
    from sbcore.fitting.solve import FitOptions

    return fit(model, free, campaign, options=FitOptions(population=8, generations=3,
                                                         reweight=False, paper_error=False),
               cancel=threading.Event())


def chi2_of(f, campaign) -> float:
    from sbcore.diagnosis.fits import chi2

    return chi2(f.blocks(campaign))


def test_next_step_builds_on_the_model_without_its_adopted_elements(paper_campaign) -> None:
    """After friction is adopted, a candidate of the next step starts exactly at the model
    so far: its friction rebuilt once from the kept parameters at their fitted values (not
    the fitted element plus a rebuilt one, not restarted from the first guess)."""
    import threading

    from sbcore.diagnosis.effects import cubic_stiffness, friction_hysteresis
    from sbcore.diagnosis.effects.base import Evidence
    from sbcore.diagnosis.fits import chi2, fit, problem_of
    from sbcore.diagnosis.ladder import combined_balance, keep_free, model_so_far
    from sbcore.fitting.solve import FitOptions
    from sbcore.fitting.spec import resolve_parameters

    full, model, recs = paper_campaign
    campaign = make_campaign(model, recs)
    campaign = campaign.rows_subset([np.arange(c.size) % 4 == 0 for c in campaign.channels])
    (h,) = friction_hysteresis.FrictionHysteresis().hypotheses(model, Evidence(campaign, None))
    f = fit(h.damper, h.free, campaign, harmonic_balance=h.harmonic_balance,
            starts=({"large.strand_slip_fraction": 0.3},),
            options=FitOptions(population=3, generations=0, reweight=False,
                               max_polish_evaluations=3, paper_error=False),
            cancel=threading.Event())
    assert len(f.damper.nonlinear) == 1  # the fitted model carries its friction
    base = model_so_far(f)
    assert base.nonlinear == ()
    (c,) = cubic_stiffness.CubicStiffnessEffect().hypotheses(base, Evidence(campaign, None))
    c = keep_free(replace(c, harmonic_balance=combined_balance(h.harmonic_balance,
                                                               c.harmonic_balance)),
                  h.free, f.values)
    layout = resolve_parameters(c.damper, list(c.free), campaign.labels)
    start = layout.to_physical(layout.start_points([{c.own[0]: 0.0}])[1])
    problem = problem_of(layout, campaign, c.harmonic_balance, True)
    assert chi2(problem.residual_blocks(start)) == pytest.approx(chi2(f.blocks(campaign)),
                                                                 rel=1e-9)
