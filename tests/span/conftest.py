"""Shared cases for the span tests: the bundled Aster 570 and the sample damper."""

from __future__ import annotations

from pathlib import Path

import pytest

from sbcore.modelfile import load_damper
from sbcore.resources import resource_path
from sbcore.span import SpanCase, load_span

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def aster() -> SpanCase:
    return load_span(resource_path("conductors", "aster570.json"))


@pytest.fixture(scope="session")
def sample_damper():
    return load_damper(ROOT / "sample_data" / "sample_damper.json")
