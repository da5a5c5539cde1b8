"""Tolerance distributions of a study: ``NAME=normal(0.80,0.01)`` and the like.

=========================== =============================================================
``normal(mean, sd)``        Gaussian
``uniform(lo, hi)``         uniform on [lo, hi)
``triangular(lo, mode, hi)`` triangular
``truncnormal(mean, sd, lo, hi)`` Gaussian cut to [lo, hi]
``lognormal(median, sigma)`` ln X Gaussian with mean ln(median) and standard deviation sigma
=========================== =============================================================

Values are in the unit of the parameter's name (``large.mass_kg``: kg).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["DISTRIBUTIONS", "Distribution", "Variation", "parse_variation"]

# name -> parameter names, in order
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "normal": ("mean", "sd"),
    "uniform": ("lo", "hi"),
    "triangular": ("lo", "mode", "hi"),
    "truncnormal": ("mean", "sd", "lo", "hi"),
    "lognormal": ("median", "sigma"),
}

_FORM = re.compile(r"^\s*([a-z_]+)\s*\((.*)\)\s*$")


@dataclass(frozen=True)
class Distribution:
    """One distribution: its name (:data:`DISTRIBUTIONS`) and its parameters."""

    kind: str
    parameters: tuple[float, ...]

    def __post_init__(self) -> None:
        names = DISTRIBUTIONS.get(self.kind)
        if names is None:
            raise ValueError(f"unknown distribution {self.kind!r}; expected one of "
                             + ", ".join(DISTRIBUTIONS))
        if len(self.parameters) != len(names):
            raise ValueError(f"{self.kind} takes {len(names)} numbers ({', '.join(names)}), "
                             f"got {len(self.parameters)}")
        if not all(math.isfinite(p) for p in self.parameters):
            raise ValueError("every number must be finite")
        p = dict(zip(names, self.parameters, strict=True))
        if "sd" in p and p["sd"] <= 0:
            raise ValueError("sd must be positive")
        if "sigma" in p and p["sigma"] <= 0:
            raise ValueError("sigma must be positive")
        if "median" in p and p["median"] <= 0:
            raise ValueError("median must be positive")
        if "lo" in p and not p["lo"] < p["hi"]:
            raise ValueError("lo must be below hi")
        if "mode" in p and not p["lo"] <= p["mode"] <= p["hi"]:
            raise ValueError("mode must lie between lo and hi")

    def __str__(self) -> str:
        return f"{self.kind}({','.join(f'{v:.10g}' for v in self.parameters)})"

    @property
    def mean(self) -> float:
        """The distribution's mean (the truncated normal's is computed by scipy)."""
        a = self.parameters
        if self.kind == "normal":
            return a[0]
        if self.kind == "uniform":
            return 0.5 * (a[0] + a[1])
        if self.kind == "triangular":
            return (a[0] + a[1] + a[2]) / 3
        if self.kind == "lognormal":
            return a[0] * math.exp(0.5 * a[1] ** 2)
        from scipy.stats import truncnorm

        return float(truncnorm.mean((a[2] - a[0]) / a[1], (a[3] - a[0]) / a[1], a[0], a[1]))

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent draws from ``rng``, shape (n,)."""
        a = self.parameters
        if self.kind == "normal":
            return rng.normal(a[0], a[1], n)
        if self.kind == "uniform":
            return rng.uniform(a[0], a[1], n)
        if self.kind == "triangular":
            return rng.triangular(a[0], a[1], a[2], n)
        if self.kind == "lognormal":
            return rng.lognormal(math.log(a[0]), a[1], n)
        from scipy.stats import truncnorm

        return truncnorm.rvs((a[2] - a[0]) / a[1], (a[3] - a[0]) / a[1], loc=a[0], scale=a[1],
                             size=n, random_state=rng)


@dataclass(frozen=True)
class Variation:
    """A model parameter (``spec/formats.md`` names) and how it varies."""

    name: str
    distribution: Distribution

    def __str__(self) -> str:
        return f"{self.name}={self.distribution}"


def parse_variation(text: str) -> Variation:
    """``NAME=DIST(a,b,…)`` -> :class:`Variation`.

    Raises
    ------
    InputError
        Not of that form, an unknown distribution, wrong count or invalid numbers.
    """
    name, sep, dist = text.partition("=")
    name = name.strip()
    m = _FORM.match(dist)
    if not sep or not name or m is None:
        raise InputError(f"--vary {text!r}: expected NAME=DIST(a,b), e.g. "
                         "large.mass_kg=normal(0.80,0.01)")
    try:
        numbers = tuple(float(t) for t in m.group(2).split(",")) if m.group(2).strip() else ()
    except ValueError:
        raise InputError(f"--vary {text!r}: the distribution's parameters must be numbers"
                         ) from None
    try:
        return Variation(name, Distribution(m.group(1), numbers))
    except ValueError as exc:
        raise InputError(f"--vary {text!r}: {exc}") from None
