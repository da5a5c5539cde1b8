"""Step-by-step diagnosis on a selection of the independent ladder suite (issue 10).

Checked on campaigns simulated by the ladder suite's own simulator and error models
(tests/diagnosis/ladder_suite.py, not used to tune the diagnosis): two effects at once are
both named and nothing else; a one-channel measurement-chain artefact is never claimed
as structural physics — the verdict is ``unexplained`` with a region on that channel and
band; a null under other measurement errors than the diagnosis assumes stays ``none``.
The whole suite runs in ``benchmarks/ladder_diagnosis.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sbcore.diagnosis import diagnose
from sbcore.diagnosis.decide import CHI2_EXPLAINED

from .ladder_suite import CASES, TEST_SELECTION, LadderCase, score

_SELECTED = [c for c in CASES if c.name in TEST_SELECTION]
#: recordings of the selected campaigns that take minutes to simulate (exact time
#: integration of friction), as the suite's own cache writes them: a folder per campaign
#: named by the digest of everything that defines its recordings (LadderCase.key), so a
#: changed campaign is simulated afresh
CACHE = Path(__file__).resolve().parent / "ladder_cache"


def _recordings(case: LadderCase):
    cached = (CACHE / f"{case.name}-{case.key()}").is_dir()
    return case.recordings(CACHE if cached else None)


def test_selection_exists() -> None:
    assert len(_SELECTED) == len(TEST_SELECTION)


@pytest.mark.slow
@pytest.mark.parametrize("case", [pytest.param(c, id=c.name) for c in _SELECTED])
def test_ladder_verdict(case: LadderCase) -> None:
    d = diagnose(case.model, _recordings(case), seed=1)
    report = d.to_dict()
    s = score(case, report)
    assert s.correct, (s, d.headline, [u.description for u in d.unexplained[:3]])
    assert report["format"] == "sbcore-diagnosis/2"
    assert [e["effect"] for e in report["effects"]] == list(d.effects)
    if case.expect.effects:
        # each step lowers the error; the final model is far closer than the baseline
        errors = [d.baseline_error] + [st.error_after for st in d.steps]
        assert all(b > a for b, a in zip(errors[:-1], errors[1:], strict=True))
        assert d.final_error < 0.5 * d.baseline_error
        assert d.best_model == d.steps[-1].model
    if case.kind == "demo":  # the noise floor, and the concealed values
        assert d.final.reduced_chi2 <= CHI2_EXPLAINED
        v = d.final.fitted_values
        assert v["acc2.mass_kg"] == pytest.approx(0.015, rel=0.3)
        assert v["other.mass_kg"] == pytest.approx(0.55, rel=0.1)
    if case.expect.unexplained:
        assert not d.effects and d.unexplained
        assert "measurement chain" in d.unexplained[0].description or case.kind != "artefact"
