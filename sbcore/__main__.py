"""``python -m sbcore``: the same as the ``sbcore`` command."""

import sys

from .cli import main

if __name__ == "__main__":  # worker processes (forkserver) import this module again
    sys.exit(main())
