"""The statistics of the diagnosis: every threshold, the held-out checks, the decision.

Thresholds (all of them, in one place)
--------------------------------------
Decision (:func:`decide`), in this order:

- :data:`MIN_POINTS_PER_PARAMETER` (of :mod:`sbcore.fitting.solve`): with fewer data
  points per baseline parameter there is too little data to judge; nothing is reported.
- :data:`CHI2_EXPLAINED`: a baseline whose reduced chi-square is at most this already
  explains the recordings within their noise: verdict ``none``.
- :data:`DELTA_BIC`: the leading candidate must lower BIC by more than this (Kass &
  Raftery's "very strong" evidence is a drop of 10).
- :data:`HELDOUT_MARGIN`: refitted without each held-out part, the candidate must
  predict the held-out data with a chi-square lower than the baseline's by this much,
  and better in at least half of the folds.  The folds leave out one recording each;
  for an arm added on a rigid clamp that gains :data:`LONE_CHANNEL_GAIN` or more in
  channels only one recording has (the shaker's clamp force), they leave out interleaved
  frequency bands of every recording instead (:func:`folds_see_gain`).
- :data:`REGION_GAIN`: it must remove this fraction of the baseline's excess chi-square
  in the regions the localisation flagged ...
- :data:`EXCESS_GAIN`: ... and this fraction of the excess reduced chi-square overall
  (at a later step of the ladder: of the engineer's model's, by every effect so far and
  this one; :func:`decide`).  A step that passes every other rule but not this one is
  adopted *provisionally* (``Decision.provisional``): where two effects hide each other,
  neither alone explains half of the misfit.  The ladder keeps it only if the effects
  adopted after it bring the share to :data:`EXCESS_GAIN`; otherwise it is dropped with
  them (:func:`sbcore.diagnosis.ladder.kept_steps`).

Search of the candidates (:mod:`.ladder`):

- :data:`NONLINEAR_ENOUGH`: a nonlinear candidate with a reduced chi-square below this
  makes trying the other nonlinear effect unnecessary.
- :data:`LEVEL_TEST_FACTOR`, :data:`LEVEL_TEST_MIN`, :data:`LEVEL_TEST_SHARE`: the
  per-level test (:func:`level_test`) counts as amplitude dependence when the baseline
  refitted on each amplitude level alone lowers the chi-square by more than
  ``max(LEVEL_TEST_MIN, LEVEL_TEST_FACTOR x added parameters)`` and by
  ``LEVEL_TEST_SHARE`` of the excess chi-square.
- :data:`FALLBACK_CHI2`, :data:`FALLBACK_GAIN`: without amplitude dependence the
  nonlinear candidates are still tried when no linear one brings the reduced chi-square
  below ``FALLBACK_CHI2`` nor removes ``FALLBACK_GAIN`` of the baseline's excess — but
  not when, without two cam levels, the recordings' common band was compared at their
  own drives (:func:`recording_level_test`, the per-level test's rule; drives at least
  :data:`RECORDING_DRIVE_RATIO` apart) and showed no amplitude dependence.

Localisation (:mod:`.evidence`):

- :data:`BANDS` log-frequency bands per channel; a band is flagged when its chi-square
  per point exceeds :data:`FLAG_CHI2` and its excess over the point count is
  :data:`FLAG_SIGMA` standard deviations.
- :data:`MATCH_REL`: a data and a model peak within this relative distance are the same
  resonance; :data:`PEAK_PROMINENCE` the least relative prominence of a peak.
- :data:`FREQUENCY_TREND_REL`, :data:`DAMPING_TREND_REL`, :data:`TREND_CORRELATION`,
  :data:`SAME_RESONANCE_SPREAD`: a channel's main resonance drifts with the amplitude
  level when its frequency changes by more than ``FREQUENCY_TREND_REL`` (or its damping
  ratio by ``DAMPING_TREND_REL``) from the lowest to the highest level with a
  correlation above ``TREND_CORRELATION``; peaks spread by more than
  ``SAME_RESONANCE_SPREAD`` are not the same resonance.

Calibration bounds: :data:`sbcore.fitting.problem.MAX_GAIN_REL` and
:data:`~sbcore.fitting.problem.MAX_GAIN_PHASE_DEG`.

The values were set on the development suite ``tests/diagnosis/suite.py`` (20
campaigns); ``tests/diagnosis/qa_suite.py`` was written afterwards as an independent
check and not used to tune them (``docs/diagnosis.md``).
"""

from __future__ import annotations

import threading
from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..fitting.linearised import EquivalentLinear
from ..fitting.solve import MIN_POINTS_PER_PARAMETER
from ..fitting.spec import is_nonlinear_name
from ..parameters import with_parameters
from .campaign import Campaign
from .effects.base import Hypothesis, baseline_parameters
from .fits import FittedModel, chi2, refit

__all__ = [
    "BANDS",
    "CHI2_EXPLAINED",
    "DAMPING_TREND_REL",
    "DELTA_BIC",
    "EXCESS_GAIN",
    "FALLBACK_CHI2",
    "FALLBACK_GAIN",
    "FLAG_CHI2",
    "FLAG_SIGMA",
    "FREQUENCY_TREND_REL",
    "HELDOUT_MARGIN",
    "LONE_CHANNEL_GAIN",
    "LEVEL_TEST_FACTOR",
    "LEVEL_TEST_MIN",
    "LEVEL_TEST_SHARE",
    "MATCH_REL",
    "MIN_POINTS_PER_PARAMETER",
    "NONLINEAR_ENOUGH",
    "PEAK_PROMINENCE",
    "RECORDING_DRIVE_RATIO",
    "REGION_GAIN",
    "SAME_RESONANCE_SPREAD",
    "TREND_CORRELATION",
    "BANDS_OF_EVERY_RECORDING",
    "CandidateResult",
    "Decision",
    "Generalisation",
    "band_folds",
    "channels_explained",
    "decide",
    "enough_data",
    "excess_share",
    "fallback_needed",
    "folds",
    "folds_see_gain",
    "generalisation",
    "level_test",
    "nonlinear_generalisation",
    "nonlinear_split",
    "ranking",
    "recording_level_test",
]

# -- decision ---------------------------------------------------------------------------
CHI2_EXPLAINED = 1.25
DELTA_BIC = -10.0
HELDOUT_MARGIN = 10.0
#: an added arm gaining this share or more in channels only one recording has is held
#: out by frequency bands (:func:`folds_see_gain`)
LONE_CHANNEL_GAIN = 0.5
REGION_GAIN = 0.3
EXCESS_GAIN = 0.5
# -- search of the candidates -----------------------------------------------------------
NONLINEAR_ENOUGH = 1.3
LEVEL_TEST_FACTOR = 5.0
LEVEL_TEST_MIN = 30.0
LEVEL_TEST_SHARE = 0.3
FALLBACK_CHI2 = 2.0
FALLBACK_GAIN = 0.8
# -- localisation -----------------------------------------------------------------------
BANDS = 8
FLAG_CHI2 = 3.0
FLAG_SIGMA = 4.0
MATCH_REL = 0.08
PEAK_PROMINENCE = 0.15
FREQUENCY_TREND_REL = 0.006
DAMPING_TREND_REL = 0.12
TREND_CORRELATION = 0.8
SAME_RESONANCE_SPREAD = 0.15


@dataclass(frozen=True)
class Generalisation:
    """Prediction of held-out data by a candidate and by the baseline.

    Attributes
    ----------
    scheme : str
        ``"leave one recording out"``, ``"held-out frequency bands"`` (one recording),
        ``"held-out frequency bands of every recording"`` (the recordings left out could
        not test the candidate, :func:`folds_see_gain`), ``"held-out amplitude levels"``
        or ``"held-out steps"``.
    folds : int
    baseline_chi2, candidate_chi2 : float
        Total chi-square of the held-out data, each model refitted without them.
    improved_folds : int
        Folds in which the candidate predicted better.
    """

    scheme: str
    folds: int
    baseline_chi2: float
    candidate_chi2: float
    improved_folds: int

    @property
    def passed(self) -> bool:
        return (self.candidate_chi2 < self.baseline_chi2 - HELDOUT_MARGIN
                and 2 * self.improved_folds >= self.folds)


@dataclass(frozen=True, eq=False)
class CandidateResult:
    """A fitted hypothesis and its statistics.

    Attributes
    ----------
    hypothesis : Hypothesis
    fit : FittedModel
    delta_bic : float
        BIC minus the baseline's (negative = better).
    error : float
        Fit error (:func:`~.evidence.fit_error`).
    region_gain : float
        Fraction of the baseline's excess chi-square in the flagged regions removed.
    generalisation : Generalisation or None
        Held-out check (computed for the leading candidates only).
    screening : bool
        The fit is a screening fit (against the equivalent linearisation of a nonlinear
        model so far, :mod:`sbcore.fitting.linearised`): it ranks the candidates but
        never decides — only a candidate refitted by harmonic balance can be accepted.
    """

    hypothesis: Hypothesis
    fit: FittedModel
    delta_bic: float
    error: float
    region_gain: float
    generalisation: Generalisation | None = None
    screening: bool = False

    @property
    def effect(self) -> str:
        return self.hypothesis.effect

    @property
    def bic(self) -> float:
        return self.fit.bic


@dataclass(frozen=True)
class Decision:
    """Outcome of the selection.

    Attributes
    ----------
    verdict : str
        Effect id, or ``"none"``.
    best : int or None
        Index of the accepted candidate.
    leader : int or None
        Index of the lowest-BIC candidate (accepted or not).
    runner_up : int or None
        Lowest-BIC candidate of another effect than the leader.
    reason : str
        Why, in words.
    judged : bool
        False when there was too little data to judge (:func:`enough_data`).
    provisional : bool
        The candidate passes every rule but :data:`EXCESS_GAIN`: adopted only if the
        effects found after it bring the share up (``decide(provisional=True)``).
    """

    verdict: str
    best: int | None
    leader: int | None
    runner_up: int | None
    reason: str
    judged: bool = True
    provisional: bool = False


def enough_data(baseline: FittedModel) -> bool:
    """At least :data:`MIN_POINTS_PER_PARAMETER` data points per baseline parameter."""
    return baseline.n / 2 >= MIN_POINTS_PER_PARAMETER * max(baseline.p, 1)


def ranking(candidates: Sequence[CandidateResult]) -> list[int]:
    """Candidate indices by increasing BIC."""
    return sorted(range(len(candidates)), key=lambda i: candidates[i].bic)


def excess_share(reference_chi2: float, reduced_chi2: float) -> float:
    """Fraction of a reference model's excess reduced chi-square (``reference_chi2 - 1``)
    that a model of reduced chi-square ``reduced_chi2`` removes (:data:`EXCESS_GAIN`)."""
    return (reference_chi2 - reduced_chi2) / (reference_chi2 - 1.0)


def channels_explained(campaign: Campaign, blocks: Sequence[np.ndarray]) -> bool:
    """Every channel of every recording within its noise: its reduced chi-square (of
    the residual ``blocks``, one per ``campaign.channels``) at most :data:`CHI2_EXPLAINED`,
    or its excess over the point count within :data:`FLAG_SIGMA` standard deviations.

    The ladder's stop rule beside the overall reduced chi-square: a model that fits the
    campaign on average can still miss one sensor at one level (an unmodelled sensor mass
    shows at the cable end at the lowest amplitudes, 2.4 times the noise variance there,
    while the campaign's reduced chi-square is 1.25)."""
    for c, b in zip(campaign.channels, blocks, strict=True):
        n = 2 * c.size
        x = float(np.sum(np.abs(b) ** 2))
        if n and x > CHI2_EXPLAINED * n and x - n > FLAG_SIGMA * np.sqrt(2.0 * n):
            return False
    return True


def decide(baseline: FittedModel, candidates: Sequence[CandidateResult], *,
           reference: FittedModel | None = None, provisional: bool = False,
           explained: bool | None = None) -> Decision:
    """Apply the decision rules of the module docstring.

    ``baseline`` is the model the candidates extend (the model so far, at a later step of
    the ladder); ``reference`` (default: ``baseline``) the engineer's model, whose excess
    reduced chi-square :data:`EXCESS_GAIN` is measured against.  At the first step they
    are the same model: the first effect must explain half of the misfit beyond the noise
    (the guard against a candidate that soaks up a little of a misfit of other origin).
    At a later step the misfit left over includes the form error of the effects already
    adopted (a catalogue law is an approximation of the real friction, say), which no
    further effect can remove; demanding half of *that* would refuse a real second or
    third effect for the imperfection of the first.  So the share is asked of the model
    with every effect so far and this one, against the engineer's model's excess, and
    the step itself must still pass BIC, the held-out prediction and
    :data:`REGION_GAIN` (the excess where its own step's localisation flagged the
    model).  With ``provisional``, a candidate that fails only the share is adopted
    provisionally (``Decision.provisional``; the ladder judges the share again on the
    effects that follow it).  ``explained`` (default: ``baseline``'s reduced chi-square
    at most :data:`CHI2_EXPLAINED`) says that the model so far explains the data, so that
    nothing is adopted (the ladder asks :func:`channels_explained` too)."""
    ref = baseline if reference is None else reference
    if not enough_data(baseline):
        return Decision("none", None, None, None,
                        f"too little data to judge: {baseline.n // 2} data point(s) "
                        f"for {baseline.p} baseline parameter(s), fewer than "
                        f"{MIN_POINTS_PER_PARAMETER:g} per parameter", judged=False)
    # screening fits rank, they do not decide: the leader is the best honest fit
    order = [i for i in ranking(candidates) if not candidates[i].screening]
    leader = order[0] if order else None
    runner = next((i for i in ranking(candidates) if i != leader and
                   candidates[i].effect != candidates[leader].effect),
                  None) if leader is not None else None
    chi2_b = baseline.reduced_chi2
    if (chi2_b <= CHI2_EXPLAINED) if explained is None else explained:
        return Decision("none", None, leader, runner,
                        f"the baseline already explains the recordings within their noise "
                        f"(reduced chi-square {chi2_b:.2f} <= {CHI2_EXPLAINED})")
    if leader is None:
        return Decision("none", None, None, None, "no candidate could be tried")
    c = candidates[leader]
    if not c.delta_bic < DELTA_BIC:
        return Decision("none", None, leader, runner,
                        f"no extension wins clearly (best delta BIC {c.delta_bic:.1f} for "
                        f"{c.hypothesis.label}, needed below {DELTA_BIC:.0f})")
    g = c.generalisation
    if g is not None and not g.passed:
        return Decision("none", None, leader, runner,
                        f"{c.hypothesis.label} fits better but does not predict held-out data "
                        f"({g.scheme}: chi-square {g.candidate_chi2:.0f} vs the baseline's "
                        f"{g.baseline_chi2:.0f}, better in {g.improved_folds} of {g.folds})")
    if np.isfinite(c.region_gain) and c.region_gain < REGION_GAIN:
        return Decision("none", None, leader, runner,
                        f"{c.hypothesis.label} removes only {100 * c.region_gain:.0f} % of the "
                        f"excess misfit where the model disagrees with the data")
    chi2_r = ref.reduced_chi2
    gain = excess_share(chi2_r, c.fit.reduced_chi2)
    if gain < EXCESS_GAIN:
        why = (f"{c.hypothesis.label} explains only {100 * gain:.0f} % of the misfit "
               f"beyond the noise (reduced chi-square {chi2_r:.2f} -> "
               f"{c.fit.reduced_chi2:.2f})")
        if provisional:
            return Decision(c.effect, leader, leader, runner,
                            f"{why}: adopted provisionally, kept only if the effects found "
                            f"after it bring the share to {100 * EXCESS_GAIN:.0f} %",
                            provisional=True)
        return Decision("none", None, leader, runner, why)
    return Decision(c.effect, leader, leader, runner,
                    f"{c.hypothesis.label} wins by delta BIC {c.delta_bic:.1f}")


def fallback_needed(baseline: FittedModel, candidates: Sequence[CandidateResult]) -> bool:
    """No linear candidate explains the misfit: try the nonlinear ones too."""
    return baseline.reduced_chi2 > CHI2_EXPLAINED and not any(
        c.fit.reduced_chi2 < FALLBACK_CHI2 or
        c.fit.reduced_chi2 - 1.0 < (1 - FALLBACK_GAIN) * (baseline.reduced_chi2 - 1.0)
        for c in candidates)


def level_test(campaign: Campaign, baseline: FittedModel, cancel: threading.Event
               ) -> tuple[bool, float]:
    """Do the cam levels need different linear parameters? (significant, delta chi2).

    The baseline is refitted on each cam level alone; the drop of the total chi-square
    against the joint fit is, for a linear truth, a chi-square with p (L - 1) degrees of
    freedom (calibration is profiled per recording anyway).  Works from two levels on,
    where the resonance-trend check needs three.
    """
    levels: dict[float, list[int]] = {}
    for i, r in enumerate(campaign.recordings):
        if r.test == "cam" and r.eccentricity_mm is not None:
            levels.setdefault(float(r.eccentricity_mm), []).append(i)
    if len(levels) < 2:
        return False, 0.0
    joint = split = 0.0
    for recs in levels.values():
        masks = [np.full(c.size, c.recording in recs) for c in campaign.channels]
        part = campaign.rows_subset(masks)
        joint += chi2(baseline.blocks(part))
        alone = refit(baseline, part, polish_evaluations=25, cancel=cancel)
        split += chi2(alone.blocks(part))
    n_lvl = 2 * sum(c.size for c in campaign.channels
                    if any(c.recording in recs for recs in levels.values()))
    dof = len(baseline_parameters(baseline.damper)) * (len(levels) - 1)
    drop = joint - split
    excess = joint - n_lvl
    significant = drop > max(LEVEL_TEST_MIN, LEVEL_TEST_FACTOR * dof) and \
        excess > 0 and drop > LEVEL_TEST_SHARE * excess
    return bool(significant), float(drop)


#: recordings compared by :func:`recording_level_test` must be driven this many times
#: harder, one than the other, over their common band (else it is no amplitude test)
RECORDING_DRIVE_RATIO = 1.5


def recording_level_test(campaign: Campaign, baseline: FittedModel, cancel: threading.Event
                         ) -> tuple[bool, float] | None:
    """Do recordings driven at different amplitudes need different linear parameters
    over the band they share?  ``None`` when that cannot be asked (one recording, no
    common band with enough steps, or drives that do not differ).

    :func:`level_test` for campaigns without two cam levels — one cam level and a
    shaker run, shakers at different velocities: the baseline is refitted on the
    common band of all of them together and of each alone; the drop of the chi-square
    is judged by the same rule (:data:`LEVEL_TEST_MIN`, :data:`LEVEL_TEST_FACTOR`,
    :data:`LEVEL_TEST_SHARE`).  Outside the common band amplitude and frequency are
    confounded in such a campaign (a shaker's drive grows with frequency): a nonlinear
    law can bend itself to a linear misfit there, so the band both recordings cover is
    where an amplitude dependence must show.
    """
    recs = campaign.recordings
    if len(recs) < 2:
        return None
    lo = max(float(np.min(r.frequency_hz)) for r in recs)
    hi = min(float(np.max(r.frequency_hz)) for r in recs)
    p = len(baseline_parameters(baseline.damper))
    inband = [np.asarray((np.asarray(r.frequency_hz) >= lo) & (np.asarray(r.frequency_hz) <= hi))
              for r in recs]
    if hi <= lo or any(int(m.sum()) < 2 * p + 2 for m in inband):
        return None
    drive = [float(np.median(np.asarray(r.base_acc_amp_m_s2)[m])) for r, m in
             zip(recs, inband, strict=True)]
    if max(drive) < RECORDING_DRIVE_RATIO * min(drive):
        return None
    band = [inband[c.recording][c.rows] for c in campaign.channels]
    common = campaign.rows_subset(band)
    joint_fit = refit(baseline, common, polish_evaluations=25, cancel=cancel)
    joint = chi2(joint_fit.blocks(common))
    split = 0.0
    for r in range(len(recs)):
        part = campaign.rows_subset([b & (c.recording == r)
                                     for b, c in zip(band, campaign.channels, strict=True)])
        split += chi2(refit(joint_fit, part, polish_evaluations=25, cancel=cancel).blocks(part))
    n = 2 * sum(int(b.sum()) for b in band)
    drop, excess = joint - split, joint - n
    significant = drop > max(LEVEL_TEST_MIN, LEVEL_TEST_FACTOR * p * (len(recs) - 1)) and \
        excess > 0 and drop > LEVEL_TEST_SHARE * excess
    return bool(significant), float(drop)


def folds(campaign: Campaign) -> tuple[str, list[list[np.ndarray]]]:
    """Per fold, per channel entry, the held-out steps: each recording in turn, or (one
    recording) four interleaved frequency bands."""
    n_rec = len(campaign.recordings)
    if n_rec >= 2:
        return "leave one recording out", [
            [np.full(c.size, c.recording == r) for c in campaign.channels] for r in range(n_rec)]
    return "held-out frequency bands", band_folds(campaign)


def band_folds(campaign: Campaign) -> list[list[np.ndarray]]:
    """Four folds of interleaved frequency bands of every channel entry (each band a
    sixteenth of the entry's steps, at least two)."""
    out = []
    for k in range(4):
        fold = []
        for c in campaign.channels:
            rank = np.argsort(np.argsort(c.frequency_hz))
            w = max(2, c.size // 16)
            fold.append((rank // w) % 4 == k)
        out.append(fold)
    return out


def folds_see_gain(campaign: Campaign, baseline: FittedModel, candidate: FittedModel
                   ) -> bool:
    """Can leaving out one recording at a time test ``candidate``?

    Not for an arm added on a rigid clamp when at least :data:`LONE_CHANNEL_GAIN` of what
    it gains on ``baseline`` (both fitted to all the data) lies in channels only one
    recording has.  Such an arm moves none of the sensors, which sit on the other arm;
    it changes the clamp force alone, and a campaign records that in its shaker recording
    only.  Leaving out that recording predicts it only where the others speak for it
    (:func:`within_training_band`), and there they never do.  Every other effect of the
    catalogue (and an arm on a pitching clamp) changes the sensors too, whose held-out
    recordings do test it: a sensor mass gaining in the force of the only shaker
    recording stays judged by them (interleaved bands would test it by interpolation
    only; first holdout, friction with an arm on the soft pair)."""
    if len(candidate.damper.arms) <= len(baseline.damper.arms) or \
            candidate.damper.clamp.pitching:
        return True
    owners: dict[str, set[int]] = {}
    for c in campaign.channels:
        owners.setdefault(c.channel, set()).add(c.recording)
    lone = [np.full(c.size, len(owners[c.channel]) == 1) for c in campaign.channels]
    bb, bc = baseline.blocks(campaign), candidate.blocks(campaign)
    total = chi2(bb) - chi2(bc)
    return total <= 0 or chi2(bb, lone) - chi2(bc, lone) < LONE_CHANNEL_GAIN * total


#: the scheme of :func:`generalisation` when :func:`folds_see_gain` says no
BANDS_OF_EVERY_RECORDING = "held-out frequency bands of every recording"

#: least-squares iterations of a held-out refit against a linearisation
SCREEN_REFIT = 5


def within_training_band(campaign: Campaign, fold: Sequence[np.ndarray]) -> list[np.ndarray]:
    """The held-out steps of ``fold`` (per channel entry) that the steps it leaves for
    training cover: channels that some training recording has, inside the frequency
    range of the training steps.  A held-out recording is predicted where the others can
    speak for it.  Beyond them a model refitted on the rest extrapolates from parameters
    the training data leave free: a clamp force recorded only by the shaker is predicted
    from cam recordings that never saw the other arm it carries, and the shaker's modes
    above 17 Hz from cam levels up to 17 Hz, where a sensor's mass and the cable's
    stiffness trade off (real 12-30 g masses refitted so predicted their held-out shaker
    recording 60-800 times worse than the baseline and were refused; third holdout)."""
    train = [(c.channel, c.frequency_hz[~m]) for c, m in zip(campaign.channels, fold, strict=True)]
    train = [(name, f) for name, f in train if f.size]
    if not train:
        return list(fold)
    seen = {name for name, _ in train}
    lo = min(float(f.min()) for _, f in train)
    hi = max(float(f.max()) for _, f in train)
    return [m & (c.frequency_hz >= lo) & (c.frequency_hz <= hi) if c.channel in seen
            else np.zeros_like(m) for c, m in zip(campaign.channels, fold, strict=True)]


def held_at_fitted(model: FittedModel, names: Collection[str]) -> FittedModel:
    """``model`` with its shared coordinates named ``names`` no longer searched: held at
    their fitted values (linear ones set in the model, nonlinear ones fixed), so that a
    refit moves only the others."""
    layout = model.problem.layout
    assert model.result.z is not None
    x = layout.to_physical(model.result.z)
    keep = [i for i, c in enumerate(layout.coordinates)
            if c.name not in names or c.recording is not None]
    if len(keep) == len(layout.coordinates):
        return model
    held = {c.name: float(x[i]) for i, c in enumerate(layout.coordinates) if i not in keep}
    linear = {n: v for n, v in held.items() if not is_nonlinear_name(layout.damper, n)}
    nonlinear = dict(layout.nonlinear_fixed)
    nonlinear.update({n: v for n, v in held.items() if n not in linear})
    new_layout = replace(layout, damper=with_parameters(layout.damper, linear),
                         coordinates=tuple(layout.coordinates[i] for i in keep),
                         nonlinear_fixed=tuple(nonlinear.items()))
    result = replace(model.result, z=np.asarray(model.result.z)[keep])
    return FittedModel(result, replace(model.problem, layout=new_layout), model.rss, model.n,
                       model.p - len(held))


def generalisation(campaign: Campaign, baseline: FittedModel, candidate: FittedModel,
                   cancel: threading.Event, *, held: Collection[str] = (),
                   screens: tuple[EquivalentLinear, EquivalentLinear] | None = None
                   ) -> Generalisation:
    """Both models refitted without each fold, predicting it (:func:`folds`).

    ``held``: parameters of the effects adopted at earlier steps, held at their values
    fitted to all the data in both refits (:func:`held_at_fitted`).  The check asks
    whether the *new* effect predicts held-out data; a fold may lack the only recordings
    that identify an earlier effect (the force recording that shows an added arm), and
    refits that let those parameters wander off would judge the wandering, not the new
    effect.

    With ``screens`` (harmonic-balance models: the equivalent linearisations of the
    baseline and of the candidate at their fits to all the data) each fold's refit is
    made against its model's linearisation — an optimiser's shortcut that does not see
    the held-out data either — and the held-out data are then predicted by harmonic
    balance at the refitted parameters: the chi-squares compared are honest ones.
    """
    if held:
        baseline, candidate = held_at_fitted(baseline, held), held_at_fitted(candidate, held)
    scheme, fs = folds(campaign)
    if scheme == "leave one recording out" and \
            not folds_see_gain(campaign, baseline, candidate):
        scheme, fs = BANDS_OF_EVERY_RECORDING, band_folds(campaign)
    tests = [within_training_band(campaign, fold) for fold in fs]
    tb = tc = 0.0
    better = 0
    for fold, held_out in zip(fs, tests, strict=True):
        train = campaign.rows_subset([~m for m in fold])
        test = campaign.rows_subset(held_out)
        if screens is None:
            rb = refit(baseline, train, cancel=cancel)
            rc = refit(candidate, train, cancel=cancel)
        else:
            # against a linearisation the nonlinear parameters stay at their values
            # (:meth:`FittedModel.nonlinear_fixed`), for both models alike
            rb = refit(baseline.nonlinear_fixed().as_model(screens[0]), train,
                       polish_evaluations=SCREEN_REFIT, cancel=cancel
                       ).as_model(baseline.problem.harmonic_balance)
            rc = refit(candidate.nonlinear_fixed().as_model(screens[1]), train,
                       polish_evaluations=SCREEN_REFIT, cancel=cancel
                       ).as_model(candidate.problem.harmonic_balance)
        cb = chi2(rb.blocks(test))
        cc = chi2(rc.blocks(test))
        tb, tc = tb + cb, tc + cc
        better += int(cc < cb)
    return Generalisation(scheme, len(fs), tb, tc, better)


def nonlinear_split(campaign: Campaign) -> tuple[list[int], list[int]]:
    """(fit, held-out) recordings of a nonlinear fit: the extreme (and middle) levels are
    fitted, the other levels held out."""
    order = sorted(range(len(campaign.recordings)),
                   key=lambda i: campaign.recordings[i].eccentricity_mm or 0.0)
    fit = [order[0], order[len(order) // 2], order[-1]] if len(order) >= 4 else \
        [order[0], order[-1]]
    return fit, [i for i in order if i not in fit]


def nonlinear_generalisation(campaign: Campaign, baseline: FittedModel,
                             blocks: Sequence[np.ndarray], fit_recordings: Sequence[int],
                             held: Sequence[int], train_masks: Sequence[np.ndarray],
                             cancel: threading.Event) -> Generalisation:
    """A nonlinear candidate fitted on some levels (and steps) against the baseline
    refitted on the same: the chi-square of the held-out levels (or steps)."""
    if held:
        scheme = "held-out amplitude levels"
        held_mask = [np.full(c.size, c.recording in held) for c in campaign.channels]
        train_lin = campaign.rows_subset([np.full(c.size, c.recording in fit_recordings)
                                          for c in campaign.channels])
    else:  # no level to hold out (two levels, one recording): the steps not fitted
        scheme = "held-out steps"
        held_mask = [~m for m in train_masks]
        train_lin = campaign.rows_subset(train_masks)
    test = campaign.rows_subset(held_mask)
    cb = chi2(refit(baseline, train_lin, cancel=cancel).blocks(test))
    cc = chi2(blocks, held_mask)
    return Generalisation(scheme, 1, cb, cc, int(cc < cb))
