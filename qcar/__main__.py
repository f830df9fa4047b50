"""``python -m qcar``: the same as the ``qcar`` console script."""

import sys

from qcar.cli import main

sys.exit(main())
