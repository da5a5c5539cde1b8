"""``python -m sbgui``: the same as the ``sbgui`` command."""

from .app import main

if __name__ == "__main__":  # worker processes (forkserver) import this module again
    raise SystemExit(main())
