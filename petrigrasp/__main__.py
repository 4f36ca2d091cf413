"""``python -m petrigrasp`` is the command line."""

import sys

from petrigrasp.cli import main

sys.exit(main())
