"""``python -m avianid.studies.sweep SPEC ...``: the ``avianid sweep`` command."""

import sys

from .cli import main

sys.exit(main())
