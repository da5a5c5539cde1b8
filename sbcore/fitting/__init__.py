"""Parameter identification: genetic algorithm, objectives, local polish, results."""

from __future__ import annotations

from .ga import GAProgress, GAResult, GeneticSolver

__all__ = ["GAProgress", "GAResult", "GeneticSolver"]
