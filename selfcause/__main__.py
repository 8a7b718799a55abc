"""`python -m selfcause` is the `selfcause` command."""

import sys

from .cli import main

sys.exit(main())
