"""``python -m sim2d``: the command line for 2D scenes."""

import sys

from sim3d.cli import main as _main

from . import SCENE_DIR


def main(argv=None) -> int:
    return _main(argv, prog="sim2d", dim=2, scene_dir=SCENE_DIR)


if __name__ == "__main__":
    sys.exit(main())
