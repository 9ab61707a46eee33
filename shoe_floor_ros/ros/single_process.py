"""Entry point of ``shoe-floor graph --single-process`` (all nodes in this one process) and of a
``@group`` of nodes: ``python -m shoe_floor_ros.ros.single_process PARAMS [GROUP]``."""

import sys

from shoe_floor_ros.ros.launcher import spin_all

if __name__ == "__main__":
    sys.exit(spin_all(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None))
