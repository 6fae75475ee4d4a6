"""``python -m birs_core`` is the ``birs`` command."""

import sys

from birs_core.cli import main

sys.exit(main())
