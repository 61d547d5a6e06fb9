"""``python -m flexmodal`` is the same as the ``flexmodal`` command."""

import sys

from flexmodal.cli import main

sys.exit(main())
