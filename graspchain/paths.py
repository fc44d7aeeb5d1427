"""Where the shipped files live: the ``trained/`` models next to the source tree.

Every default model path is built from :data:`TRAINED_DIR`; commands take a flag to use another
file.
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
TRAINED_DIR = REPO_ROOT / "trained"
