"""``python -m comparison.cli``: the ``gelsheets`` command."""

import sys

from . import main

sys.exit(main())
