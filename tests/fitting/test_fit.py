"""Parameter identification on seeded synthetic recordings."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from sbcore.errors import InputError
from sbcore.fitting import (
    FitParameter,
    FitProgress,
    FitResult,
    Fitter,
    fit,
    fit_iter,
)
from sbcore.parameters import get_parameter, with_parameters

from .synthetic import cam_campaign, half_model, synthetic_recording, two_arm_model

EI, ETA = "large.bending_stiffness_Nm2", "large.eta_i_rad_s"


def rel(a: float, b: float) -> float:
    return abs(a / b - 1.0)


@pytest.fixture(scope="module")
def truth():
    return half_model(1.62, 4.4)


@pytest.fixture(scope="module")
def campaign(truth):
    return cam_campaign(truth, seed=11)


@pytest.fixture(scope="module")
def result(campaign):
    return fit(half_model(), campaign, seed=3)


def test_recovers_half_model_parameters(result, truth):
    assert rel(result.parameters[EI], 1.62) < 0.02
    assert rel(result.parameters[ETA], 4.4) < 0.05
    assert not result.cancelled
    # the standard errors are small and the estimate is within a few of them
    for name, value in ((EI, 1.62), (ETA, 4.4)):
        se = result.standard_errors[name]
        assert 0 < se < 0.05 * value
        assert abs(result.parameters[name] - value) < 4 * se
    assert result.residual_variance == pytest.approx(1.0, abs=0.3)
    np.testing.assert_allclose(np.diag(result.correlations), 1.0)
    assert result.fitted_damper().arm("large").cable.bending_stiffness_Nm2 == result.parameters[EI]


def test_same_seed_same_result(campaign, result):
    again = fit(half_model(), campaign, seed=3)
    assert again.parameters == result.parameters
    assert again.standard_errors == result.standard_errors
    assert again.cost == result.cost and again.evaluations == result.evaluations


def test_seed_is_recorded_when_drawn(campaign):
    r = fit(half_model(), campaign[:1], generations=2, polish=False)
    assert isinstance(r.seed, int)
    again = fit(half_model(), campaign[:1], generations=2, polish=False, seed=r.seed)
    assert again.parameters == r.parameters


def test_two_arm_damper_with_force_channel():
    truth = two_arm_model(ei=(1.5, 3.1), eta_i=(5.0, 9.0))
    rng = np.random.default_rng(5)
    recs = [synthetic_recording(truth, rng, eccentricity_mm=e, force=True) for e in (0.5, 1.0)]
    r = fit(two_arm_model(), recs, seed=2)
    assert rel(r.parameters[EI], 1.5) < 0.02
    assert rel(r.parameters["small.bending_stiffness_Nm2"], 3.1) < 0.02
    assert rel(r.parameters[ETA], 5.0) < 0.05
    assert rel(r.parameters["small.eta_i_rad_s"], 9.0) < 0.05


def test_small_arm_seen_only_through_the_force():
    truth = two_arm_model(ei=(1.5, 3.1), eta_i=(5.0, 9.0)).replace_sensor("acc2", arm="large",
                                                                          position_m=0.0475)
    start = with_parameters(truth, {EI: 1.9, "small.bending_stiffness_Nm2": 2.0,
                                    ETA: 6.0, "small.eta_i_rad_s": 6.0})
    rng = np.random.default_rng(9)
    recs = [synthetic_recording(truth, rng, eccentricity_mm=e, force=True,
                                freqs_hz=np.arange(5.0, 40.0, 0.25)) for e in (0.5, 1.0)]
    r = fit(start, recs, seed=4)
    assert rel(r.parameters["small.bending_stiffness_Nm2"], 3.1) < 0.02
    assert rel(r.parameters["small.eta_i_rad_s"], 9.0) < 0.05


def test_shaker_recording():
    truth = half_model(2.4, 8.0)
    rng = np.random.default_rng(21)
    recs = [synthetic_recording(truth, rng, eccentricity_mm=None, force=True,
                                freqs_hz=np.linspace(4.0, 25.0, 85))]
    r = fit(half_model(), recs, seed=8)
    assert recs[0].test == "shaker"
    assert rel(r.parameters[EI], 2.4) < 0.02 and rel(r.parameters[ETA], 8.0) < 0.05


def test_cancel_from_callback_keeps_best_so_far(campaign):
    seen: list[FitProgress] = []

    def cb(p: FitProgress) -> bool:
        seen.append(p)
        return p.generation >= 3

    r = fit(half_model(), campaign, seed=1, callback=cb)
    assert r.cancelled and r.generations == 3
    assert [p.stage for p in seen] == ["ga"] * 4 + ["done"]
    assert r.parameters == dict(seen[3].best_parameters)
    assert r.cost == pytest.approx(seen[3].best_cost)
    assert np.isfinite(r.standard_errors[EI])


def test_fitter_stop_during_iteration(campaign):
    job = Fitter(half_model(), campaign, seed=1)
    costs = []
    for p in job:
        costs.append(p.best_cost)
        if p.generation == 2 and p.stage == "ga":
            job.stop()
    assert job.result.cancelled and job.result.generations == 2
    assert all(b <= a for a, b in zip(costs, costs[1:], strict=False))


def test_fit_iter_yields_progress_then_result(campaign):
    items = list(fit_iter(half_model(), campaign[:2], seed=1))
    assert all(isinstance(i, FitProgress) for i in items[:-1])
    assert isinstance(items[-1], FitResult)
    assert {i.stage for i in items[:-1]} == {"ga", "polish", "done"}


def test_bounds_respected_and_population_vectorised(campaign, monkeypatch):
    from sbcore.fitting import problem

    calls: list[np.ndarray] = []
    linear = problem._linear_channels

    def recording(layout, X, recordings):
        calls.append(np.array(X[:, 0]))
        return linear(layout, X, recordings)

    monkeypatch.setattr(problem, "_linear_channels", recording)
    # truth (1.62) lies below the box: the fit must stop at the lower bound
    r = fit(half_model(), campaign, [FitParameter(EI, 1.7, 3.0), FitParameter(ETA, 1.0, 20.0)],
            seed=5, population=30)
    values = np.concatenate(calls)
    assert values.min() >= 1.7 * (1 - 1e-9) and values.max() <= 3.0 * (1 + 1e-9)
    assert r.parameters[EI] == pytest.approx(1.7, rel=1e-6)
    # one model call per generation for the whole population
    assert len(calls[0]) == 30 and len(calls[1]) == 28
    # at its bound the parameter is flagged, with no standard error shown as if identified
    assert r.at_bound == (EI,) and np.isnan(r.standard_errors[EI])
    assert np.isfinite(r.standard_errors[ETA])
    assert any("at a bound" in w for w in r.warnings)


def test_too_little_data_is_said():
    truth = half_model(2.4, 8.0)
    rng = np.random.default_rng(5)
    one = synthetic_recording(truth, rng, eccentricity_mm=0.5, freqs_hz=np.array([7.0, 7.5]))
    r = fit(half_model(), [one], seed=1, population=10, generations=3)
    assert r.points_per_parameter < 5
    assert any("too little data" in w for w in r.warnings)


def test_per_recording_parameters():
    rng = np.random.default_rng(2)
    eis, etas = (1.9, 1.65, 1.45), (9.8, 6.2, 3.0)
    recs = [synthetic_recording(half_model(ei, eta), rng, eccentricity_mm=e, source=f"e{i}.csv")
            for i, (ei, eta, e) in enumerate(zip(eis, etas, (0.25, 0.75, 1.5), strict=True))]
    r = fit(half_model(), recs, per_recording=(EI, ETA), seed=1)
    for i, (ei, eta) in enumerate(zip(eis, etas, strict=True)):
        assert rel(r.parameters[f"{EI}[e{i}]"], ei) < 0.02
        assert rel(r.parameters[f"{ETA}[e{i}]"], eta) < 0.05
        assert r.fitted_damper(f"e{i}").arm("large").cable.bending_stiffness_Nm2 == \
            r.parameters[f"{EI}[e{i}]"]
    assert len(r.standard_errors) == 6


def test_tied_and_fixed_parameters():
    truth = two_arm_model(ei=(2.2, 2.2), eta_i=(5.0, 7.0))
    rng = np.random.default_rng(3)
    recs = [synthetic_recording(truth, rng, eccentricity_mm=0.5)]
    r = fit(two_arm_model(), recs, [EI, "small.eta_i_rad_s"],
            tied={"small.bending_stiffness_Nm2": EI}, fixed={ETA: 5.0}, seed=1)
    assert set(r.standard_errors) == {EI, "small.eta_i_rad_s"}
    assert r.parameters["small.bending_stiffness_Nm2"] == r.parameters[EI]
    assert rel(r.parameters[EI], 2.2) < 0.02
    assert get_parameter(r.damper, ETA) == 5.0


def test_paper_objective(truth):
    recs = cam_campaign(truth, seed=4, magnitude_noise=0.01, phase_noise_deg=0.5)
    r = fit(half_model(), recs, objective="paper", seed=2)
    assert r.objective == "paper"
    assert r.cost == pytest.approx(r.paper_error)
    assert rel(r.parameters[EI], 1.62) < 0.02 and rel(r.parameters[ETA], 4.4) < 0.05


def test_json_file(tmp_path, result):
    path = tmp_path / "fit.json"
    result.to_json(path)
    data = json.loads(path.read_text())
    assert data["format"] == "sbcore-fit/1"
    assert set(data["parameters"]) == {EI, ETA} == set(data["standard_errors"])
    assert data["seed"] == 3 and data["evaluations"] == result.evaluations
    assert data["model"]["format"] == "sbcore-damper/1"
    assert data["model"]["arms"][0]["cable"]["bending_stiffness_Nm2"] == data["parameters"][EI]
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"free": ["large.stiffness"]}, "unknown parameter"),
        ({"free": {EI: (3.0, 1.0)}}, "lower bound"),
        ({"free": {EI: (1.0, 1.0)}}, "lower bound"),
        ({"free": [FitParameter("acc1.mass_kg")]}, "explicit bounds"),
        ({"per_recording": ["large.mass_kg"]}, "must also be free"),
        ({"tied": {"large.mass_kg": "nope.mass_kg"}}, "unknown"),
        ({"free": [EI, EI]}, "more than once"),
        ({"channels": ["acc9"]}, "unknown channel"),
        ({"objective": "l1"}, "unknown objective"),
        ({"model": "quantum"}, "unknown model"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_input_is_input_error(campaign, kwargs, match):
    with pytest.raises(InputError, match=match):
        fit(half_model(), campaign[:1], **kwargs)


def test_recording_channel_unknown_to_model(campaign):
    d = half_model()
    other = replace(d, sensors=(d.sensors[0], replace(d.sensors[1], name="tip")))
    with pytest.raises(InputError, match="not a sensor of the model"):
        fit(other, campaign[:1])
