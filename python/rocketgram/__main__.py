"""``python -m rocketgram``: see :mod:`rocketgram.cli`."""

import sys

from rocketgram.cli import main

sys.exit(main())
