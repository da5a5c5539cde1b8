"""The diagnosis job: noise, baseline, localisation, candidates, held-out checks, verdict.

:class:`Diagnoser` is the iterable job (``for progress in job: ...``, then
``job.result``; :meth:`Diagnoser.stop` cancels between model evaluations), so that the
GUI can run it on a worker thread; :func:`diagnose` runs it to the end.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from ..model import Damper
from ..quality import ChannelNoise, residual_noise
from ..recordings import SteppedSine
from . import effects
from .campaign import CalibratedEvaluator, Campaign, make_campaign
from .effects.base import Hypothesis
from .estimate import (
    Cancelled,
    FitOutcome,
    baseline_parameters,
    channel_blocks,
    fit_extended,
    fit_model,
    model_channels,
    refit,
)
from .localise import Localisation, localise
from .select import CandidateResult, Decision, Generalisation, decide, ranking

#: a nonlinear candidate this close to the noise makes trying the other one unnecessary
NONLINEAR_ENOUGH = 1.3
#: per-level test: the baseline refitted on each amplitude level alone must lower the
#: chi-square by more than this many times its added parameters (and by
#: :data:`LEVEL_TEST_SHARE` of the excess chi-square) to count as amplitude dependence
LEVEL_TEST_FACTOR = 5.0
LEVEL_TEST_MIN = 30.0
LEVEL_TEST_SHARE = 0.3
#: the nonlinear candidates are also tried (without amplitude levels to compare, e.g. a
#: single shaker recording) when no linear candidate brings the reduced chi-square below
#: this, nor removes :data:`FALLBACK_GAIN` of the baseline's excess
FALLBACK_CHI2 = 2.0
FALLBACK_GAIN = 0.8

__all__ = ["Diagnoser", "Diagnosis", "DiagnosisOptions", "DiagnosisProgress", "diagnose",
           "diagnose_iter", "fit_error"]


@dataclass(frozen=True)
class DiagnosisOptions:
    """Settings of a diagnosis.

    Parameters
    ----------
    population, generations : int
        GA size of each linear fit (seeded from the baseline and the effect's starts).
    nonlinear : bool
        Try the harmonic-balance effects (friction, cubic stiffness) when the recordings
        show amplitude dependence.
    calibration : bool
        Profile out a bounded calibration factor per channel (:mod:`.campaign`).
    """

    population: int = 20
    generations: int = 15
    nonlinear: bool = True
    calibration: bool = True


@dataclass(frozen=True)
class DiagnosisProgress:
    """Progress of a running diagnosis.

    Attributes
    ----------
    stage : str
        ``"noise"``, ``"baseline"``, ``"localise"``, ``"candidate"``, ``"holdout"``,
        ``"done"``.
    fraction : float
        Rough fraction of the work done, 0..1.
    message : str
        What is happening, in words.
    """

    stage: str
    fraction: float
    message: str


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """The outcome of a diagnosis.

    Attributes
    ----------
    verdict : str
        Effect id of the catalogue, or ``"none"``.
    baseline : FitOutcome
        The model fitted with its default free parameters.
    baseline_error : float
        Its fit error (:func:`fit_error`).
    candidates : tuple of CandidateResult
        Every extension tried, in the order tried.
    best : CandidateResult or None
        The accepted extension (``None`` for ``none``).
    decision : Decision
    localisation : Localisation
    campaign : Campaign
    explanation : str
        Plain words for the engineer.
    baseline_curves, best_curves : tuple of mapping
        Per recording, channel -> complex model response per unit base acceleration
        (``best_curves`` is the baseline's when the verdict is ``none``).
    timings_s : mapping str -> float
        Wall time per stage [s].
    seed : int
    cancelled : bool
    """

    verdict: str
    baseline: FitOutcome
    baseline_error: float
    candidates: tuple[CandidateResult, ...]
    best: CandidateResult | None
    decision: Decision
    localisation: Localisation
    campaign: Campaign
    explanation: str
    baseline_curves: tuple[Mapping[str, np.ndarray], ...]
    best_curves: tuple[Mapping[str, np.ndarray], ...]
    timings_s: Mapping[str, float] = field(default_factory=dict)
    seed: int = 0
    cancelled: bool = False

    @property
    def best_model(self) -> Damper:
        """The model to adopt: the accepted extension's (with the nonlinear elements it
        found, if any), else the fitted baseline."""
        if self.best is None:
            return self.baseline.damper
        return self.best.hypothesis.extended_model(self.best.fit.damper, self.best.fit.values)

    def to_dict(self) -> dict[str, object]:
        """The ``sbcore-diagnosis/1`` report (spec/formats.md section 3)."""
        from .report import report_dict

        return report_dict(self)

    def write(self, report: str, curves: str | None = None) -> None:
        """Write REPORT.json (and CURVES.csv) atomically."""
        from .report import write_curves, write_report

        write_report(self, report)
        if curves is not None:
            write_curves(self, curves)


def fit_error(model: Sequence[Mapping[str, np.ndarray]], campaign: Campaign) -> float:
    """RMS over all points and channels of ``|model - data| / |data|`` (complex)."""
    acc, n = 0.0, 0
    for c in campaign.channels:
        m = model[c.recording][c.channel][c.rows]
        e = np.abs(m - c.data) / np.abs(c.data)
        acc += float(np.sum(e * e))
        n += e.size
    return float(np.sqrt(acc / max(n, 1)))


def _raw(model: Sequence[Mapping[str, np.ndarray]], campaign: Campaign) -> list[np.ndarray]:
    out = []
    for c in campaign.channels:
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.log(model[c.recording][c.channel][c.rows] / c.data)
        out.append(np.where(np.isfinite(z), z, 0.0))
    return out


def _chi2(blocks: Sequence[np.ndarray], masks: Sequence[np.ndarray] | None = None) -> float:
    if masks is None:
        return float(sum(np.sum(np.abs(b) ** 2) for b in blocks))
    return float(sum(np.sum(np.abs(b[m]) ** 2) for b, m in zip(blocks, masks, strict=True)))


def _refined_noise(campaign: Campaign, raw: Sequence[np.ndarray]) -> list[ChannelNoise]:
    """Noise re-estimated from the baseline residuals' second differences (per group).

    The baseline removes the resonances' curvature that biases the raw estimate upward;
    where the baseline misfits, its residuals are not smooth and the raw estimate is kept.
    """
    out: list[ChannelNoise] = list(campaign.noise)
    for members in campaign.groups().values():
        est = residual_noise([campaign.channels[i].frequency_hz for i in members],
                             [raw[i] for i in members])
        for i in members:
            first = campaign.noise[i]
            # the smaller of the two (a misfitting baseline inflates the residual estimate),
            # never below half the raw estimate (a safety against a degenerate residual)
            out[i] = ChannelNoise(
                float(np.clip(est.magnitude_rel, 0.5 * first.magnitude_rel, first.magnitude_rel)),
                float(np.clip(est.phase_rad, 0.5 * first.phase_rad, first.phase_rad)), est.points)
    return out


class Diagnoser:
    """A diagnosis as an iterable job.

    Parameters
    ----------
    damper : Damper
        The engineer's model.
    recordings : sequence of SteppedSine
        The campaign (cam levels and/or shaker recordings).
    seed : int, optional
        Random seed of the GA fits (default 0; the same seed reproduces the diagnosis).
    options : DiagnosisOptions
    """

    def __init__(self, damper: Damper, recordings: Sequence[SteppedSine], *,
                 seed: int | None = None, options: DiagnosisOptions = DiagnosisOptions()
                 ) -> None:
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                                 or seed < 0):
            raise InputError(f"seed must be a non-negative integer, got {seed!r}")
        self.damper = damper
        self.recordings = tuple(recordings)
        if not self.recordings:
            raise InputError("no recordings to diagnose")
        self.seed = int(seed or 0)
        self.options = options
        if damper.nonlinear:
            # a model that already carries nonlinear elements is solved with them
            from ..fitting.nonlinear import HarmonicBalanceEvaluator as ModelHarmonicBalance

            self.evaluator = CalibratedEvaluator(ModelHarmonicBalance(), enabled=options.calibration)
        else:
            self.evaluator = CalibratedEvaluator(enabled=options.calibration)
        self._stop = False
        self._result: Diagnosis | None = None

    def stop(self) -> None:
        """Cancel soon (thread-safe: it only sets a flag)."""
        self._stop = True

    @property
    def outcome(self) -> Diagnosis | None:
        """The diagnosis once finished, ``None`` while running or after a cancel."""
        return self._result

    @property
    def result(self) -> Diagnosis:
        if self._result is None:
            raise RuntimeError("the diagnosis has not finished; iterate it first")
        return self._result

    def _stopped(self) -> bool:
        return self._stop

    # -- steps -------------------------------------------------------------------------
    def _fit(self, h: Hypothesis, campaign: Campaign) -> FitOutcome:
        o = self.options
        ev = h.evaluator if h.evaluator is not None else self.evaluator
        return fit_model(h.damper, h.free, campaign, ev, starts=h.starts, extra_p=h.extra_p,
                         seed=self.seed, population=max(o.population, len(h.starts) + 4),
                         generations=o.generations, should_stop=self._stopped)

    def _level_test(self, campaign: Campaign, baseline: FitOutcome) -> tuple[bool, float]:
        """Do the cam levels need different linear parameters? (significant, delta chi2).

        The baseline is refitted on each cam level alone; the drop of the total
        chi-square against the joint fit is, for a linear truth, a chi-square with
        p (L - 1) degrees of freedom (calibration is profiled per recording anyway).
        Works from two levels on, where the resonance-trend check needs three.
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
            joint += _chi2(channel_blocks(model_channels(baseline.damper, part, self.evaluator),
                                          part))
            r = refit(baseline, part, self.evaluator, polish_evaluations=25)
            split += _chi2(channel_blocks(model_channels(r.damper, part, self.evaluator), part))
        n_lvl = 2 * sum(c.size for c in campaign.channels
                        if any(c.recording in recs for recs in levels.values()))
        dof = len(baseline_parameters(baseline.damper)) * (len(levels) - 1)
        drop = joint - split
        excess = joint - n_lvl
        significant = drop > max(LEVEL_TEST_MIN, LEVEL_TEST_FACTOR * dof) and \
            excess > 0 and drop > LEVEL_TEST_SHARE * excess
        return bool(significant), float(drop)

    def _nonlinear_split(self, campaign: Campaign) -> tuple[list[int], list[int]]:
        """(fit, held-out) recordings of a nonlinear fit: extreme (and middle) levels are
        fitted, the other levels held out."""
        order = sorted(range(len(campaign.recordings)),
                       key=lambda i: campaign.recordings[i].eccentricity_mm or 0.0)
        if len(order) >= 4:
            fit = [order[0], order[len(order) // 2], order[-1]]
        else:
            fit = [order[0], order[-1]]
        return fit, [i for i in order if i not in fit]

    def _fit_nonlinear(self, h: Hypothesis, campaign: Campaign, baseline: FitOutcome
                       ) -> tuple[FitOutcome, list[dict[str, np.ndarray]], Generalisation]:
        fit_recs, held = self._nonlinear_split(campaign)
        masks = []
        for c in campaign.channels:
            rank = np.argsort(np.argsort(c.frequency_hz))
            masks.append((rank % 3 == 0) & (c.recording in fit_recs))
        train = campaign.rows_subset(masks)
        assert h.make_evaluator is not None
        fit = fit_extended(h.damper, h.free, h.extra, h.make_evaluator, train,
                           starts=h.starts, seed=self.seed, population=8, generations=2,
                           polish_evaluations=5, should_stop=self._stopped)
        assert fit.evaluator is not None
        curves = model_channels(fit.damper, campaign, fit.evaluator)
        blocks = channel_blocks(curves, campaign)
        rss = _chi2(blocks)
        full = replace(fit, rss=rss, n=campaign.n_residuals)
        if held:
            scheme = "held-out amplitude levels"
            held_mask = [np.full(c.size, c.recording in held) for c in campaign.channels]
            train_lin = campaign.rows_subset([np.full(c.size, c.recording in fit_recs)
                                              for c in campaign.channels])
        else:  # no level to hold out (two levels, one recording): the steps not fitted
            scheme = "held-out steps"
            held_mask = [~m for m in masks]
            train_lin = train
        test = campaign.rows_subset(held_mask)
        rb = refit(baseline, train_lin, self.evaluator)
        cb = _chi2(channel_blocks(model_channels(rb.damper, test, self.evaluator), test))
        cc = _chi2(blocks, held_mask)
        g = Generalisation(scheme, 1, cb, cc, int(cc < cb))
        return full, curves, g

    def _folds(self, campaign: Campaign) -> tuple[str, list[list[np.ndarray]]]:
        """Per fold, per channel entry, the held-out steps."""
        n_rec = len(campaign.recordings)
        if n_rec >= 2:
            folds = [[np.full(c.size, c.recording == r) for c in campaign.channels]
                     for r in range(n_rec)]
            return "leave one recording out", folds
        folds = []
        for k in range(4):
            fold = []
            for c in campaign.channels:
                rank = np.argsort(np.argsort(c.frequency_hz))
                w = max(2, c.size // 16)
                fold.append((rank // w) % 4 == k)
            folds.append(fold)
        return "held-out frequency bands", folds

    def _generalisation(self, campaign: Campaign, baseline: FitOutcome, cand: FitOutcome,
                        h: Hypothesis) -> Generalisation:
        scheme, folds = self._folds(campaign)
        ev = h.evaluator if h.evaluator is not None else self.evaluator
        tb = tc = 0.0
        better = 0
        for fold in folds:
            train = campaign.rows_subset([~m for m in fold])
            test = campaign.rows_subset(fold)
            rb = refit(baseline, train, self.evaluator)
            rc = refit(cand, train, ev)
            cb = _chi2(channel_blocks(model_channels(rb.damper, test, self.evaluator), test))
            cc = _chi2(channel_blocks(model_channels(rc.damper, test, ev), test))
            tb, tc = tb + cb, tc + cc
            better += int(cc < cb)
        return Generalisation(scheme, len(folds), tb, tc, better)

    def _hypotheses(self, fitted: Damper, campaign: Campaign, loc: Localisation,
                    amplitude_dependent: bool) -> tuple[list[Hypothesis], list[Hypothesis]]:
        """(hypotheses to fit, nonlinear fallbacks if no linear one explains the data)."""
        base_free = baseline_parameters(fitted)
        linear = effects.linear_hypotheses(fitted, base_free, has_force=campaign.has_force,
                                           localisation=loc)
        if not self.options.nonlinear:
            return linear, []
        nonlinear = effects.nonlinear_hypotheses(fitted, base_free, campaign, loc,
                                                 calibration=self.options.calibration)
        if amplitude_dependent:
            return nonlinear + linear, []
        return linear, nonlinear

    # -- the job -----------------------------------------------------------------------
    def __iter__(self) -> Iterator[DiagnosisProgress]:
        t_start = time.perf_counter()
        timings: dict[str, float] = {}
        try:
            yield DiagnosisProgress("noise", 0.0, "estimating the noise of every channel")
            t = time.perf_counter()
            campaign = make_campaign(self.damper, self.recordings)
            free = baseline_parameters(self.damper)
            base0 = fit_model(self.damper, free, campaign, self.evaluator, seed=self.seed,
                              population=self.options.population,
                              generations=self.options.generations, should_stop=self._stopped)
            raw0 = _raw(model_channels(base0.damper, campaign, self.evaluator), campaign)
            campaign = campaign.with_noise(_refined_noise(campaign, raw0))
            baseline = refit(base0, campaign, self.evaluator)
            timings["baseline"] = time.perf_counter() - t
            yield DiagnosisProgress("baseline", 0.15,
                                    f"baseline fitted: reduced chi-square "
                                    f"{baseline.reduced_chi2:.2f}")
            t = time.perf_counter()
            bcurves = model_channels(baseline.damper, campaign, self.evaluator)
            bblocks = channel_blocks(bcurves, campaign)
            loc = localise(campaign, bblocks, _raw(bcurves, campaign), bcurves)
            timings["localise"] = time.perf_counter() - t
            yield DiagnosisProgress("localise", 0.2,
                                    f"{len(loc.mismatches)} region(s) of mismatch")
            amp_dep = loc.amplitude_dependent
            if not amp_dep and baseline.reduced_chi2 > 1.25 and self.options.nonlinear:
                amp_dep, _ = self._level_test(campaign, baseline)
                timings["level test"] = time.perf_counter() - t
            hyps, fallback = self._hypotheses(baseline.damper, campaign, loc, amp_dep)
            berror = fit_error(bcurves, campaign)
            flag_n = 2 * sum(int(m.sum()) for m in loc.flagged_rows)
            chi2_flag_b = _chi2(bblocks, loc.flagged_rows)
            cands: list[CandidateResult] = []
            t = time.perf_counter()
            k = 0
            while k < len(hyps):
                h = hyps[k]
                k += 1
                if h.nonlinear and any(c.hypothesis.nonlinear and c.fit.reduced_chi2 < NONLINEAR_ENOUGH
                                       for c in cands):
                    continue  # a nonlinear effect already explains the data: spare the other
                yield DiagnosisProgress("candidate", 0.2 + 0.6 * (k - 1) / max(len(hyps), 1),
                                        f"fitting {h.label}")
                th = time.perf_counter()
                g: Generalisation | None = None
                if h.nonlinear:
                    fit, curves, g = self._fit_nonlinear(h, campaign, baseline)
                else:
                    fit = self._fit(h, campaign)
                    ev = h.evaluator if h.evaluator is not None else self.evaluator
                    curves = model_channels(fit.damper, campaign, ev)
                blocks = channel_blocks(curves, campaign)
                gain = float("nan")
                if flag_n and chi2_flag_b > flag_n:
                    gain = (chi2_flag_b - _chi2(blocks, loc.flagged_rows)) / (chi2_flag_b - flag_n)
                cands.append(CandidateResult(h, fit, fit.bic - baseline.bic,
                                             fit_error(curves, campaign), gain, g))
                timings[f"candidate {h.label}"] = time.perf_counter() - th
                if k == len(hyps) and fallback and baseline.reduced_chi2 > 1.25 and not any(
                        c.fit.reduced_chi2 < FALLBACK_CHI2 or
                        c.fit.reduced_chi2 - 1.0 < (1 - FALLBACK_GAIN) * (baseline.reduced_chi2 - 1.0)
                        for c in cands):
                    hyps += fallback  # no linear effect explains it: try the nonlinear ones
                    fallback = []
            timings["candidates"] = time.perf_counter() - t
            t = time.perf_counter()
            order = ranking(cands)
            if order and cands[order[0]].delta_bic < -10 and \
                    cands[order[0]].generalisation is None:
                yield DiagnosisProgress("holdout", 0.85,
                                        f"checking that {cands[order[0]].hypothesis.label} "
                                        f"predicts held-out data")
                c = cands[order[0]]
                g = self._generalisation(campaign, baseline, c.fit, c.hypothesis)
                cands[order[0]] = CandidateResult(c.hypothesis, c.fit, c.delta_bic, c.error,
                                                  c.region_gain, g)
            timings["holdout"] = time.perf_counter() - t
            decision = decide(baseline, cands)
            best = cands[decision.best] if decision.best is not None else None
            if best is not None:
                ev = best.fit.evaluator or best.hypothesis.evaluator or self.evaluator
                best_curves = model_channels(best.fit.damper, campaign, ev)
            else:
                best_curves = bcurves
            timings["total"] = time.perf_counter() - t_start
            from .explain import explain

            text = explain(baseline, berror, cands, decision, loc)
            self._result = Diagnosis(decision.verdict, baseline, berror, tuple(cands), best,
                                     decision, loc, campaign, text, tuple(bcurves),
                                     tuple(best_curves), timings, self.seed)
            yield DiagnosisProgress("done", 1.0, f"verdict: {decision.verdict}")
        except Cancelled:
            self._result = None
            yield DiagnosisProgress("done", 1.0, "cancelled")


def diagnose_iter(damper: Damper, recordings: Sequence[SteppedSine], *,
                  seed: int | None = None, options: DiagnosisOptions = DiagnosisOptions()
                  ) -> Iterator[DiagnosisProgress | Diagnosis]:
    """Yield :class:`DiagnosisProgress` items, then the :class:`Diagnosis` (if not cancelled)."""
    job = Diagnoser(damper, recordings, seed=seed, options=options)
    yield from job
    if job._result is not None:
        yield job._result


def diagnose(damper: Damper, recordings: Sequence[SteppedSine], *, seed: int | None = None,
             options: DiagnosisOptions = DiagnosisOptions()) -> Diagnosis:
    """Diagnose the physics ``damper`` leaves out of ``recordings``.

    Parameters
    ----------
    damper : Damper
        The engineer's model; its cables' bending stiffness and damping coefficient are
        fitted (the baseline), then each catalogue effect is fitted on top.
    recordings : sequence of SteppedSine
        All recordings of the campaign.
    seed : int, optional
        Seed of the GA fits.
    options : DiagnosisOptions

    Returns
    -------
    Diagnosis

    Raises
    ------
    InputError
        No recordings, a channel that is not a sensor of the model.
    """
    job = Diagnoser(damper, recordings, seed=seed, options=options)
    for _ in job:
        pass
    return job.result
