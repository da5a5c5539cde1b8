"""The diagnosis in plain words: where, how large, what is missing, why, by how much."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .decide import CandidateResult, Decision
from .evidence import Localisation, Mismatch
from .fits import FittedModel

__all__ = ["explain", "describe_parameters"]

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
        out.append(f"Verdict: no missing physics is reported, because {decision.reason}.")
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
        why += (f", {r.bic - best.bic:.0f} more than the runner-up, {r.hypothesis.label} "
                f"(delta BIC {r.delta_bic:.1f}, error {100 * r.error:.1f} %)")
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
