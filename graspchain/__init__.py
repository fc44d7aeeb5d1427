"""Shared base of graspchain: errors, atomic file I/O, config loading, model files.

Every stage (``sim``, ``perception``, ``learning``, ``grasping``) may import this package; it
imports none of them.
"""

__version__ = "0.1.0"
"""The package version, its one source: pyproject reads it (``[tool.setuptools.dynamic]``), model
file sidecars record it."""
