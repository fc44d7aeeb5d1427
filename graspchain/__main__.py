"""``python -m graspchain``: the ``graspchain`` command.

``graspchain`` is the shared base and imports no stage. This module is an entry point, not part
of the base (nothing imports it), so it may call the CLI: it imports ``grasping.cli.main`` only
when run, and ``import graspchain`` stays free of the stages.
"""

import sys

if __name__ == "__main__":
    from grasping.cli.main import main

    sys.exit(main())
