"""Scripted expert for the initial grasp and the stand-up (makes the demonstrations).

The expert reads the simulator's ground truth (:meth:`sim.tasks.sheet.SheetScene.sheet_state`:
the sheet's pose and contacts) -- privileged state no learned controller gets. It stands in for
the seed's human operator, who worked the gripper by hand: it looks after every motion and
decides the next one, and it ends a lift by watching the sheet, not by a planned distance.

Initial grasp: ``down`` to the ratchet-lock depth (a fixed amount: the right finger bends on the
sheet or table and its ratchet locks, the left fingernail ends just under the table top, outside
the edge), then ``close`` by ``d_close = 2 (y_sheet_edge - y_left_face) + 3 mm`` so that the nail
slides under the overhanging edge (each finger moves half the width change).

Stand-up, one primitive at a time, re-deciding after each from the new state:

* sheet held (touching a finger) and not yet lifted upright: ``up`` held like an operator's
  button -- the stage rises continuously while the expert watches the sheet and stops the
  motion the moment it stands ``lift_until_deg`` upright or leaves the fingers (the
  demonstrated amount is how far the stage actually went). The nail lifts the near edge, the
  far edge drags along the table towards the edge and the sheet turns upright; if it then
  still stands below 65 degrees the expert lifts again;
* standing (65-115 degrees) and held: if it hangs above the table, ``down`` to set it on its
  edge; then end;
* recovery -- the sheet lies flat again with its near edge at the table edge (it slipped off the
  nail): ``open`` back to the start width, ``down`` to the lock depth and ``close`` by a fresh
  ``d_close`` (a re-grasp), then on as before; a sheet tipped over, pushed away from the edge or
  fallen off the table cannot be recovered and the episode stops.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sim.tasks.sheet import STOP_CHECK_S, SheetScene


@dataclass
class ExpertTrace:
    """What the expert did: ``d_close`` of the initial grasp, the stand-up commands
    ``[(motion, amount_m)]``, the number of re-grasps (recoveries) and the outcome."""

    d_close_m: float = 0.0
    commands: list[tuple[str, float]] = field(default_factory=list)
    recoveries: int = 0
    success: bool = False
    reason: str = ""


MARGIN_M = 0.003
STANDING_GAP_M = 0.0015  # a standing sheet this far above the table is set down on its edge
LIFT_UNTIL_DEG = 90.0  # the expert lifts until the sheet stands this upright (scored standing: 65-115 deg)
LOST_S = 0.2           # a lift stops after the sheet has touched no finger this long
LIFT_MARGIN_M = 0.008   # how far the expert lifts on once the sheet stands upright
MAX_LIFT_M = 0.08       # the longest single lift (the stage stops there if the sheet never stands)


def closing_distance(scene: SheetScene) -> float:
    """The expert's d_close from the ground-truth edge position (m)."""
    s = scene.sheet_state()
    left_face = scene.gripper_y - scene.gripper.commanded_width / 2
    return float(np.clip(2 * (s.near_edge_y_m - left_face) + MARGIN_M, 0.004, 0.04))


def initial_grasp(scene: SheetScene, d_close: float, record: bool = False):
    """``down`` to the lock depth, then ``close`` by ``d_close``; returns (image at contact, frames)."""
    c = scene.config
    frames = scene.execute("down", c.approach_height_m - c.down_height_m, record)
    image = scene.back_image()
    frames += scene.execute("close", d_close, record)
    return image, frames


def _at_edge(scene: SheetScene, state) -> bool:
    """Flat again with its near edge within 5 mm of the table edge (a re-grasp can catch it)."""
    return state.tilt_deg < 20 and abs(state.near_edge_y_m - scene.edge_y) < 0.005 and state.table_contacts > 0


def next_command(scene: SheetScene, memory: dict | None = None,
                 lift_until_deg: float = LIFT_UNTIL_DEG) -> tuple[str, float] | None:
    """The expert's next stand-up primitive ``(motion, amount_m)``, ``None`` to end; raises
    StopIteration when lost. An ``up`` is a lift: its amount is the most the stage may rise and
    :func:`lifted_upright` ends it. ``memory``: the expert's own notes between calls (a re-grasp
    in progress, whether the sheet was lifted); ``lift_until_deg``: the tilt (degrees) the
    expert lifts the sheet to."""
    memory = {} if memory is None else memory
    s = scene.sheet_state()
    g, c = scene.gripper, scene.config
    z = g.target[2]
    if s.fallen:
        raise StopIteration("fell off the table")
    if memory.get("regrasp"):  # open -> down -> close, whatever touches on the way
        if g.commanded_width < c.open_width_m - 0.001:
            return "open", float(c.open_width_m - g.commanded_width)
        if z > c.down_height_m + 0.001:
            return "down", float(z - c.down_height_m)
        memory["regrasp"] = False
        return "close", closing_distance(scene)
    if s.held and s.vertical and (s.tilt_deg >= lift_until_deg or memory.get("lifted")):
        if s.lowest_m > STANDING_GAP_M and z > c.down_height_m + 0.001:
            return "down", float(min(s.lowest_m - 0.0005, z - c.down_height_m))
        return None
    if s.held and s.tilt_deg < lift_until_deg:
        amount = min(MAX_LIFT_M, c.max_height_m - z)
        if amount < 0.001:
            raise StopIteration("at the top of the stage")
        memory["lifted"] = True
        return "up", float(amount)
    if s.held or not _at_edge(scene, s):
        raise StopIteration("tipped over or stuck away from the edge")
    memory["regrasp"], memory["lifted"] = True, False  # flat again at the edge: re-grasp
    return next_command(scene, memory, lift_until_deg)


def lifted_upright(scene: SheetScene, lift_until_deg: float = LIFT_UNTIL_DEG,
                   margin_m: float = LIFT_MARGIN_M):
    """The stop rule of the expert's lift (a ``stop`` for :meth:`SheetScene.execute`): once the
    sheet stands ``lift_until_deg`` upright the stage goes on ``margin_m`` and stops (a sheet
    left short of standing falls back, a few millimetres too high do no harm); once it has
    touched no finger for ``LOST_S`` it stops at once (contacts flicker while the nail starts
    to lift, so one reading without contact is not a lost sheet)."""
    untouched_s = 0.0

    def stop() -> float | None:
        nonlocal untouched_s
        s = scene.sheet_state()
        untouched_s = 0.0 if s.held else untouched_s + STOP_CHECK_S
        if s.tilt_deg >= lift_until_deg:
            return margin_m
        return 0.0 if untouched_s >= LOST_S else None
    return stop


def run_expert(scene: SheetScene, max_commands: int = 12, record: bool = False,
               before_command=None, lift_until_deg: float = LIFT_UNTIL_DEG):
    """Initial grasp and stand-up by the expert. Returns ``(trace, initial_image, frames,
    per-frame motions, per-frame amounts)``; frames only when ``record``. ``before_command(k,
    motion)`` is called before the k-th stand-up command runs (the demonstrations use it to
    schedule disturbances)."""
    trace = ExpertTrace()
    trace.d_close_m = closing_distance(scene)
    image, _ = initial_grasp(scene, trace.d_close_m, record=False)
    frames, motions, amounts = [], [], []
    memory: dict = {}
    for k in range(max_commands):
        try:
            cmd = next_command(scene, memory, lift_until_deg)
        except StopIteration as stop:
            trace.reason = str(stop)
            break
        if cmd is None:
            break
        motion, amount = cmd
        trace.recoveries += motion == "open"  # a stand-up "open" only starts a re-grasp
        if before_command is not None:
            before_command(k, motion)
        z_before = scene.gripper.target[2]
        stop = lifted_upright(scene, lift_until_deg) if motion == "up" else None
        got = scene.execute(motion, amount, record, stop=stop)
        if stop is not None:  # the distance the lift actually went
            amount = float(scene.gripper.target[2] - z_before)
        if record:
            frames += got
            motions += [motion] * len(got)
            amounts += [amount] * len(got)
        trace.commands.append((motion, float(amount)))
    else:
        trace.reason = "too many commands"
    if record:  # the completed state of the last command
        frames.append(scene.back_image())
        motions.append(motions[-1] if motions else "close")
        amounts.append(amounts[-1] if amounts else 0.0)
    trace.success = scene.standing()
    if not trace.success and not trace.reason:
        trace.reason = "not standing after the hold"
    return trace, image, frames, motions, amounts
