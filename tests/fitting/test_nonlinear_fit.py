"""Fits with the harmonic-balance model: nonlinear coefficients from synthetic cam campaigns.

The campaigns come from :mod:`sbcore.testing` with nonlinear truths (one harmonic, as the
fitted model) and seeded measurement noise; the bands are cut around the first resonance
and the GA kept small so that the file runs in well under a minute.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore.errors import InputError
from sbcore.fitting import FitOptions, FitParameter, HarmonicBalance, fit
from sbcore.fitting.nonlinear import nonlinear_elements
from sbcore.fitting.workflow import paper_table
from sbcore.hbm.damper import CubicStiffness, FrictionDamping, StrandFriction
from sbcore.testing import CamTest, Noise, Truth, simulate_campaign

from .synthetic import half_model

EI, ETA = "large.bending_stiffness_Nm2", "large.eta_i_rad_s"
K3, FS = "large.cubic_k3_N_per_m3", "large.friction_slip_force_N"
ALPHA, KAPPA = "large.strand_slip_fraction", "large.strand_slip_curvature_per_m"
SPREAD = "large.strand_slip_spread"
NOISE = Noise(magnitude_rel=0.01, phase_deg=0.5, calibration_rel=0.0, calibration_phase_deg=0.0)
TRUE_EI, TRUE_ETA = 1.62, 4.4


def _campaign(nl, eccentricities=(0.25, 0.75, 1.5), seed=3, f_stop=12.0):
    truth = Truth(half_model(TRUE_EI, TRUE_ETA, elements=4), tuple(nl), harmonics=1)
    tests = [CamTest(e, 5.0, f_stop, 0.25) for e in eccentricities]
    recs = simulate_campaign(truth, tests, rng=seed, noise=NOISE, force=False)
    for rec, e in zip(recs, eccentricities, strict=True):
        object.__setattr__(rec, "source", f"cam_{e}mm.csv")
    return recs


def _start():
    return half_model(1.9, 6.0, elements=4)


LIN = [FitParameter(EI), FitParameter(ETA, 1.0, 20.0)]
SMALL = FitOptions(population=12, generations=5)


def test_recover_cubic_stiffness():
    recs = _campaign([CubicStiffness("large", -5e6)])
    r = fit(_start(), recs, LIN + [FitParameter(K3, -3e7, 3e7)], seed=1,
            model="harmonic_balance", options=SMALL)
    assert r.model == "harmonic_balance" and r.nonconverged_points == 0
    assert r.parameters[K3] == pytest.approx(-5e6, rel=0.03)
    assert r.parameters[EI] == pytest.approx(TRUE_EI, rel=0.005)
    assert r.parameters[ETA] == pytest.approx(TRUE_ETA, rel=0.02)
    assert abs(r.parameters[K3] + 5e6) < 4 * r.standard_errors[K3]
    # the linear model cannot explain the amplitude dependence
    lin = fit(_start(), recs, LIN, seed=1)
    assert lin.cost > 3 * r.cost


def test_recover_friction_damping():
    recs = _campaign([FrictionDamping("large", 0.05)])
    r = fit(_start(), recs, LIN + [FitParameter(FS, 0.0, 0.3)], seed=2,
            model="harmonic_balance", options=SMALL)
    assert r.parameters[FS] == pytest.approx(0.05, rel=0.03)
    assert r.parameters[EI] == pytest.approx(TRUE_EI, rel=0.005)
    assert r.parameters[ETA] == pytest.approx(TRUE_ETA, rel=0.02)


def test_recover_strand_friction():
    recs = _campaign([StrandFriction("large", 0.5, 0.3)], eccentricities=(0.25, 1.5),
                     f_stop=11.0)
    ev = HarmonicBalance(samples=32)  # faster time march, ~0.1 % model change
    r = fit(_start(), recs, LIN + [FitParameter(ALPHA, 0.1, 0.9), FitParameter(KAPPA, 0.03, 3.0)],
            seed=3, model=ev, options=FitOptions(population=10, generations=3, reweight=False,
                                                 max_polish_evaluations=120))
    assert r.parameters[ALPHA] == pytest.approx(0.5, rel=0.05)
    assert r.parameters[KAPPA] == pytest.approx(0.3, rel=0.05)
    assert r.parameters[EI] == pytest.approx(TRUE_EI, rel=0.01)
    assert r.parameters[ETA] == pytest.approx(TRUE_ETA, rel=0.03)


def test_recover_strand_friction_spread():
    """The sliders' spread ``s`` (thresholds kappa (1/s, 1, s)) is identified with the
    fraction and the threshold: a law spread over a factor of 9 in curvature."""
    recs = _campaign([StrandFriction("large", 0.4, (0.1, 0.3, 0.9))],
                     eccentricities=(0.25, 0.75, 1.5), f_stop=11.0)
    ev = HarmonicBalance(samples=32)
    free = LIN + [FitParameter(ALPHA, 0.1, 0.9), FitParameter(KAPPA, 0.03, 3.0),
                  FitParameter(SPREAD, 1.2, 7.0)]
    # a wider search than the others: a short one stops at s = 2 with half the fraction
    opts = FitOptions(population=16, generations=8, reweight=False, max_polish_evaluations=300)
    r = fit(_start(), recs, free, seed=3, model=ev, options=opts)
    assert r.parameters[SPREAD] == pytest.approx(3.0, rel=0.03)
    assert r.parameters[ALPHA] == pytest.approx(0.4, rel=0.03)
    assert r.parameters[KAPPA] == pytest.approx(0.3, rel=0.03)
    assert r.parameters[EI] == pytest.approx(TRUE_EI, rel=0.01)
    # the same data fitted with the sliders' spread fixed narrow (0.5, 1, 2) miss it
    narrow = fit(_start(), recs, free[:-1], seed=3,
                 model=replace(ev, strand_spread=(0.5, 1.0, 2.0)), options=opts)
    assert narrow.cost > 1.5 * r.cost


def test_spread_makes_three_sliders_and_is_checked():
    d = _start()
    (el,) = nonlinear_elements(d, {ALPHA: 0.4, KAPPA: 0.2, SPREAD: 2.5},
                               strand_spread=(1.0,))
    assert isinstance(el, StrandFriction)
    np.testing.assert_allclose(el.thresholds, (0.08, 0.2, 0.5))
    (el,) = nonlinear_elements(d, {ALPHA: 0.4, KAPPA: 0.2}, strand_spread=(0.5, 1.0, 2.0))
    np.testing.assert_allclose(el.thresholds, (0.1, 0.2, 0.4))  # unset: the setting's
    for bad in (0.5, -1.0, float("nan")):
        with pytest.raises(InputError, match="spread"):
            nonlinear_elements(d, {ALPHA: 0.4, KAPPA: 0.2, SPREAD: bad})
    from sbcore.fitting.spec import ParameterError, resolve_parameters
    with pytest.raises(ParameterError, match="strand_slip_spread"):
        resolve_parameters(d, [FitParameter(SPREAD, 1.2, 7.0)], ("a",))


def test_zero_coefficients_equal_the_linear_fit():
    recs = _campaign([CubicStiffness("large", -5e6)], eccentricities=(0.5, 1.25))
    lin = fit(_start(), recs, LIN, seed=4, options=SMALL)
    hb = fit(_start(), recs, LIN, fixed={K3: 0.0, FS: 0.0}, seed=4, model="harmonic_balance",
             options=SMALL)
    assert hb.model == "harmonic_balance"
    for k in (EI, ETA):
        assert hb.parameters[k] == pytest.approx(lin.parameters[k], rel=1e-9)
    assert hb.cost == pytest.approx(lin.cost, rel=1e-9)


def test_same_seed_same_result():
    recs = _campaign([FrictionDamping("large", 0.05)], eccentricities=(0.5,))
    free = LIN + [FitParameter(FS, 0.0, 0.3)]
    opts = FitOptions(population=6, generations=2, polish=False)
    a = fit(_start(), recs, free, seed=7, model="harmonic_balance", options=opts)
    b = fit(_start(), recs, free, seed=7, model="harmonic_balance", options=opts)
    c = fit(_start(), recs, free, seed=8, model="harmonic_balance", options=opts)
    assert a.parameters == b.parameters and a.cost == b.cost
    assert a.parameters != c.parameters


def test_nonconverged_points_are_penalised_and_reported():
    recs = _campaign([CubicStiffness("large", -5e6)], eccentricities=(1.5,))
    from sbcore.fitting import Problem, build_channels
    from sbcore.fitting.spec import resolve_parameters

    layout = resolve_parameters(_start(), [FitParameter(K3, -3e7, 3e7)], ("a",))
    chans = build_channels(layout.damper, recs)
    X = np.array([[-5e6], [0.0]])
    good = Problem(layout, tuple(recs), chans, "log", HarmonicBalance())
    bad = Problem(layout, tuple(recs), chans, "log", HarmonicBalance(max_iter=1, tol=1e-14))
    rg, rb = good.residuals(X), bad.residuals(X)
    assert rg.nonconverged.tolist() == [0, 0] and rg.nonfinite.tolist() == [0, 0]
    assert rb.nonconverged[0] > 0  # the nonlinear member failed
    assert rb.nonconverged[1] == 0  # zero coefficient: the linear engine
    assert rb.nonfinite[0] > 0 and rb.nonfinite[1] == 0  # counted by the one rule
    cg, cb = good.cost(X), bad.cost(X)
    assert cb[0] > 1e6 * cg[0] and cb[1] == cg[1]
    model = bad.model_channels(X[:1])[0]["acc2"]
    assert np.isnan(model).any()


def test_nonlinear_names_need_the_harmonic_balance_model():
    recs = _campaign([CubicStiffness("large", -5e6)], eccentricities=(1.5,))
    with pytest.raises(InputError, match="harmonic-balance"):
        fit(_start(), recs, LIN + [FitParameter(K3, -3e7, 3e7)], seed=1)
    with pytest.raises(InputError, match="explicit bounds"):
        fit(_start(), recs, [K3], seed=1, model="harmonic_balance")
    with pytest.raises(InputError, match="curvature"):
        fit(_start(), recs, [ALPHA], seed=1, model="harmonic_balance")


def test_elements_from_values():
    d = _start()
    assert nonlinear_elements(d, {}) == ()
    els = nonlinear_elements(d, {K3: -1.0, FS: 0.1, ALPHA: 0.4, KAPPA: 0.2})
    assert els == (CubicStiffness("large", -1.0), FrictionDamping("large", 0.1),
                   StrandFriction("large", 0.4, 0.2))
    with pytest.raises(InputError):
        nonlinear_elements(d, {"large.mass_kg": 1.0})


def test_paper_table_nonlinear_rows(tmp_path):
    recs = _campaign([CubicStiffness("large", -5e6)], eccentricities=(0.5, 1.5), seed=5)
    table = paper_table(_start(), recs, LIN, seed=1, nonlinear=True,
                        nonlinear_free=[FitParameter(K3, -3e7, 3e7)],
                        options=FitOptions(population=8, generations=3),
                        nonlinear_options={"options": FitOptions(population=8, generations=2,
                                                                 reweight=False)})
    assert [(r.eccentricity_mm, r.model) for r in table.rows] == [
        (0.5, "linear"), (0.5, "nonlinear"), (1.5, "linear"), (1.5, "nonlinear")]
    for lin, nl in zip(table.rows[::2], table.rows[1::2], strict=True):
        assert K3 not in lin.parameters and K3 in nl.parameters
        assert nl.cost < lin.cost and nl.absolute_error <= lin.absolute_error * 1.01
    # the linear rows soften with amplitude (the cubic truth softens); nonlinear rows don't
    assert table.rows[2].parameters[EI] < table.rows[0].parameters[EI]
    assert table.rows[3].parameters[EI] == pytest.approx(TRUE_EI, rel=0.01)
    path = tmp_path / "t.csv"
    table.to_csv(path)
    text = path.read_text()
    assert text.splitlines()[0].endswith(f"{K3},{K3}_se")
    assert text.count("nonlinear") == 2


def test_cli_nonlinear(tmp_path):
    import json
    from pathlib import Path

    from sbcore.cli import main

    root = Path(__file__).resolve().parents[2] / "sample_data"
    out = tmp_path / "fit.json"
    rc = main(["fit", str(root / "sample_half_model.json"), str(root / "cam_1p5mm.csv"),
               "--out", str(out), "--nonlinear", "--seed", "1", "--population", "4",
               "--generations", "1", "--band", "7:10", "--quiet"])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["model_kind"] == "harmonic_balance" and d["nonconverged_points"] == 0
    assert {K3, FS} <= set(d["parameters"]) and d["parameters"][K3] < 0


def test_cancel_stops_within_one_frequency(monkeypatch):
    """A cancel during a generation ends the fit before the population's next frequency
    (the members of a recording are solved side by side, frequency by frequency)."""
    import sbcore.hbm.population as hp
    from sbcore.fitting import make_problem, solve

    recs = _campaign([CubicStiffness("large", -5e6)], eccentricities=(1.5,))
    problem = make_problem(_start(), recs, LIN + [FitParameter(K3, -3e7, 3e7)],
                           model="harmonic_balance")
    sweeps = [0]  # frequencies at which the population was solved
    real = hp._Stack.operators

    def counted(*args, **kwargs):
        sweeps[0] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(hp._Stack, "operators", counted)

    class AfterThreeSweeps:
        def is_set(self) -> bool:
            return sweeps[0] >= 3

        def set(self) -> None:  # Solve.stop
            sweeps[0] = 10**6

    job = solve(problem, options=FitOptions(population=12, generations=5), seed=1,
                cancel=AfterThreeSweeps())  # type: ignore[arg-type]
    result = job.run()
    assert result.cancelled and result.generations == 0
    assert sweeps[0] == 3  # no solve after the cancel, no standard errors computed
    assert all(np.isnan(v) for v in result.standard_errors.values())


def test_cancel_while_the_starts_are_evaluated_ends_the_fit_cleanly(monkeypatch):
    """A polish-only fit (no GA, as the diagnosis' refits) cancelled during the evaluation
    of its starts ends as cancelled with the start, instead of raising out of the job (a
    cancel at that moment was an error dialog in the GUI)."""
    import threading

    from sbcore.fitting import make_problem, solve
    from sbcore.fitting.nonlinear import EvaluationCancelled
    from sbcore.fitting.problem import Problem

    recs = _campaign([CubicStiffness("large", -5e6)], eccentricities=(1.5,))
    problem = make_problem(_start(), recs, LIN + [FitParameter(K3, -3e7, 3e7)],
                           model="harmonic_balance")
    cancel = threading.Event()
    calls = [0]

    def cancelled_meanwhile(self, X, stop=None):
        calls[0] += 1
        cancel.set()  # the user pressed Cancel while the sweeps ran
        raise EvaluationCancelled

    monkeypatch.setattr(Problem, "cost", cancelled_meanwhile)
    result = solve(problem, options=FitOptions(generations=0), seed=1, cancel=cancel).run()
    assert result.cancelled and calls[0] == 1
    assert np.allclose(result.z, problem.layout.start_points(())[0])
