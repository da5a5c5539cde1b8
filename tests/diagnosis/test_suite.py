"""The diagnosis of every synthetic campaign of the suite gives the hidden effect (or none).

Each campaign is simulated by the truth simulator; the verdict, the improvement of the
best model and the recovered sensor masses / clamp stiffnesses are checked.  The
nonlinear (harmonic-balance) campaigns are marked slow but run in CI.
"""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.diagnosis import diagnose

from .suite import CASES, Case

_NONLINEAR = {"friction_hysteresis", "cubic_stiffness"}


def _param(case: Case) -> object:
    marks = [pytest.mark.slow] if case.expected in _NONLINEAR else []
    return pytest.param(case, id=case.name, marks=marks)


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_verdict(case: Case) -> None:
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.verdict == case.expected, d.explanation
    if case.expected == "none":
        assert d.best is None
        assert d.decision.best is None
        return
    assert d.best is not None and d.best.effect == case.expected
    # the best model's misfit beyond the noise is at most half the baseline's
    excess_baseline = d.baseline.reduced_chi2 - 1.0
    excess_best = max(d.best.fit.reduced_chi2 - 1.0, 0.0)
    assert excess_best <= 0.5 * excess_baseline
    assert d.best.error < d.baseline_error
    assert d.best.generalisation is not None and d.best.generalisation.passed
    for key, truth in case.recover:
        value = d.best.fit.values[d.best.hypothesis.report_keys[key]]
        assert abs(value - truth) <= 0.35 * truth, (key, value, truth)
    # the report carries the catalogue's required keys
    report = d.to_dict()
    required = {"damping_law": {"law"}, "sensor_mass": {"sensor", "mass_kg"},
                "clamp_compliance": {"rotational_stiffness_Nm_per_rad"},
                "missing_arm": {"mass_kg", "length_m"}}.get(case.expected, set())
    assert required <= set(report["best"]["parameters"])
    assert report["effects"][0]["effect"] == case.expected
    assert required <= set(report["effects"][0]["parameters"])
    assert np.isfinite(report["best"]["bic"]) and report["best"]["bic"] < report["baseline"]["bic"]
