"""`python -m selfcause.cli` is the `selfcause` command."""

import sys

from . import main

sys.exit(main())
