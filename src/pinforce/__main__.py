"""``python -m pinforce``: the same as the ``pinforce`` command."""

import sys

from pinforce.cli import main

sys.exit(main())
