"""``python -m sbgui``: the same as the ``sbgui`` command."""

from .app import main

raise SystemExit(main())
