"""The diagnosis in plain words: where, how large, what is missing, why, by how much."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .decide import CandidateResult, Decision
from .evidence import Localisation, Mismatch
from .fits import FittedModel
from .unexplained import channel_words

__all__ = ["explain", "describe_parameters", "noise_words"]

_EFFECT_WORDS = {
    "friction_hysteresis": "dry friction between the cable strands (stiffness falls and "
                           "damping changes with amplitude)",
    "cubic_stiffness": "an amplitude-dependent (cubic) stiffness without extra dissipation",
    "damping_law": "a different frequency dependence of the cable's loss factor",
    "sensor_mass": "the mass of an accelerometer",
    "clamp_compliance": "a clamp that is not rigid in rotation",
    "missing_arm": "the damper's other arm (cable and weight)",
}


def _num(v: float) -> str:
    return f"{v:.3g}"


def describe_parameters(c: CandidateResult) -> str:
    """The effect's own parameters with their standard errors, in words."""
    parts = []
    for name in c.hypothesis.own:
        v = c.fit.values.get(name, float("nan"))
        se = c.fit.standard_errors.get(name, float("nan"))
        if name in c.fit.result.at_bound:
            unc = " (at bound — not identified)"
        else:
            unc = f" +/- {_num(se)}" if np.isfinite(se) else " (uncertainty not identifiable)"
        parts.append(f"{name} = {_num(v)}{unc}")
    for key, word in c.hypothesis.words.items():
        parts.append(f"{key} = {word}")
    return ", ".join(parts)


def _summaries(regions: Sequence[Mismatch]) -> list[str]:
    """One sentence per kind of finding and channel, naming every recording it occurs in."""
    groups: dict[tuple[str, str], list[Mismatch]] = {}
    for m in regions:
        groups.setdefault((m.kind, m.channel), []).append(m)
    out = []
    for ms in groups.values():
        first = ms[0]
        if len(ms) == 1:
            out.append(first.description)
            continue
        others = ", ".join(m.dataset for m in ms[1:])
        out.append(f"{first.description} (likewise in {others})")
    return out


def noise_words(campaign: Any) -> str:
    """A sentence on the additive noise floors found (:func:`sbcore.quality.floor_noise`),
    empty when there is none: they weight the residuals, they are never a finding."""
    found = [(campaign.labels[c.recording], c.channel, n.floor_rel)
             for c, n in zip(campaign.channels, campaign.noise, strict=True) if n.floor > 0]
    if not found:
        return ""
    what = "; ".join(f"{channel_words(ch)} in {lab} "
                     f"{100 * rel:.2f} %" for lab, ch, rel in found)
    return (f"\n\nNoise: besides the relative noise, an additive noise floor was found "
            f"(white, independent of the reading; its size per component relative to the "
            f"recording's median reading): {what}. It is part of the noise model — the "
            f"readings where it dominates weigh less — and is never reported as physics.")


def explain(baseline: FittedModel, baseline_error: float, candidates: Sequence[CandidateResult],
            decision: Decision, loc: Localisation) -> str:
    """A paragraph for the engineer."""
    out = []
    if not decision.judged:
        return (f"Verdict: {decision.reason}. No missing physics "
                f"is reported, and none is ruled out: record more frequency steps (or "
                f"channels) and diagnose again.")
    regions = [m for m in loc.mismatches]
    out.append(f"The baseline model (cable bending stiffness and damping fitted to all "
               f"recordings) misses the data by {100 * baseline_error:.1f} % (rms relative "
               f"error), a reduced chi-square of {baseline.reduced_chi2:.2f} against the noise "
               f"estimated from the recordings themselves.")
    if regions:
        out.append(f"The mismatch is located in {len(regions)} region(s); the main ones: "
                   + "; ".join(_summaries(regions)[:3]) + ".")
    else:
        out.append("No band of any channel departs from the model by more than the noise.")
    if decision.verdict == "none":
        out.append(f"Verdict: no effect of the catalogue is claimed, because {decision.reason}.")
        if decision.leader is not None:
            c = candidates[decision.leader]
            out.append(f"The best extension tried was {c.hypothesis.label} "
                       f"(delta BIC {c.delta_bic:.1f}).")
        return " ".join(out)
    best = candidates[decision.best]  # type: ignore[index]
    out.append(f"What is missing: {_EFFECT_WORDS[best.effect]} — modelled as "
               f"{best.hypothesis.label}, with {describe_parameters(best)}.")
    why = f"It lowers BIC by {-best.delta_bic:.0f}"
    if decision.runner_up is not None:
        r = candidates[decision.runner_up]
        scr = ", screening fit against the linearised model" if r.screening else ""
        why += (f", {r.bic - best.bic:.0f} more than the runner-up, {r.hypothesis.label} "
                f"(delta BIC {r.delta_bic:.1f}, error {100 * r.error:.1f} %{scr})")
    g = best.generalisation
    if g is not None:
        why += (f"; refitted without each held-out part ({g.scheme}) it predicts the held-out "
                f"data with chi-square {g.candidate_chi2:.0f} against the baseline's "
                f"{g.baseline_chi2:.0f}")
    out.append(why + ".")
    out.append(f"Error before -> after: {100 * baseline_error:.1f} % -> {100 * best.error:.1f} % "
               f"(reduced chi-square {baseline.reduced_chi2:.2f} -> "
               f"{best.fit.reduced_chi2:.2f}).")
    return " ".join(out)


def headline(verdict: str, steps: Sequence[Any], baseline_error: float, final_error: float,
             unexplained: Sequence[Any], baseline_chi2: float, final_chi2: float, *,
             chain: bool = False, chain_regions: Sequence[Any] = (),
             swept: bool = False) -> str:
    """The finding in a test engineer's words: what was found, where, how big, how sure
    (``chain``: a ``none`` that needed the measurement chains' small errors,
    :mod:`.chain`, and ``swept`` also each recording's sweep, :mod:`.sweep`;
    ``chain_regions``: what the final model misses only as those errors would make it)."""
    if verdict == "none" and chain:
        sweep = ("each recording is allowed the transient of a continuous sweep (a "
                 "resonance read while the frequency moves) and " if swept else "")
        return (f"The model explains the recordings within their noise once {sweep}each "
                f"channel's measurement chain is allowed a small delay, gain drift and "
                f"cross-talk of the reference (fit error "
                f"{100 * baseline_error:.1f} %): nothing of the damper is missing.")
    if verdict == "none":
        return (f"The model explains the recordings within their noise (fit error "
                f"{100 * baseline_error:.1f} %): nothing is missing.")
    parts = []
    if steps:
        found = []
        for s in steps:
            c = s.candidate
            words = _EFFECT_WORDS.get(c.effect, c.effect)
            detail = ", ".join(f"{k} {v}" for k, v in c.hypothesis.words.items())
            found.append(words + (f" ({detail})" if detail else ""))
        sure = "clearly" if all(s.candidate.delta_bic < -100 for s in steps) else "with moderate confidence"
        parts.append(f"The model leaves out {len(steps)} thing{'s' if len(steps) > 1 else ''}, "
                     f"found {sure} and confirmed on held-out data: " + "; then ".join(found)
                     + f". With {'them' if len(steps) > 1 else 'it'} the fit error falls from "
                     f"{100 * baseline_error:.1f} % to {100 * final_error:.1f} %.")
    else:
        parts.append(f"The model misses the recordings (fit error {100 * baseline_error:.1f} %, "
                     f"{baseline_chi2:.1f} times the noise) and none of the catalogue effects, "
                     f"alone or together, removes the difference.")
    if unexplained:
        u = unexplained[0]
        what = channel_words(u.channel)
        where = f"{what} in {u.dataset}, {u.f_low_hz:.1f}-{u.f_high_hz:.1f} Hz"
        if u.pattern == "one_channel":
            why = "one channel alone: suspect its transducer, cable or mounting"
        elif u.pattern == "every_channel" and u.resonance_hz is not None:
            why = (f"a resonance near {u.resonance_hz:.1f} Hz in every channel: a part the "
                   f"model does not have")
        else:
            why = "no catalogue effect describes it"
        more = f" (and {len(unexplained) - 1} more region{'s' if len(unexplained) > 2 else ''})" \
            if len(unexplained) > 1 else ""
        parts.append(f"Still unexplained: {where} — {why}{more}.")
    elif steps:
        parts.append("Nothing is left beyond the noise" + (
            " and the measurement chains' small errors." if chain_regions else "."))
    if chain_regions:
        parts.append(chain_region_words(chain_regions))
    return " ".join(parts)


def chain_region_words(regions: Sequence[Any]) -> str:
    """Regions the final model misses only as the measurement chains' small errors would
    make them (:attr:`~.chain.ChainAllowance.corrected`), in words."""
    shown = "; ".join(f"{channel_words(u.channel)} in {u.dataset}, {u.f_low_hz:.1f}-"
                      f"{u.f_high_hz:.1f} Hz" for u in regions[:3])
    more = f" and {len(regions) - 3} more" if len(regions) > 3 else ""
    return (f"Where the recordings still differ ({shown}{more}) they differ as a channel's "
            f"small delay, slow gain drift or cross-talk of the reference would make them (an "
            f"anti-aliasing filter's phase, a conditioner's response, the acquisition's "
            f"channel-to-channel leakage): the measurement chain's, not the damper's.")


def ladder_words(steps: Sequence[Any], last: Decision, final: FittedModel) -> str:
    """The model building in words, with its statistics."""
    if not steps:
        return f"Nothing adopted: {last.reason}."
    lines = [f"Model building ({len(steps)} step{'s' if len(steps) > 1 else ''}):"]
    for s in steps:
        c = s.candidate
        g = c.generalisation
        folds = (f"; held out ({g.scheme}): chi-square {g.candidate_chi2:.0f} vs "
                 f"{g.baseline_chi2:.0f}, better in {g.improved_folds} of {g.folds}"
                 if g is not None else "")
        alone = ("; alone it explains less than half of the misfit beyond the noise "
                 "(adopted provisionally, kept because the steps after it explain the rest)"
                 if s.decision.provisional else "")
        lines.append(f"  {s.number}. {c.hypothesis.label}: error {100 * s.error_before:.1f} % "
                     f"-> {100 * s.error_after:.1f} %, delta BIC {c.delta_bic:.1f}, reduced "
                     f"chi-square {s.reduced_chi2_before:.2f} -> {c.fit.reduced_chi2:.2f}{folds}"
                     f"{alone}")
    if last is not steps[-1].decision:
        stop = last.reason
    elif final.reduced_chi2 <= 1.25:
        stop = "the model explains the recordings within their noise"
    else:
        stop = "the step limit"
    lines.append(f"Stopped: {stop} (final reduced chi-square {final.reduced_chi2:.2f}).")
    return "\n".join(lines)
