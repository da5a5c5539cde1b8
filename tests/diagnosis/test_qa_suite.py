"""The diagnosis on a selection of the independent QA suite (tests/diagnosis/qa_suite.py).

The QA campaigns were not used to tune the diagnosis: other geometries, noise, magnitudes
and nonlinear laws than the candidates'.  Checked: the verdict, no false alarm on a null
campaign, the best model's misfit beyond the noise at most half the baseline's, and the
identified sensor mass / clamp stiffness within 35 % of the truth.  The whole QA suite
runs in ``benchmarks/qa_diagnosis.py``.
"""

from __future__ import annotations

import pytest

from sbcore.diagnosis import diagnose

from .qa_suite import QA_CASES, TEST_SELECTION, QACase

_SELECTED = [c for c in QA_CASES if c.name in TEST_SELECTION]


def test_selection_is_representative() -> None:
    assert len(_SELECTED) == len(TEST_SELECTION)
    assert {c.expected for c in _SELECTED} >= {"none", "sensor_mass", "clamp_compliance",
                                                "damping_law", "missing_arm",
                                                "friction_hysteresis", "cubic_stiffness"}
    assert {c.rig for c in _SELECTED} == {"cam", "shaker", "mixed"}


@pytest.mark.slow
@pytest.mark.parametrize("case", [pytest.param(c, id=c.name) for c in _SELECTED])
def test_qa_verdict(case: QACase) -> None:
    d = diagnose(case.model, case.recordings(), seed=1)
    if case.expected == "none":
        assert d.verdict == "none", d.explanation  # never a false alarm
        assert d.best is None
        return
    assert d.verdict == case.expected, d.explanation
    assert list(d.effects) == [case.expected], d.explanation  # one effect, nothing extra
    assert d.best is not None
    excess_baseline = d.baseline.reduced_chi2 - 1.0
    excess_best = max(d.best.fit.reduced_chi2 - 1.0, 0.0)
    assert excess_best <= 0.5 * excess_baseline
    assert d.best.error < d.baseline_error
    for key, truth in case.recover:
        value = d.best.fit.values[d.best.hypothesis.report_keys[key]]
        assert abs(value - truth) <= 0.35 * truth, (key, value, truth)
