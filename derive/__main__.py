"""``python -m derive [--check]``: regenerate generated/ or check it is fresh."""

import sys

from derive.cli import main

sys.exit(main())
