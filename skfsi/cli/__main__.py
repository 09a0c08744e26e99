"""``python -m skfsi.cli``: the command line."""

import sys

from skfsi.cli import main

sys.exit(main())
