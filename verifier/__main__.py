"""``python -m graspcert.verifier TRACE...``: the same as ``graspcert-verify``."""

import sys

from graspcert.verifier.cli import main

if __name__ == "__main__":
    sys.exit(main())
