"""``python -m sim3d``: the command line for 3D scenes."""

import sys

from .apps.cli import main as _main
from .frontend import FRONT_END


def main(argv=None) -> int:
    return _main(argv, FRONT_END)


if __name__ == "__main__":
    sys.exit(main())
