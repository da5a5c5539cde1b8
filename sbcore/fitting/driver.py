"""Fitting a model to recordings: the problem from the user's words, then :func:`solve`.

:func:`make_problem` turns a model, recordings and a parameter specification into a
:class:`~sbcore.fitting.problem.Problem`; :class:`Fitter` is the iterable job over
:func:`~sbcore.fitting.solve.solve` (for the GUI's worker thread); :func:`fit` runs it to
the end; :func:`fit_iter` yields its progress and finally the :class:`FitResult`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from ..errors import InputError
from ..model import Damper
from .problem import (
    HarmonicBalance,
    NoiseModel,
    ObjectiveKind,
    Problem,
    build_channels,
    recording_labels,
)
from .result import FitProgress, FitResult
from .solve import FitOptions, Solve
from .spec import FreeSpec, resolve_parameters

if TYPE_CHECKING:
    from ..recordings import SteppedSine

__all__ = ["FitOptions", "Fitter", "fit", "fit_iter", "harmonic_balance_of", "make_problem"]



def harmonic_balance_of(model: str | HarmonicBalance | None, damper: Damper
                        ) -> HarmonicBalance | None:
    """``"linear"`` -> None, ``"harmonic_balance"`` -> default settings; a model that
    carries nonlinear elements is always solved by harmonic balance."""
    if isinstance(model, HarmonicBalance):
        return model
    if model in (None, "linear"):
        return HarmonicBalance() if damper.nonlinear else None
    if model in ("harmonic_balance", "nonlinear", "hbm"):
        return HarmonicBalance()
    raise InputError(f"unknown model {model!r}; use 'linear' or 'harmonic_balance'")


def make_problem(
    damper: Damper,
    recordings: Sequence[SteppedSine],
    free: FreeSpec = None,
    *,
    per_recording: Sequence[str] = (),
    fixed: Mapping[str, float] | None = None,
    tied: Mapping[str, str] | None = None,
    objective: ObjectiveKind = "log",
    model: str | HarmonicBalance = "linear",
    channels: Sequence[str] | None = None,
    use_force: bool = True,
    frequency_range_hz: tuple[float, float] | None = None,
    noise: NoiseModel | None = None,
    calibration: bool = False,
) -> Problem:
    """The :class:`Problem` of a fit (parameters as for :func:`fit`)."""
    recordings = tuple(recordings)
    labels = recording_labels(recordings)
    layout = resolve_parameters(damper, free, labels, per_recording=per_recording,
                                fixed=fixed, tied=tied)
    hb = harmonic_balance_of(model, damper)
    chans = build_channels(layout.damper, recordings, channels=channels, use_force=use_force,
                           frequency_range_hz=frequency_range_hz, noise=noise)
    return Problem(layout, recordings, chans, objective, hb, calibration)


class Fitter:
    """A fit as an iterable job: ``for progress in job: ...``; then ``job.result``.

    Parameters are those of :func:`fit`.  :meth:`stop` (thread-safe: it only sets a
    flag) ends the job at the next evaluation; :attr:`result` then holds the best
    parameters found so far, with ``cancelled=True``.
    """

    def __init__(
        self,
        damper: Damper,
        recordings: Sequence[SteppedSine],
        free: FreeSpec = None,
        *,
        seed: int | None = None,
        options: FitOptions | None = None,
        callback: Callable[[FitProgress], object] | None = None,
        **problem: object,
    ) -> None:
        self.problem = make_problem(damper, recordings, free, **problem)  # type: ignore[arg-type]
        self.layout = self.problem.layout
        self.options = options or FitOptions()
        self._job: Solve = Solve(self.problem, (), self.options, seed=seed)
        self.seed = self._job.seed
        self._callback = callback

    def stop(self) -> None:
        """Cancel: the job ends soon and keeps the best parameters so far."""
        self._job.stop()

    @property
    def result(self) -> FitResult:
        return self._job.result

    def __iter__(self) -> Iterator[FitProgress]:
        for p in self._job:
            if self._callback is not None and self._callback(p):
                self._job.stop()
            yield p


def fit_iter(
    damper: Damper, recordings: Sequence[SteppedSine], free: FreeSpec = None, **kwargs: object
) -> Iterator[FitProgress | FitResult]:
    """Yield :class:`FitProgress` items, then the :class:`FitResult` as the last item.

    Keyword arguments are those of :func:`fit`; a ``callback`` returning true cancels
    (the result then holds the best parameters so far).
    """
    job = Fitter(damper, recordings, free, **kwargs)  # type: ignore[arg-type]
    yield from job
    yield job.result


def fit(
    damper: Damper,
    recordings: Sequence[SteppedSine],
    free: FreeSpec = None,
    *,
    per_recording: Sequence[str] = (),
    fixed: Mapping[str, float] | None = None,
    tied: Mapping[str, str] | None = None,
    objective: ObjectiveKind = "log",
    model: str | HarmonicBalance = "linear",
    channels: Sequence[str] | None = None,
    use_force: bool = True,
    frequency_range_hz: tuple[float, float] | None = None,
    noise: NoiseModel | None = None,
    seed: int | None = None,
    population: int | None = None,
    generations: int | None = None,
    polish: bool = True,
    options: FitOptions | None = None,
    callback: Callable[[FitProgress], object] | None = None,
) -> FitResult:
    """Identify model parameters from stepped-sine recordings.

    Genetic search over the free parameters (whole population in one vectorised model
    evaluation per generation), then a least-squares polish and standard errors from
    the Jacobian.

    Parameters
    ----------
    damper : Damper
        The model; its values are the start point and define the default bounds.
    recordings : sequence of SteppedSine
        Fitted together.
    free : sequence of FitParameter or str, or mapping name -> (lower, upper), optional
        Default: every cable's bending stiffness (bounds value / 4 .. value * 4) and
        damping coefficient (``eta`` 1e-3..1, ``eta_i_rad_s`` 0.05..60 rad/s).
    per_recording : sequence of str
        Free parameters fitted once per recording.
    fixed : mapping name -> value, optional
        Parameters set and held.
    tied : mapping name -> other name, optional
        Parameters held equal to another.
    objective : {"log", "paper"}
        Weighted log-magnitude + phase least squares, or the paper's error.
    model : {"linear", "harmonic_balance"} or HarmonicBalance
        The model; a damper with nonlinear elements is always solved by harmonic
        balance.
    channels : sequence of str, optional
        Sensor names (and ``"force"``) to fit; default all recorded.
    use_force : bool
        Fit recorded force (impedance) channels.
    frequency_range_hz : (float, float), optional
        Fit only steps in this band [Hz].
    noise : NoiseModel or None
        Fixed noise standard deviations (residual weights); default: every channel's
        noise estimated from the recordings (:func:`sbcore.quality.pooled_noise`), the
        weights of ``sbcore diagnose`` too.
    seed : int, optional
        Random seed; ``None`` draws one (recorded in the result).
    population, generations : int, optional
        GA size and length (override ``options``).
    polish : bool
        Least-squares polish after the GA.
    options : FitOptions, optional
    callback : callable, optional
        ``callback(progress)``; a true return value cancels, keeping the best so far.

    Returns
    -------
    FitResult

    Raises
    ------
    InputError
        Unknown parameter or channel, bad bounds, no data.
    """
    opts = options or FitOptions()
    changes: dict[str, object] = {"polish": polish}
    if population is not None:
        changes["population"] = population
    if generations is not None:
        changes["generations"] = generations
    opts = replace(opts, **changes)  # type: ignore[arg-type]
    job = Fitter(
        damper, recordings, free, per_recording=per_recording, fixed=fixed, tied=tied,
        objective=objective, model=model, channels=channels, use_force=use_force,
        frequency_range_hz=frequency_range_hz, noise=noise, seed=seed, options=opts,
        callback=callback,
    )
    for _ in job:
        pass
    return job.result
