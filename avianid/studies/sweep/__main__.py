"""``python -m avianid.studies.sweep SPEC ...``: the ``avianid sweep`` command."""

import sys

from .cli import main

if __name__ == "__main__":  # spawned pool workers import this module as __mp_main__
    sys.exit(main())
