"""``python -m granular_slip``: the command line of :mod:`granular_slip.cli`."""
import sys

from granular_slip.cli import main

sys.exit(main())
