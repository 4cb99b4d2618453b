"""``python -m gaittools``: the same entry point as tools/gaittool."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
