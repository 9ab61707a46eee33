"""Entry point of ``shoe-floor graph --single-process``: all nodes in this one process."""

import sys

from shoe_floor_ros.ros.launcher import spin_all

if __name__ == "__main__":
    sys.exit(spin_all(sys.argv[1]))
