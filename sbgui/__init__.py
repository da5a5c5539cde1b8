"""sbgui — the vibration-lab application on top of sbcore (PySide6 + pyqtgraph).

The GUI holds no numerics: every number it shows comes from :mod:`sbcore`.  Qt-free
state lives in :mod:`sbgui.project` and :mod:`sbgui.components`; Qt views in
:mod:`sbgui.panels` subscribe to it.
"""

__all__: list[str] = []
