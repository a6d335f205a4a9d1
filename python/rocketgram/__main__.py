"""``python -m rocketgram``: the ``rocketgram`` command (:mod:`rocketgram.cli`)."""

import sys

from rocketgram.cli import main

sys.exit(main())
