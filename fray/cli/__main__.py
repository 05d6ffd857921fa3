"""`python -m fray.cli`: the same as the `fray` command."""

import sys

from . import main

sys.exit(main())
