"""The diagnosis job, step by step: noise, baseline, localisation, candidates, verdict.

:class:`Diagnoser` is the iterable job (``for progress in job: ...``, then
``job.result``; :meth:`Diagnoser.stop` cancels at the next model evaluation), so that
the GUI can run it on a worker thread; :func:`diagnose` runs it to the end.  This module
only orders the steps: the fits are :mod:`.fits` (the fitting engine), the evidence
:mod:`.evidence`, the hypotheses :mod:`.effects`, the statistics and every threshold
:mod:`.decide`, the words :mod:`.explain`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..fitting.linearised import EquivalentLinear
from ..fitting.nonlinear import single_threaded_blas
from ..fitting.problem import HarmonicBalance
from ..fitting.solve import FitOptions, check_seed
from ..fitting.spec import FitParameter, nonlinear_parameter_names
from ..model import Damper
from ..parameters import parameter_names
from ..recordings import SteppedSine
from . import effects
from .campaign import Campaign, make_campaign
from .chain import ChainAllowance, chain_allowance
from .decide import (
    CHI2_EXPLAINED,
    DELTA_BIC,
    EXCESS_GAIN,
    FLAG_SIGMA,
    NONLINEAR_ENOUGH,
    CandidateResult,
    Decision,
    Generalisation,
    channels_explained,
    decide,
    enough_data,
    excess_share,
    fallback_needed,
    generalisation,
    level_test,
    nonlinear_generalisation,
    nonlinear_split,
    ranking,
    recording_level_test,
)
from .effects.base import Evidence, Hypothesis, baseline_parameters
from .evidence import (
    Localisation,
    fit_error,
    localise,
    log_ratios,
    reading_levels,
    refined_noise,
)
from .explain import chain_region_words, explain, headline, ladder_words, noise_words
from .fits import Cancelled, FittedModel, chi2, fit, refit
from .imitation import CONSTANT_PROPERTY, MISSES_CHI2, band_consistency, lacked_part
from .result import Diagnosis, Step
from .sweep import model_derivatives
from .unexplained import (
    ChannelResidual,
    UnexplainedRegion,
    baseline_explains,
    channel_words,
    diffuse_regions,
    residual_channels,
    unexplained_regions,
)

__all__ = ["MAX_STEPS", "Diagnoser", "combined_balance", "kept_steps",
           "model_so_far", "Diagnosis", "DiagnosisOptions", "DiagnosisProgress",
           "Step", "diagnose", "diagnose_iter", "keep_free"]

#: steps of the model building at most (each adopts one effect)
MAX_STEPS = 4


def keep_free(h: Hypothesis, kept: Sequence[FitParameter],
              values: Mapping[str, float] | None = None) -> Hypothesis:
    """``h`` with the parameters ``kept`` (of the effects adopted so far) free as well,
    starting from their fitted ``values`` (a parameter the hypothesis' model does not
    carry as a field — a nonlinear one — would otherwise restart from its first guess)."""
    names = {p.name for p in h.free}
    known = set(parameter_names(h.damper)) | set(nonlinear_parameter_names(h.damper))
    values = values or {}
    # a parameter the model no longer has (a coefficient renamed by a new damping law) or
    # tied to one goes
    extra = tuple(replace(p, value=float(values[p.name]))
                  if p.tied_to is None and p.free and p.name in values else p
                  for p in kept if p.name not in names and p.name in known
                  and (p.tied_to is None or p.tied_to in known))
    return replace(h, free=tuple(h.free) + extra) if extra else h


def nonlinear_fixed(h: Hypothesis) -> Hypothesis:
    """``h`` with its free nonlinear parameters fixed at their start values (the fitted
    values :func:`keep_free` gave them): against a linearisation they would reshape the
    frozen describing functions in ways the harmonic balance cannot follow."""
    known = set(nonlinear_parameter_names(h.damper))
    free = tuple(FitParameter(p.name, free=False, value=p.value)
                 if p.name in known and p.free and p.tied_to is None and p.value is not None
                 else p for p in h.free)
    return replace(h, free=free)


def _allowance(channels: Sequence[ChannelResidual], fit: FittedModel, campaign: Campaign,
               curves: Sequence[Mapping[str, np.ndarray]]) -> ChainAllowance:
    """The measurement chains' allowance for ``fit`` (:func:`~.chain.chain_allowance`);
    where the chains alone do not explain what is left, the same with each recording's
    sweep fitted first (:mod:`.sweep`: readings taken on a continuous sweep), taken only
    if it does (the model's derivatives cost two more evaluations, made only then)."""
    plain = chain_allowance(channels, fit.p, CHI2_EXPLAINED, FLAG_SIGMA)
    if plain.explains:
        return plain
    swept = chain_allowance(channels, fit.p, CHI2_EXPLAINED, FLAG_SIGMA,
                            derivatives=model_derivatives(fit, campaign, curves))
    return swept if swept.explains else plain


def kept_steps(steps: Sequence[Step], reference_chi2: float) -> int:
    """How many of ``steps`` the diagnosis keeps: up to the last one after which the model
    explains :data:`~.decide.EXCESS_GAIN` of the engineer's model's excess misfit (a
    provisional step, :attr:`~.decide.Decision.provisional`, is kept only if the steps
    after it carry the share there; a step adopted outright has)."""
    for k in range(len(steps), 0, -1):
        if not steps[k - 1].decision.provisional or \
                excess_share(reference_chi2, steps[k - 1].candidate.fit.reduced_chi2) \
                >= EXCESS_GAIN:
            return k
    return 0


def _truncated(steps: Sequence[Step], keep: int, why: str, first: Decision,
               baseline: FittedModel, bcurves: Sequence[Mapping[str, np.ndarray]],
               berror: float
               ) -> tuple[list[Step], Decision, Decision,
                          tuple[FittedModel, list[dict[str, np.ndarray]], float]]:
    """The ladder cut to its first ``keep`` steps for the reason ``why``: the steps, the
    stopping decision, the first step's decision (``none`` when no step is left) and the
    model after them (the baseline if none: its fit, curves and fit error)."""
    kept = list(steps[:keep])
    last = Decision("none", None, None, None, why)
    if not kept:
        first = replace(first, verdict="none", best=None, provisional=False, reason=why)
        return kept, last, first, (baseline, [dict(c) for c in bcurves], berror)
    st = kept[-1]
    return kept, last, first, (st.candidate.fit, [dict(c) for c in st.curves], st.error_after)


def model_so_far(current: FittedModel) -> Damper:
    """The fitted model as the base of the next step's hypotheses: its fitted linear
    values, and only the nonlinear elements it was given (not those of adopted nonlinear
    effects — their parameters stay free, ``keep_free``, and rebuild them; the fitted
    model itself, ``current.damper``, carries them, and a hypothesis built on it would
    have every adopted friction or cubic element twice)."""
    layout = current.problem.layout
    assert current.result.z is not None
    return layout.damper_for(layout.to_physical(current.result.z), 0)


def combined_balance(adopted: HarmonicBalance, other: HarmonicBalance | None
                     ) -> HarmonicBalance:
    """The harmonic balance of a model with an adopted nonlinear element and another one:
    the adopted settings, with the strand-friction sliders' spread of whichever of the
    two carries friction (a cubic spring needs no setting of its own; its early jumps,
    :mod:`sbcore.fitting.branches`, are left out here: they would double the sweeps of
    the friction, the expensive element, whose damping flattens the overhang)."""
    if other is not None and other.strand_spread != adopted.strand_spread and \
            adopted.strand_spread == HarmonicBalance().strand_spread:
        adopted = replace(adopted, strand_spread=other.strand_spread)
    return replace(adopted, early_jumps=False) if adopted.early_jumps else adopted


def reference_generalisation(campaign: Campaign, current: FittedModel,
                             blocks: Sequence[np.ndarray], held: Sequence[int],
                             train_masks: Sequence[np.ndarray], cancel: threading.Event
                             ) -> Generalisation:
    """A candidate on top of a nonlinear model: its held-out chi-square against the
    current model's polished on the same training rows (the candidate's search: a short
    polish, :data:`NONLINEAR_SEARCH`, from the values fitted to all data).

    Judged against the current model as fitted to *all* the data, held-out rows
    included, the check favoured it: with the strand friction of friction + cubic
    converged on all data, the cubic spring fitted on a third of the steps of three levels
    predicted the held-out level worse (chi-square 490 against 405) although it lowered
    BIC by hundreds.  ``blocks``: the candidate's residual blocks on ``campaign``."""
    train_masks = [np.asarray(m, bool) for m in train_masks]
    if held:
        scheme = "held-out amplitude levels (against the model so far refitted without them)"
        held_mask = [np.full(c.size, c.recording in held) for c in campaign.channels]
    else:
        scheme = "held-out steps (against the model so far refitted without them)"
        held_mask = [~m for m in train_masks]
    train = campaign.rows_subset(train_masks)
    reference = refit(current, train, polish_evaluations=NONLINEAR_SEARCH.max_polish_evaluations,
                      cancel=cancel)
    cb = chi2(reference.blocks(campaign.rows_subset(held_mask)))
    cc = chi2(blocks, held_mask)
    return Generalisation(scheme, 1, cb, cc, int(cc < cb))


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
        Profile out a bounded calibration factor per channel
        (:mod:`sbcore.fitting.problem`).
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


#: search settings of the nonlinear (harmonic-balance) candidates: a short GA and polish
#: on a third of the steps of the fitted levels (each evaluation is a set of HB sweeps)
NONLINEAR_SEARCH = FitOptions(population=8, generations=2, patience=3, tol=1e-3,
                              reweight=False, max_polish_evaluations=5, polish_tol=1e-6,
                              paper_error=False)


#: screening candidates confirmed by harmonic balance per step at most
CONFIRMATIONS = 2
#: re-linearisations of a confirmation: the candidate's own harmonic-balance solution at
#: the screening optimum is frozen again and the fit polished against it, so that the
#: optimum converges to the harmonic balance's (each costs two sets of sweeps)
RELINEARISATIONS = 2
#: the candidate adopted at such a step is re-linearised further, up to this many times in
#: all, until one gains less than :data:`RELINEARISATION_RTOL` of its chi-square: a model
#: so far left unconverged hands the next step's candidates — polished again — what the
#: polish gains (two re-linearisations left cubic + clamp at reduced chi-square 1.99 where
#: the truth gives 0.85 in the same model class, and a 1 g sensor mass at the bound of its
#: range was then "found" for a chi-square drop of 900)
ADOPTED_RELINEARISATIONS = 6
RELINEARISATION_RTOL = 1e-3
#: least-squares iterations (function evaluations; each Jacobian is 2k more model
#: evaluations) of a polish against a linearisation: screening fits, confirmations and
#: their held-out refits
SCREEN_POLISH = 10
#: ... of the model so far started at a later step's leader (``Diagnoser._without_own``)
WITHOUT_OWN_POLISH = 30


def region_gain(loc: Localisation, before: Sequence[np.ndarray], after: Sequence[np.ndarray]
                ) -> float:
    """Fraction of the excess chi-square of the flagged regions removed (NaN: none)."""
    flag_n = 2 * sum(int(m.sum()) for m in loc.flagged_rows)
    chi2_before = chi2(before, loc.flagged_rows)
    if not flag_n or chi2_before <= flag_n:
        return float("nan")
    return (chi2_before - chi2(after, loc.flagged_rows)) / (chi2_before - flag_n)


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
        self.seed = check_seed(0 if seed is None else seed)
        self.damper = damper
        self.recordings = tuple(recordings)
        if not self.recordings:
            raise InputError("no recordings to diagnose")
        self.options = options
        # a model that already carries nonlinear elements is solved with them
        self.harmonic_balance = HarmonicBalance() if damper.nonlinear else None
        self._cancel = threading.Event()
        self._result: Diagnosis | None = None
        self._frozen: dict[tuple[int, int], tuple[FittedModel, Campaign, EquivalentLinear]] = {}

    def stop(self) -> None:
        """Cancel soon (thread-safe: it only sets a flag)."""
        self._cancel.set()

    @property
    def outcome(self) -> Diagnosis | None:
        """The diagnosis once finished, ``None`` while running or after a cancel."""
        return self._result

    @property
    def result(self) -> Diagnosis:
        if self._result is None:
            raise RuntimeError("the diagnosis has not finished; iterate it first")
        return self._result

    # -- fits ----------------------------------------------------------------------------
    def _linearised(self, fitted: FittedModel, campaign: Campaign) -> EquivalentLinear:
        """``fitted.linearised(campaign)`` (a set of harmonic-balance sweeps), remembered:
        the adopted candidate's, made for its held-out check, is the next step's screen."""
        key = (id(fitted), id(campaign))
        got = self._frozen.get(key)
        if got is None or got[0] is not fitted or got[1] is not campaign:
            got = (fitted, campaign, fitted.linearised(campaign))
            self._frozen = {key: got}  # the last one is the one asked for again
        return got[2]

    def _linear_search(self, starts: int) -> FitOptions:
        o = self.options
        return FitOptions(population=max(o.population, starts + 4), generations=o.generations,
                          patience=6, tol=1e-4, reweight=False, max_polish_evaluations=60,
                          polish_tol=1e-8, paper_error=False)

    def _screen_search(self, starts: int) -> FitOptions:
        """A screening fit's search: it starts at the model so far (every kept parameter
        at its fitted value) and the effect's start points, and only ranks."""
        return FitOptions(population=max(12, starts + 4), generations=5, patience=3,
                          tol=1e-4, reweight=False, max_polish_evaluations=SCREEN_POLISH,
                          polish_tol=1e-6, paper_error=False, standard_errors=False)

    def _fit(self, h: Hypothesis, campaign: Campaign, screen: EquivalentLinear | None = None
             ) -> FittedModel:
        """Fit ``h`` (a linear effect: against ``screen``, the equivalent linearisation
        of the model so far, when given)."""
        # a screening fit ranks; its standard errors would not be reported as a finding
        screening = screen is not None
        if screening:
            h = nonlinear_fixed(h)
        return fit(h.damper, h.free, campaign, harmonic_balance=screen or h.harmonic_balance
                   or self.harmonic_balance, calibration=self.options.calibration,
                   starts=h.starts, extra_p=h.extra_p, seed=self.seed,
                   options=self._screen_search(len(h.starts)) if screening
                   else self._linear_search(len(h.starts)),
                   cancel=self._cancel)

    def _fit_nonlinear(self, h: Hypothesis, campaign: Campaign, baseline: FittedModel
                       ) -> tuple[FittedModel, list[dict[str, np.ndarray]], list[np.ndarray],
                                  Generalisation]:
        """Fit on the extreme (and middle) levels, every third step; judge on all."""
        fit_recs, held = nonlinear_split(campaign)
        masks = []
        for c in campaign.channels:
            rank = np.argsort(np.argsort(c.frequency_hz))
            masks.append((rank % 3 == 0) & (c.recording in fit_recs))
        train = campaign.rows_subset(masks)
        f = fit(h.damper, h.free, train, harmonic_balance=h.harmonic_balance,
                calibration=self.options.calibration, starts=h.starts, extra_p=h.extra_p,
                seed=self.seed, options=NONLINEAR_SEARCH, cancel=self._cancel)
        curves, blocks = f.curves_and_blocks(campaign)
        full = f.with_chi2(chi2(blocks), campaign.n_residuals)
        if baseline.damper.nonlinear:
            g = reference_generalisation(campaign, baseline, blocks, held, masks,
                                         self._cancel)
        else:
            g = nonlinear_generalisation(campaign, baseline, blocks, fit_recs, held, masks,
                                         self._cancel)
        return full, curves, blocks, g

    def _hypotheses(self, fitted: Damper, evidence: Evidence, amplitude_dependent: bool
                    ) -> tuple[list[Hypothesis], list[Hypothesis]]:
        """(hypotheses to fit, nonlinear fallbacks if no linear one explains the data).

        ``fitted`` carries the nonlinear elements its fit found; they are left out of the
        hypotheses' models because their parameters stay free (:func:`keep_free`) and
        make them again — kept, they would be there twice."""
        fitted = replace(fitted, nonlinear=tuple(self.damper.nonlinear))
        linear = effects.linear_hypotheses(fitted, evidence)
        if not self.options.nonlinear:
            return linear, []
        nonlinear = effects.nonlinear_hypotheses(fitted, evidence)
        if amplitude_dependent:
            return nonlinear + linear, []
        return linear, nonlinear

    # -- the job -----------------------------------------------------------------------
    def __iter__(self) -> Iterator[DiagnosisProgress]:
        try:
            with single_threaded_blas():  # small linear algebra: BLAS threads only cost
                yield from self._steps()
        except Cancelled:
            self._result = None
            yield DiagnosisProgress("done", 1.0, "cancelled")

    def _steps(self) -> Iterator[DiagnosisProgress]:
        t_start = time.perf_counter()
        timings: dict[str, float] = {}
        yield DiagnosisProgress("noise", 0.0, "estimating the noise of every channel")
        t = time.perf_counter()
        campaign = make_campaign(self.damper, self.recordings)
        base_hyp = Hypothesis("baseline", "baseline", self.damper,
                              baseline_parameters(self.damper), ())
        base0 = self._fit(base_hyp, campaign)
        raw0 = log_ratios(base0.curves(campaign), campaign)
        campaign = campaign.with_noise(refined_noise(campaign, raw0),
                                       reading_levels(campaign, raw0))
        baseline = refit(base0, campaign, standard_errors=True, cancel=self._cancel)
        timings["baseline"] = time.perf_counter() - t
        yield DiagnosisProgress("baseline", 0.15,
                                f"baseline fitted: reduced chi-square {baseline.reduced_chi2:.2f}")
        # curves and residual blocks of the model so far from one evaluation each step (a
        # harmonic-balance model costs a set of sweeps per evaluation)
        bcurves, bblocks = baseline.curves_and_blocks(campaign)
        berror = fit_error(bcurves, campaign)
        judged = enough_data(baseline)
        current, ccurves, cblocks, cerror = baseline, bcurves, bblocks, berror
        kept: tuple[FitParameter, ...] = ()
        nonlinear: HarmonicBalance | None = None
        steps: list[Step] = []
        all_cands: list[CandidateResult] = []
        first: tuple[Localisation, Decision] | None = None
        last: Decision | None = None
        for number in range(1, MAX_STEPS + 1):
            if number > 1 and self._explains(current, campaign, cblocks):
                break  # the model explains every recording within its noise
            cands, loc, decision = yield from self._search(
                campaign, current, ccurves, cblocks, kept, nonlinear, [st.effect for st in steps],
                number, judged, timings, baseline)
            all_cands += cands
            last = decision
            if first is None:
                first = (loc, decision)
            if decision.best is None:
                break
            best = cands[decision.best]
            curves, blocks = best.fit.curves_and_blocks(campaign)
            error = fit_error(curves, campaign)
            steps.append(Step(best, number, cerror, error, current.reduced_chi2, tuple(cands),
                              decision, loc, best.fit.damper, tuple(curves)))
            yield DiagnosisProgress("step", 0.15 + 0.8 * number / MAX_STEPS,
                                    f"step {number}: adopted {best.hypothesis.label} (error "
                                    f"{100 * cerror:.1f} % -> {100 * error:.1f} %)")
            if best.hypothesis.harmonic_balance is not None:
                nonlinear = best.hypothesis.harmonic_balance
            kept = best.hypothesis.free
            current, ccurves, cblocks, cerror = best.fit, curves, blocks, error
        assert first is not None and last is not None
        loc0, decision0 = first
        keep = kept_steps(steps, baseline.reduced_chi2)
        if keep < len(steps):  # provisional steps the later ones did not carry to the share
            dropped = steps[keep:]
            why = (f"{' and '.join(st.candidate.hypothesis.label for st in dropped)} "
                   f"{'together ' if len(dropped) > 1 else ''}explain only "
                   f"{100 * excess_share(baseline.reduced_chi2, dropped[-1].candidate.fit.reduced_chi2):.0f} % of the "
                   f"misfit beyond the noise (needed {100 * EXCESS_GAIN:.0f} %)")
            steps, last, decision0, (current, ccurves, cerror) = _truncated(
                steps, keep, why, decision0, baseline, bcurves, berror)
        channels = residual_channels(campaign, ccurves)
        unexplained = unexplained_regions(channels)
        t = time.perf_counter()
        imitated = yield from self._imitated(steps, campaign, current, unexplained)
        timings["imitation"] = time.perf_counter() - t
        if imitated is not None:  # a sensor mass that something outside the catalogue imitates
            keep, why = imitated
            steps, last, decision0, (current, ccurves, cerror) = _truncated(
                steps, keep, why, decision0, baseline, bcurves, berror)
            channels = residual_channels(campaign, ccurves)
            unexplained = unexplained_regions(channels)
        chain = None
        chain_left: tuple[UnexplainedRegion, ...] = ()
        if steps:
            verdict = steps[0].effect
            # what a model with the effects found still misses only as the measurement
            # chains' small errors would make it (an anti-aliasing filter's phase at the
            # top of the band) is the chains', not the damper's (fitted only where
            # something is left)
            if unexplained:
                chain = _allowance(channels, current, campaign, ccurves)
                left = unexplained_regions(chain.corrected)
                chain_left = tuple(u for u in unexplained if not any(
                    v.dataset == u.dataset and v.channel == u.channel and v.overlaps(
                        u.f_low_hz, u.f_high_hz) for v in left))
                if chain_left:
                    unexplained = left
        elif baseline_explains(baseline.reduced_chi2) or not decision0.judged:
            verdict, unexplained = "none", ()
        elif (chain := _allowance(channels, baseline, campaign, bcurves)).explains:
            # a null whose baseline misses the data only by its measurement chains' errors
            verdict, unexplained = "none", ()
            decision0 = replace(decision0, verdict="none", best=None, provisional=False,
                                reason=f"{decision0.reason}; and {chain.words()}")
        else:
            verdict = "unexplained"
            if not unexplained:  # no band stands out: the misfit is spread out
                unexplained = diffuse_regions(channels, CHI2_EXPLAINED)
        timings["total"] = time.perf_counter() - t_start
        text = explain(baseline, berror, list(steps[0].candidates) if steps else all_cands,
                       decision0, loc0)
        if steps:
            text += "\n\n" + ladder_words(steps, last, current)
        if chain_left:
            assert chain is not None
            text += (f"\n\n{chain_region_words(chain_left)} Fitted per channel: "
                     f"{chain.figures()}.")
        text += noise_words(campaign)
        head = headline(verdict, steps, berror, cerror, unexplained, baseline.reduced_chi2,
                        current.reduced_chi2, chain=not steps and chain is not None
                        and chain.explains, chain_regions=chain_left,
                        swept=chain is not None and bool(chain.sweeps))
        best0 = steps[0].candidate if steps else None
        self._result = Diagnosis(verdict, baseline, berror, tuple(all_cands), best0,
                                 decision0, loc0, campaign, text, tuple(bcurves),
                                 tuple(ccurves), timings, self.seed, False, tuple(steps),
                                 unexplained, head, current, cerror)
        yield DiagnosisProgress("done", 1.0, f"verdict: {verdict}")

    def _imitated(self, steps: Sequence[Step], campaign: Campaign, current: FittedModel,
                  regions: Sequence[UnexplainedRegion]
                  ) -> Generator[DiagnosisProgress, None, tuple[int, str] | None]:
        """The first sensor-mass or clamp-spring step that physics outside the catalogue
        imitates (:mod:`.imitation`), as (number of steps kept, the reason in words), or
        ``None``.  The steps after it were built on it and go with it."""
        masses = [k for k, st in enumerate(steps) if st.effect == "sensor_mass"]
        part = lacked_part(regions) if masses else None
        if part is not None:
            first = steps[masses[0]].candidate.hypothesis.label
            return masses[0], (
                f"{first} withdrawn: the data have a resonance near {part.resonance_hz:.1f} Hz "
                f"that the model lacks ({channel_words(part.channel)} in {part.dataset} and "
                f"other channels). A part with its own resonance acts "
                f"below it as a mass where it sits; a sensor's mass cannot be told from it")
        constant = [k for k, st in enumerate(steps) if st.effect in CONSTANT_PROPERTY]
        if not constant or isinstance(current.problem.harmonic_balance, HarmonicBalance):
            # the bands of a nonlinear model differ in amplitude too, and the form error of
            # the catalogue's law with it: a real 20 g mass beside five-slider friction
            # refits to 21 g below the middle and 5 g above (holdout, friction5+mass)
            return None
        yield DiagnosisProgress("imitation", 0.96, "checking that each sensor mass and clamp "
                                "spring is the same below and above the middle of the band")
        # the property alone first; every parameter free only where the model still
        # misses the data (:data:`~.imitation.MISSES_CHI2`)
        ways = (True, False) if current.reduced_chi2 > MISSES_CHI2 else (True,)
        for k in constant:
            st = steps[k]
            for alone in ways:
                try:
                    bc = band_consistency(campaign, current, st.candidate.hypothesis.own[0],
                                          self._cancel, alone=alone)
                except ValueError:  # per-recording parameters: not held here
                    continue
                if not bc.consistent:
                    what, unit, scale = CONSTANT_PROPERTY[st.effect]
                    how = "with the rest of the model held" if alone else \
                        "with every parameter free"
                    return k, (
                        f"{st.candidate.hypothesis.label} withdrawn: refitted {how}, below "
                        f"{bc.split_hz:.0f} Hz it is {scale * bc.low.value:.4g} {unit}, "
                        f"above {scale * bc.high.value:.4g} {unit}. {what} is the same at "
                        f"every frequency; what acts so in one part of the band only is "
                        f"something else (the base's motion, a part with its own resonance)")
        return None

    def _search(self, campaign: Campaign, current: FittedModel,
                ccurves: Sequence[Mapping[str, np.ndarray]], cblocks: Sequence[np.ndarray],
                kept: tuple[FitParameter, ...],
                nonlinear: HarmonicBalance | None, adopted: Sequence[str], number: int,
                judged: bool, timings: dict[str, float], reference: FittedModel
                ) -> Generator[DiagnosisProgress, None,
                               tuple[list[CandidateResult], Localisation, Decision]]:
        """One step: localise what ``current`` misses, fit every candidate on top of it
        (the parameters ``kept`` of the effects adopted so far stay free), check the leader
        on held-out data, decide (``reference``: the engineer's model fitted, for the
        share of its excess misfit explained, :func:`~.decide.decide`)."""
        t = time.perf_counter()
        loc = localise(campaign, cblocks, log_ratios(ccurves, campaign), ccurves)
        yield DiagnosisProgress("localise", 0.15 + 0.8 * (number - 1) / MAX_STEPS,
                                f"step {number}: {len(loc.mismatches)} region(s) of mismatch")
        amp_dep = False
        linear_across = False  # drives compared and found alike: no nonlinear fallback
        if nonlinear is None and self.options.nonlinear:
            amp_dep = loc.amplitude_dependent
            if judged and not amp_dep and current.reduced_chi2 > CHI2_EXPLAINED and \
                    number == 1:
                # the level test only first: later, what is left of a misfit of other
                # origin makes per-level refits look better without any nonlinearity
                amp_dep, _ = level_test(campaign, current, self._cancel)
                levels = {r.eccentricity_mm for r in campaign.recordings if r.test == "cam"}
                if not amp_dep and len(levels) < 2:
                    # no two cam levels: the recordings' common band at their own drives
                    across = recording_level_test(campaign, current, self._cancel)
                    if across is not None:
                        amp_dep, linear_across = across[0], not across[0]
        timings[f"step {number} localise"] = time.perf_counter() - t
        base = model_so_far(current)
        hyps, fallback = self._hypotheses(base, Evidence(campaign, loc), amp_dep) \
            if judged else ([], [])
        # an effect is adopted once; a second instance only where that is physical (a
        # mass on another sensor: the sensor-mass hypotheses skip sensors with a mass)
        once = set(adopted) - {"sensor_mass"}
        values = current.fitted_values
        hyps = [keep_free(h, kept, values) for h in hyps if h.effect not in once]
        # the nonlinear fallback: where no amplitude test could be made (one recording),
        # not where the drives were compared over a common band and the data behave alike
        fallback = [keep_free(h, kept, values) for h in fallback
                    if h.effect not in once] if number == 1 and not linear_across or \
            amp_dep else []
        if nonlinear is not None:  # linear effects fitted together with the nonlinear one
            hyps = [h for h in hyps if not h.nonlinear]
            # the other nonlinear effect, with the adopted one, when no linear one explains
            fallback = [keep_free(replace(h, harmonic_balance=combined_balance(
                nonlinear, h.harmonic_balance)), kept, values)
                for h in effects.nonlinear_hypotheses(base, Evidence(campaign, loc))
                if h.effect not in once] if judged and self.options.nonlinear else []
        hb = current.problem.harmonic_balance
        screen = None
        if isinstance(hb, HarmonicBalance) and any(not h.nonlinear for h in hyps):
            # the model so far is a harmonic-balance model: its linear extensions are
            # screened against its equivalent linearisation (fast), the best confirmed by
            # harmonic balance (the decision is made on confirmed fits only)
            t = time.perf_counter()
            screen = self._linearised(current, campaign)
            timings[f"step {number} linearise"] = time.perf_counter() - t
        cands = yield from self._candidates(campaign, current, loc, hyps, fallback, timings,
                                            number, cblocks, screen)
        if screen is not None:
            assert isinstance(hb, HarmonicBalance)
            cands = yield from self._confirm(campaign, current, loc, cands, hb, timings,
                                             number, cblocks)
        order = [i for i in ranking(cands) if not cands[i].screening]
        if number > 1 and order and cands[order[0]].delta_bic < DELTA_BIC:
            # the leader's polish re-fits every earlier parameter too: the model so far,
            # started at the leader's optimum without its own parameters and polished, is
            # the reference of this step's gains where it is the better (an arm's geometry
            # converging further was credited to a 3 g sensor mass after arm, friction and
            # a real mass: holdout, the triple on the stiff pair)
            t = time.perf_counter()
            if screen is None and isinstance(hb, HarmonicBalance):
                screen = self._linearised(current, campaign)
            alone = self._without_own(cands[order[0]], current, campaign, screen)
            timings[f"step {number} without its own"] = time.perf_counter() - t
            if alone is not None and alone.bic < current.bic:
                shift = current.bic - alone.bic
                cands = [replace(c, delta_bic=c.delta_bic + shift) for c in cands]
        if order and cands[order[0]].delta_bic < DELTA_BIC and \
                cands[order[0]].generalisation is None:
            c = cands[order[0]]
            yield DiagnosisProgress("holdout", 0.15 + 0.8 * (number - 0.1) / MAX_STEPS,
                                    f"step {number}: checking that {c.hypothesis.label} "
                                    f"predicts held-out data")
            t = time.perf_counter()
            screens = None
            if isinstance(c.fit.problem.harmonic_balance, HarmonicBalance) and \
                    isinstance(hb, HarmonicBalance):
                screens = (screen if screen is not None
                           else self._linearised(current, campaign),
                           self._linearised(c.fit, campaign))
            # the earlier effects' own parameters held in the folds (decide.generalisation)
            held = {p.name for p in kept} - {p.name for p in baseline_parameters(self.damper)}
            g = generalisation(campaign, current, c.fit, self._cancel, held=held,
                               screens=screens)
            cands[order[0]] = replace(c, generalisation=g)
            timings[f"step {number} holdout"] = time.perf_counter() - t
        # a later step is searched only when the model so far does not explain the data
        # (the loop's stop rule, Diagnoser._explains), whatever its reduced chi-square
        decision = decide(current, cands, reference=reference, provisional=True,
                          explained=False if number > 1 else None)
        best_i = decision.best
        if best_i is not None and isinstance(cands[best_i].fit.problem.harmonic_balance,
                                             HarmonicBalance):
            # a confirmed step, or a nonlinear effect fitted by the short search on a third
            # of the steps: converged on all data before the next step builds on it (the
            # next step's candidates would otherwise be credited with what their polish of
            # the earlier parameters gains: a 3 g sensor mass after friction + arm, a 1 g
            # one after a cubic spring)
            t = time.perf_counter()
            cands[best_i] = self._converged(cands[best_i], campaign, current, loc, cblocks)
            timings[f"step {number} converge"] = time.perf_counter() - t
        return cands, loc, decision

    def _without_own(self, c: CandidateResult, current: FittedModel, campaign: Campaign,
                     screen: EquivalentLinear | None) -> FittedModel | None:
        """The model so far started at candidate ``c``'s optimum (``c``'s values of the
        parameters it shares with the model so far) and polished: what ``c``'s fit gains
        without its own parameters.  A harmonic-balance model so far is polished against
        a linearisation — ``c``'s own where ``c`` has the same harmonic balance (frozen at
        its optimum, and the one its held-out check uses), else the model so far's,
        ``screen`` — its nonlinear parameters held at ``c``'s values, and judged by
        harmonic balance, as a confirmation's first round.  ``None`` where the model so
        far has a parameter ``c`` lacks."""
        layout = current.problem.layout
        values = c.fit.fitted_values
        if any(co.recording is not None or co.name not in values for co in layout.coordinates):
            return None
        z = layout.to_search(np.array([values[co.name] for co in layout.coordinates]))
        start = replace(current, result=replace(current.result, z=z))
        hb = current.problem.harmonic_balance
        if not isinstance(hb, HarmonicBalance):
            return refit(start, campaign, cancel=self._cancel)
        if c.fit.problem.harmonic_balance == hb:
            # frozen at the leader's own solution (its held-out check's, remembered)
            screen = self._linearised(c.fit, campaign)
        assert screen is not None
        g = refit(start.nonlinear_fixed().as_model(screen), campaign,
                  polish_evaluations=WITHOUT_OWN_POLISH, cancel=self._cancel).as_model(hb)
        return g.with_chi2(chi2(g.blocks(campaign)), campaign.n_residuals)

    @staticmethod
    def _explains(current: FittedModel, campaign: Campaign, cblocks: Sequence[np.ndarray]
                  ) -> bool:
        """The model so far explains the campaign within its noise, overall and in every
        channel (:func:`~.decide.channels_explained`)."""
        return current.reduced_chi2 <= CHI2_EXPLAINED and channels_explained(campaign, cblocks)

    def _confirmed(self, c: CandidateResult, campaign: Campaign, hb: HarmonicBalance
                   ) -> tuple[FittedModel, list[dict[str, np.ndarray]], list[np.ndarray]]:
        """The harmonic-balance fit of screening candidate ``c``: every parameter free
        again (the nonlinear ones too), started at the screening optimum, frozen again
        at the candidate's own harmonic-balance solution and polished against that
        (:data:`RELINEARISATIONS` times).  Each iterate is judged by harmonic balance and
        the best kept: its chi-square is the harmonic balance's at its parameters — an
        honest figure, which at worst understates the candidate, never the model so far.
        The standard errors come from the last linearisation.  Returns the best fit and
        its curves and residual blocks on ``campaign`` (from the evaluation that judged
        it: each is a set of harmonic-balance sweeps)."""
        h = c.hypothesis
        f = fit(h.damper, h.free, campaign, harmonic_balance=hb, calibration=self.options.calibration,
                starts=[c.fit.fitted_values], extra_p=h.extra_p, seed=self.seed,
                options=FitOptions(generations=0, polish=False, reweight=False,
                                   standard_errors=False, paper_error=False),
                cancel=self._cancel)
        return self._relinearised(f, campaign, hb, RELINEARISATIONS)

    def _relinearised(self, f: FittedModel, campaign: Campaign, hb: HarmonicBalance,
                      times: int, rtol: float | None = None
                      ) -> tuple[FittedModel, list[dict[str, np.ndarray]], list[np.ndarray]]:
        """``f`` frozen at its own harmonic-balance solution and polished against that,
        ``times`` times (with ``rtol``: until an iterate gains less than that fraction of
        the chi-square); the best iterate by harmonic balance (``f`` itself if none
        improves on it, once it has a finite chi-square), with its curves and residual
        blocks on ``campaign``."""
        best = f
        judged: tuple[list[dict[str, np.ndarray]], list[np.ndarray]] | None = None
        errors: Mapping[str, float] | None = None  # of the last linearisation
        for k in range(times):
            screen = f.linearised(campaign)
            g = refit(f.as_model(screen), campaign, polish_evaluations=SCREEN_POLISH,
                      standard_errors=rtol is not None or k == times - 1, cancel=self._cancel)
            if any(np.isfinite(v) for v in g.standard_errors.values()):
                errors = g.standard_errors
            f = g.as_model(hb)
            curves, blocks = f.curves_and_blocks(campaign)
            f = f.with_chi2(chi2(blocks), campaign.n_residuals)
            gain = best.rss - f.rss
            if f.rss < best.rss or k == 0 and not np.isfinite(best.rss):
                best, judged = f, (curves, blocks)
            if rtol is not None and not gain > rtol * best.rss:
                break  # converged (or no longer improving)
        if judged is None:  # the start itself: judged here
            judged = best.curves_and_blocks(campaign)
        if errors is not None and not any(np.isfinite(v) for v in best.standard_errors.values()):
            # the start stayed best (no iterate improved on it): the standard errors of the
            # last linearisation, polished from it, are its own to first order
            best = replace(best, result=replace(best.result, standard_errors=dict(errors)))
        return best, judged[0], judged[1]

    def _converged(self, c: CandidateResult, campaign: Campaign, current: FittedModel,
                   loc: Localisation, cblocks: Sequence[np.ndarray]) -> CandidateResult:
        """The adopted harmonic-balance candidate ``c`` (confirmed, or a nonlinear effect)
        re-linearised until converged (:data:`ADOPTED_RELINEARISATIONS`,
        :data:`RELINEARISATION_RTOL`) in its own harmonic balance (a second nonlinear
        effect's may differ from the model so far's): the model the next step builds on."""
        hb = c.fit.problem.harmonic_balance
        assert isinstance(hb, HarmonicBalance)
        f, curves, blocks = self._relinearised(
            c.fit, campaign, hb, ADOPTED_RELINEARISATIONS - RELINEARISATIONS,
            RELINEARISATION_RTOL)
        if not f.rss < c.fit.rss:
            return c
        return replace(c, fit=f, delta_bic=f.bic - current.bic, error=fit_error(curves, campaign),
                       region_gain=region_gain(loc, cblocks, blocks))

    def _confirm(self, campaign: Campaign, current: FittedModel, loc: Localisation,
                 cands: list[CandidateResult], hb: HarmonicBalance,
                 timings: dict[str, float], number: int, cblocks: Sequence[np.ndarray]
                 ) -> Generator[DiagnosisProgress, None, list[CandidateResult]]:
        """Refit the best screening candidates by harmonic balance (in the order of their
        screening BIC, while it is below :data:`DELTA_BIC`, at most
        :data:`CONFIRMATIONS`, until one is confirmed below it)."""
        t = time.perf_counter()
        out = list(cands)
        done = 0
        for i in ranking(cands):
            c = cands[i]
            if not c.screening:
                continue
            if not c.delta_bic < DELTA_BIC or done >= CONFIRMATIONS:
                break
            yield DiagnosisProgress("candidate", 0.15 + 0.8 * (number - 0.2) / MAX_STEPS,
                                    f"step {number}: confirming {c.hypothesis.label} by "
                                    f"harmonic balance")
            th = time.perf_counter()
            f, curves, blocks = self._confirmed(c, campaign, hb)
            f = f.with_chi2(chi2(blocks), campaign.n_residuals)
            out[i] = CandidateResult(c.hypothesis, f, f.bic - current.bic,
                                     fit_error(curves, campaign),
                                     region_gain(loc, cblocks, blocks))
            timings[f"step {number} confirm {c.hypothesis.label}"] = time.perf_counter() - th
            done += 1
            if out[i].delta_bic < DELTA_BIC:
                break
        timings[f"step {number} confirmations"] = time.perf_counter() - t
        return out

    def _candidates(self, campaign: Campaign, baseline: FittedModel, loc: Localisation,
                    hyps: list[Hypothesis], fallback: list[Hypothesis],
                    timings: dict[str, float], number: int,
                    bblocks: Sequence[np.ndarray], screen: EquivalentLinear | None = None
                    ) -> Generator[DiagnosisProgress, None, list[CandidateResult]]:
        """Fit every hypothesis on top of ``baseline`` (the model so far, whose residual
        blocks on ``campaign`` are ``bblocks``; the linear ones against ``screen`` when
        given)."""
        cands: list[CandidateResult] = []
        t = time.perf_counter()
        k = 0
        while k < len(hyps):
            h = hyps[k]
            k += 1
            if h.nonlinear and any(c.hypothesis.nonlinear and c.fit.reduced_chi2 <
                                   NONLINEAR_ENOUGH for c in cands):
                continue  # a nonlinear effect already explains the data: spare the other
            yield DiagnosisProgress(
                "candidate", 0.15 + 0.8 * (number - 1 + 0.8 * (k - 1) / max(len(hyps), 1))
                / MAX_STEPS, f"step {number}: fitting {h.label}")
            th = time.perf_counter()
            g: Generalisation | None = None
            if h.nonlinear:
                f, curves, blocks, g = self._fit_nonlinear(h, campaign, baseline)
            else:
                f = self._fit(h, campaign, screen)
                curves, blocks = f.curves_and_blocks(campaign)
            cands.append(CandidateResult(h, f, f.bic - baseline.bic, fit_error(curves, campaign),
                                         region_gain(loc, bblocks, blocks), g,
                                         screening=f.screening))
            timings[f"step {number} candidate {h.label}"] = time.perf_counter() - th
            if k == len(hyps) and fallback and fallback_needed(baseline, cands):
                hyps += fallback  # no linear effect explains it: try the nonlinear ones
                fallback = []
        timings[f"step {number} candidates"] = time.perf_counter() - t
        return cands


def diagnose_iter(damper: Damper, recordings: Sequence[SteppedSine], *,
                  seed: int | None = None, options: DiagnosisOptions = DiagnosisOptions()
                  ) -> Iterator[DiagnosisProgress | Diagnosis]:
    """Yield :class:`DiagnosisProgress` items, then the :class:`Diagnosis` (if not cancelled)."""
    job = Diagnoser(damper, recordings, seed=seed, options=options)
    yield from job
    if job.outcome is not None:
        yield job.outcome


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
