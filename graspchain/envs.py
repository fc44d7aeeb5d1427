"""graspchain's gymnasium environments, registered with gymnasium when this module is imported.

``import graspchain.envs`` then ``gymnasium.make(ID)`` for an ID of :data:`ENVIRONMENTS`
(``docs/envs.md``). The entry points are strings, so importing this module imports neither
``grasping`` nor ``sim``: gymnasium imports the environment's module at ``make``. gymnasium is
an optional dependency (the ``gym`` extra).
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError("graspchain.envs needs gymnasium: pip install 'graspchain[gym]'") from exc

ENVIRONMENTS = {
    "graspchain/Pour-v0": "grasping.envs.pour:PourEnv",
    "graspchain/ReactiveGrasp-v0": "grasping.envs.reactive:ReactiveGraspEnv",
    "graspchain/SheetStandUp-v0": "grasping.envs.sheet:SheetStandUpEnv",
}
"""Environment ID -> entry point (``module:class``)."""

for _id, _entry in ENVIRONMENTS.items():
    if _id not in gymnasium.registry:  # a second import (importlib reload) registers nothing twice
        gymnasium.register(id=_id, entry_point=_entry)
