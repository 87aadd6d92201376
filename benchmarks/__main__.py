"""Entry point: ``python -m benchmarks [--quick] [--out DIR] [--only SECTION ...]``."""

from __future__ import annotations

import sys

from .suite import main

if __name__ == "__main__":
    sys.exit(main())
