"""``python -m mpsframe``: the same command line as ``mpsframe``."""

import sys

from mpsframe.cli import main

sys.exit(main())
