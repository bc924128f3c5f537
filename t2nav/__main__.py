"""``python -m t2nav`` is the same as the ``t2nav`` command."""

import sys

from t2nav.cli import main

sys.exit(main())
