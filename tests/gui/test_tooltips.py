"""Every control on the span, characteristic-test and batch pages says what it does (issue 12:
a lab tool explains its fields; the Model, Fit and Diagnosis pages were checked by the mouse
sweep)."""

from __future__ import annotations

import pytest
from PySide6.QtCore import QPoint

from sbgui.project import Project

from .interact import controls_without_tooltip, hover


@pytest.mark.parametrize("page", ["span_panel", "characteristic_page"])
def test_every_control_of_a_page_has_a_tooltip(make_window, half_model, campaign, page) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    panel = getattr(window, page)
    window.tabs.setCurrentWidget(panel)
    assert controls_without_tooltip(panel) == []


def test_every_control_of_the_batch_page_has_a_tooltip(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    panel = window._batch_page()  # noqa: SLF001 - the page the Batch tab shows
    window.tabs.setCurrentWidget(panel)
    assert controls_without_tooltip(panel) == []


def test_hovering_a_span_field_shows_what_it_is(make_window, half_model, qtbot) -> None:
    window = make_window(Project(half_model))
    panel = window.span_panel
    window.tabs.setCurrentWidget(panel)
    field = panel.fields["diameter_m"]
    assert "outer diameter" in hover(field, QPoint(12, field.height() // 2), qtbot)
