"""``python -m sim3d``: the command line for 3D scenes."""

import sys

from . import SCENE_DIR
from .cli import main as _main


def main(argv=None) -> int:
    return _main(argv, prog="sim3d", dim=3, scene_dir=SCENE_DIR)


if __name__ == "__main__":
    sys.exit(main())
