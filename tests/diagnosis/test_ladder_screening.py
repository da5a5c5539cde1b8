"""The ladder after a nonlinear effect: hypotheses, kept parameters, screening, decision."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np

from sbcore.diagnosis.campaign import make_campaign
from sbcore.diagnosis.effects import friction_hysteresis, sensor_mass
from sbcore.diagnosis.effects.base import Evidence
from sbcore.diagnosis.fits import fit
from sbcore.diagnosis.ladder import Diagnoser, keep_free, nonlinear_fixed
from sbcore.fitting.problem import HarmonicBalance
from sbcore.fitting.solve import FitOptions
from sbcore.fitting.spec import FitParameter
from sbcore.modelfile import load_damper
from sbcore.recordings import load_recording

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"
FRACTION = "large.strand_slip_fraction"
CURVATURE = "large.strand_slip_curvature_per_m"


def _model():
    return load_damper(SAMPLES / "sample_half_model.json")


def _recordings():
    return [load_recording(SAMPLES / n) for n in ("cam_0p25mm.csv", "cam_1p5mm.csv")]


def test_the_hypotheses_after_friction_do_not_carry_it_twice():
    """The fitted model carries the friction its fit found; its parameters stay free in
    the next step's hypotheses, which rebuild it — so the hypotheses' models must not
    carry it as well (it would act twice)."""
    d = _model()
    fitted = friction_hysteresis.extend(d, 0.4, 0.2)
    job = Diagnoser(d, _recordings())
    campaign = make_campaign(d, _recordings())
    linear, _ = job._hypotheses(fitted, Evidence(campaign), False)
    assert linear
    assert all(h.damper.nonlinear == () for h in linear)


def test_kept_parameters_start_at_their_fitted_values():
    d = _model()
    kept = (FitParameter(FRACTION, 0.02, 0.95, value=0.4),
            FitParameter(CURVATURE, 1e-3, 3.0, value=0.1))
    mass = sensor_mass.SensorMass().hypotheses(d, Evidence(make_campaign(d, _recordings())))[0]
    out = keep_free(mass, kept, {FRACTION: 0.55, CURVATURE: 0.31})
    got = {p.name: p.value for p in out.free}
    assert got[FRACTION] == 0.55 and got[CURVATURE] == 0.31
    # fixed for a fit against a linearisation, at the same values
    fixed = {p.name: p for p in nonlinear_fixed(out).free}
    assert not fixed[FRACTION].free and fixed[FRACTION].value == 0.55
    assert fixed[mass.own[0]].free


def test_a_fit_with_fixed_nonlinear_parameters_keeps_the_model():
    """:meth:`FittedModel.nonlinear_fixed`: same parameters, the same harmonic-balance
    residuals, fewer free coordinates."""
    d = _model()
    recs = _recordings()
    campaign = make_campaign(d, recs)
    free = [FitParameter(FRACTION, 0.02, 0.95, value=0.4),
            FitParameter(CURVATURE, 1e-3, 3.0, value=0.2),
            FitParameter("large.bending_stiffness_Nm2", 1.0, 4.0)]
    f = fit(d, free, campaign, harmonic_balance=HarmonicBalance(strand_spread=(0.5, 1, 2)),
            options=FitOptions(generations=0, max_polish_evaluations=1, reweight=False,
                               standard_errors=False, paper_error=False),
            cancel=threading.Event())
    g = f.nonlinear_fixed()
    assert g.problem.layout.size == 1
    assert set(g.fitted_values) >= {FRACTION, CURVATURE, "large.bending_stiffness_Nm2"}
    np.testing.assert_allclose(np.concatenate(g.blocks(campaign)),
                               np.concatenate(f.blocks(campaign)), rtol=1e-12)
