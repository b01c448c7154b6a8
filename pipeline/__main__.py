"""``python -m pipeline``: the `wtl` command without its console script."""

import sys

from pipeline.cli import main

sys.exit(main())
