"""The stepping loop against Pinocchio's own cost.

Usage: ``python benchmarks/bench_step.py [--json FILE] [--quick]``.

A thin script over :mod:`pinforce.bench`; ``pinforce bench`` runs the same.
"""

import sys

from pinforce.bench import main

if __name__ == "__main__":
    sys.exit(main())
