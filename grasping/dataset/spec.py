"""Dataset job specs (TOML) and the registry of job kinds.

Every spec has ``kind``, ``name``, ``seed`` and a number of ``items`` it produces (scenes for
``tabletop``, trials for the other kinds); each kind's spec class lists its own fields. Load
with :func:`load_job`, which reports a bad field as ``FILE: field 'x': expected ..., got ...``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

from graspchain.config import from_mapping, read_toml, require
from graspchain.errors import FieldError
from sim.scene import CameraRanges, LightRanges, SceneConfig

# kind -> "module:SpecClass"; the module also defines ``make_item(spec, index, ctx) -> dict[str, bytes]``
KINDS: dict[str, str] = {
    "tabletop": "grasping.dataset.tabletop:TabletopJob",
    "sheet-demos": "grasping.dataset.sheet_demos:SheetDemosJob",
    "tactile": "grasping.dataset.tactile:TactileJob",
}


@dataclass(frozen=True)
class TabletopJob:
    """RGBD table scenes in BOP format (``datasets/tabletop*.toml``). ``full_masks``: the full
    silhouettes (``mask/``, ``bbox_obj``, ``px_count_all``, ``visib_fract``), drawn from the
    object models (on by default; off saves about 2 ms per object and view)."""

    kind: str
    name: str
    scenes: int
    seed: int = 0
    views_per_scene: int = 1
    split: str = "train"
    full_masks: bool = True
    camera: CameraRanges = CameraRanges()
    scene: SceneConfig = SceneConfig()
    light: LightRanges = LightRanges()  # randomised, shadows on in 80 % of scenes

    def __post_init__(self) -> None:
        require(self.kind == "tabletop", "kind", "'tabletop'", self.kind)
        require(bool(self.name) and "/" not in self.name, "name", "a non-empty name without '/'", self.name)
        require(1 <= self.scenes <= 10_000_000, "scenes", "a scene count in [1, 10000000]", self.scenes)
        require(0 <= self.seed < 2**63, "seed", "a non-negative integer", self.seed)
        require(1 <= self.views_per_scene <= 100, "views_per_scene", "an integer in [1, 100]", self.views_per_scene)
        require(self.split.isidentifier() and self.split != "models", "split",
                "a folder name such as 'train' or 'test' (not 'models', the models' folder)", self.split)

    @property
    def items(self) -> int:
        return self.scenes


def load_job(path: str | Path):
    """Parse a job spec file into its kind's spec class."""
    data = read_toml(path)
    kind = data.get("kind")
    if kind not in KINDS:
        raise FieldError("kind", "one of " + ", ".join(repr(k) for k in sorted(KINDS)),
                         kind if "kind" in data else _missing(), source=str(path))
    module, cls = KINDS[kind].split(":")
    return from_mapping(getattr(importlib.import_module(module), cls), data, source=str(path))


def _missing():
    from graspchain.errors import MISSING

    return MISSING
