"""``python -m layerjam``: the ``layerjam`` command (``verify.cli``)."""

import sys

from verify.cli import main

if __name__ == "__main__":
    sys.exit(main())
