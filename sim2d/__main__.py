"""``python -m sim2d``: the command line for 2D scenes."""

import sys

from sim3d.apps.cli import main as _main

from .frontend import FRONT_END


def main(argv=None) -> int:
    return _main(argv, FRONT_END)


if __name__ == "__main__":
    sys.exit(main())
