"""`python -m skyline.cli`: the `skyline` command."""

import sys

from skyline.cli import main

sys.exit(main())
