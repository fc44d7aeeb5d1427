"""``graspchain demo``: the whole chain on the shipped models, from one rendered image to physics.

1. **Scene.** A seeded table scene with one bottle (``bottle-d``, unseen in training) and one
   boxed sheet (``pillbox``), rendered by a RealSense-D435-like camera with its depth noise; the
   image is written as ``rgb.png``, ``depth.png`` and ``camera.json`` (BOP keys).
2. **Perception and plans** (exactly what ``graspchain infer`` does): the objects, the
   bottle's geometry and its ``grasp`` (global BO model, seed 001) and ``impedance`` (GMM
   stability model, seed 002) blocks; the sheet's pose and size. ``overlay.png`` shows them.
3. **Execution**, each in its own pybullet world with the physical object at its true pose
   (what the world holds; never given to a decision):

   - ``pour``: the Hey-5-like hand grasps the bottle at the *perceived* base position, grasp
     height and radius with the global model's actuator targets, lifts, pours (45° and 100°)
     and places it back (:func:`sim.tasks.pour.run_trial`);
   - ``impedance``: the three-fingertip impedance hand holds the same bottle, empty, at the
     planned stiffness while liquid is poured in at ``liquid_rate_kgps`` until the grasp
     slips steadily, is lost, or 200 g are in; once with the GMM monitoring and adapting
     the grasp (:class:`grasping.stability.adaptation.GraspAdaptation`, :data:`DEMO_CONTROLLER`) and
     once without, so the liquid
     held is compared in one run (the seed's Table II protocol, one run each);
   - ``sheet``: the sheet's learned initial grasp (AE + GRNN on the back IR image), the
     key-state stand-up and, when it stands, the Safe-BO rotation (seed 003).

``result.json`` holds the infer result, every part's outcome and the wall times;
``trace.png`` plots the liquid held and the stiffness over time and the rotation's trials.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from graspchain.errors import InputError, PerceptionError
from graspchain.io import atomic_write_bytes, atomic_write_json, ensure_writable_dir
from grasping.dataset import bop
from perception.observations import Bottle, Observation, Sheet
from sim.depth_sensor import PRESETS as CAMERA_PRESETS
from sim.scene import CameraRanges, ObjectGroup, SceneConfig, build_scene, sample_scene, sample_view, settle
from sim.world import World

DEMO_BOTTLE = "bottle-d"
DEMO_SHEET = "pillbox"
DEMO_CONTROLLER = "stiffness-only"
"""The adaptation controller of the impedance part (:data:`grasping.stability.adaptation.PRESETS`): the one
that meets the Table II target (docs/stability.md)."""
DEMO_SCENE = SceneConfig(objects=(ObjectGroup(DEMO_BOTTLE, (1, 1)), ObjectGroup(DEMO_SHEET, (1, 1))),
                         min_objects=2, max_objects=2, sheet_at_edge=1.0, area_m=(0.35, 0.25))
DEMO_CAMERA = CameraRanges(presets=("realsense-d435",), distance_m=(0.95, 0.95), elevation_deg=(55.0, 55.0),
                           azimuth_deg=(0.0, 0.0), roll_deg=(0.0, 0.0), target_jitter_m=0.0)
PARTS = ("pour", "impedance", "sheet")
DEFAULT_SEED = 4
"""A scene seed where every part succeeds (docs/scale.md gives the outcomes over seeds 0-5)."""


@dataclass
class RenderedScene:
    world: World
    bodies: list[int]
    scene: object
    camera: object
    rgb: np.ndarray
    depth: np.ndarray
    preset: str


def render_demo_scene(seed: int = DEFAULT_SEED, noise: bool = True) -> RenderedScene:
    """Build the demo scene from ``seed`` and render it; the caller owns (and closes) the world."""
    rng = np.random.default_rng([seed])
    world = World(seed=seed)
    scene = sample_scene(DEMO_SCENE, rng, world.config.table)
    bodies = build_scene(world, scene)
    settle(world, 0.3)
    preset, camera = sample_view(DEMO_CAMERA, rng, scene)
    frame = camera.render(world.bullet, scene.light)
    sensor = CAMERA_PRESETS[preset].noise
    depth = sensor.apply(frame.depth, rng) if noise else frame.depth
    return RenderedScene(world, bodies, scene, camera, frame.rgb, depth, preset)


def write_rgbd(out: Path, rgb: np.ndarray, depth: np.ndarray, camera) -> dict[str, Path]:
    """Write ``rgb.png``, ``depth.png`` and ``camera.json`` into ``out``."""
    out = ensure_writable_dir(out)
    intr = camera.intrinsics
    paths = {"rgb": out / "rgb.png", "depth": out / "depth.png", "camera": out / "camera.json"}
    atomic_write_bytes(paths["rgb"], bop.rgb_png(rgb))
    atomic_write_bytes(paths["depth"], bop.depth_png(depth))
    atomic_write_json(paths["camera"], bop.camera_entry(intr.K, camera.R, camera.t, intr.width, intr.height))
    return paths


def _truth(rendered: RenderedScene) -> dict:
    """True poses and sizes of the scene's objects (for the report's "true" column and for
    placing the physical objects of the execution worlds; no decision reads them)."""
    b = rendered.world.bullet
    out = {}
    for obj, body in zip(rendered.scene.objects, rendered.bodies):
        pos, orn = b.getBasePositionAndOrientation(body)
        yaw = float(b.getEulerFromQuaternion(orn)[2])
        entry = {"name": obj.spec.name, "position_m": [round(float(v), 5) for v in pos], "yaw_rad": round(yaw, 4)}
        if obj.spec.name == DEMO_BOTTLE:
            z, r = obj.spec.grasp_point()
            entry.update(height_m=obj.spec.height_m, grasp_radius_m=round(float(r), 5), grasp_height_m=round(float(z), 5))
        else:
            entry["size_m"] = [float(v) for v in obj.spec.size_m]
        out["bottle" if obj.spec.name == DEMO_BOTTLE else "sheet"] = entry
    return out


def _pick(objects: list[Observation], kind: type) -> Bottle | Sheet | None:
    """The best-scoring perceived object of class ``kind`` (``Bottle`` or ``Sheet``), if any."""
    found = [o for o in objects if isinstance(o, kind)]
    return max(found, key=lambda o: o.score) if found else None


# -- the parts ----------------------------------------------------------------------------------------
def pour_part(bottle: Bottle, block: dict, truth: dict, seed: int) -> dict:
    """The Hey-5 pour at the perceived target with the ``grasp`` block's actuator targets."""
    from sim.objects.squeezable import squeezable
    from sim.tasks.pour import GraspParams, GraspTarget, PourConfig, run_trial

    if "error" in block:
        return {"skipped": block["error"]}
    target = GraspTarget(bottle.position_m, bottle.grasp_height_m, bottle.grasp_radius_m)
    theta = GraspParams.from_array([block["thumb_rad"], block["index_rad"], block["mrl_rad"], block["height_offset_m"]])
    x, y = truth["position_m"][:2]
    result = run_trial(squeezable(DEMO_BOTTLE), (x, y, 0.0), target, theta, PourConfig(), yaw=truth["yaw_rad"],
                       seed=seed)
    return {"theta": [round(float(v), 4) for v in theta.to_array()], **result.to_dict()}


def _hold_while_filling(setup, pipeline, rate_kgps: float, full_kg: float, slip_mps: float = 0.002,
                        steady_s: float = 0.3, sample_hz: float = 100.0, seed: int = 0,
                        controller: str = DEMO_CONTROLLER) -> dict:
    from grasping.stability.adaptation import PRESETS, GraspAdaptation
    from grasping.stability.supported_weight import SteadySlip
    from grasping.stability.trial import record_trial
    from sim.tasks.impedance_grasp import build_grasp

    with World(seed=seed) as world:
        grasp = build_grasp(world, setup)
        controller = GraspAdaptation(pipeline, PRESETS[controller]) if pipeline is not None else None
        slip = SteadySlip(slip_mps, max(1, int(round(steady_s * sample_hz))))
        rec = record_trial(world, grasp, (full_kg - setup.mass_kg) / rate_kgps, sample_hz, controller=controller,
                           mass_rate_kgps=rate_kgps, stop=slip)
    ended, held = slip.outcome(rec, setup.mass_kg, unbroken="filled")
    return {"ended": ended, "liquid_held_kg": round(held - setup.mass_kg, 4),
            "final_stiffness_npm": [round(float(v), 1) for v in (rec.arrays["K"][-1] if rec.n else setup.stiffness_npm)],
            "modes": controller.counts if controller is not None else None, "sim_s": round(rec.n / sample_hz, 2),
            "trace": {"t": rec.arrays["t"].tolist(), "mass_kg": rec.arrays["mass"].tolist(),
                      "K_npm": rec.arrays["K"].mean(axis=1).tolist() if rec.n else []}}


def impedance_part(block: dict, seed: int, rate_kgps: float, up_to_kg: float = 0.2) -> dict:
    """The impedance hand holds the empty bottle at the planned stiffness (the bottle's
    ``impedance`` block) while liquid is added, with and without the GMM's monitoring and
    adaptation."""
    from grasping.stability.impedance_plan import DEFAULT_MODEL, load_pipeline
    from sim.tasks.impedance_grasp import GraspSetup
    from sim.objects import get

    if "error" in block:
        return {"skipped": block["error"]}
    spec = get(DEMO_BOTTLE)
    k = tuple(float(v) for v in block["stiffness"])
    setup = GraspSetup(DEMO_BOTTLE, float(spec.empty_mass_kg), k, sensor_seed=seed)
    full = float(spec.empty_mass_kg + min(spec.liquid_mass_kg, up_to_kg))
    out = {"planned_stiffness_npm": list(k), "rate_kgps": rate_kgps, "up_to_kg": round(full - spec.empty_mass_kg, 4),
           "controller": DEMO_CONTROLLER}
    out["adaptive"] = _hold_while_filling(setup, load_pipeline(str(DEFAULT_MODEL)), rate_kgps, full, seed=seed)
    out["fixed"] = _hold_while_filling(setup, None, rate_kgps, full, seed=seed)
    return out


def sheet_part(seed: int) -> dict:
    """Learned initial grasp + stand-up of the demo sheet, then Safe-BO rotation if it stands."""
    from grasping.sheet.rotation import rotation_json
    from grasping.sheet.rotation import optimise_rotation
    from grasping.sheet.models import SheetModels
    from grasping.sheet.standup import episode, to_json
    from sim.objects import get

    models = SheetModels.load()
    stand = episode(DEMO_SHEET, models, seed)
    out = {"stand_up": to_json(stand)}
    if stand.success:
        t0 = time.perf_counter()
        run = optimise_rotation(get(DEMO_SHEET), seed=seed)
        out["rotation"] = {**rotation_json(run), "seconds": round(time.perf_counter() - t0, 2)}
    return out


# -- the run --------------------------------------------------------------------------------------------
def run_demo(out: str | Path, seed: int = DEFAULT_SEED, parts=PARTS, liquid_rate_kgps: float = 0.02,
             log: Callable[[str], None] | None = None) -> dict:
    """Run the demo (module doc) and write its files into ``out``; returns ``result.json``'s content."""
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        raise InputError(f"--parts: expected a subset of {', '.join(PARTS)}, got {', '.join(unknown)}")
    say = log or (lambda msg: None)
    t_all = time.perf_counter()
    folder = ensure_writable_dir(Path(out))
    timings: dict[str, float] = {}

    t0 = time.perf_counter()
    rendered = render_demo_scene(seed)
    try:
        truth = _truth(rendered)
        paths = write_rgbd(folder, rendered.rgb, rendered.depth, rendered.camera)
    finally:
        rendered.world.close()
    timings["scene_s"] = time.perf_counter() - t0
    say(f"scene (seed {seed}): {truth['bottle']['name']}, {truth['sheet']['name']}; camera {rendered.preset}")

    t0 = time.perf_counter()
    objects, infer = _perceive(folder, paths)
    timings["perceive_and_plan_s"] = time.perf_counter() - t0
    bottle, sheet = _pick(objects, Bottle), _pick(objects, Sheet)
    blocks = infer["objects"][bottle.id] if bottle else {}  # ids are the objects' indices
    say(f"perceived: {len(infer['objects'])} objects ({'bottle' if bottle else 'no bottle'}, "
        f"{'sheet' if sheet else 'no sheet'})")

    achieved: dict = {}
    runners = {"pour": lambda: pour_part(bottle, blocks["grasp"], truth["bottle"], seed) if bottle
               else {"skipped": "no bottle seen"},
               "impedance": lambda: impedance_part(blocks["impedance"], seed, liquid_rate_kgps) if bottle
               else {"skipped": "no bottle seen"},
               "sheet": lambda: sheet_part(seed)}
    for name in parts:
        t0 = time.perf_counter()
        achieved[name] = runners[name]()
        timings[f"{name}_s"] = time.perf_counter() - t0
        say(f"{name}: done in {timings[f'{name}_s']:.1f} s")
    timings["total_s"] = time.perf_counter() - t_all
    result = {"seed": seed, "camera_preset": rendered.preset, "truth": truth, "infer": infer,
              "achieved": achieved, "timings_s": {k: round(v, 2) for k, v in timings.items()},
              "files": {**{k: str(v) for k, v in paths.items()}, "overlay": str(folder / "overlay.png"),
                        "result": str(folder / "result.json")}}
    trace = _plot_trace(achieved, folder / "trace.png")
    if trace:
        result["files"]["trace"] = str(trace)
    atomic_write_json(folder / "result.json", without_traces(result))
    return result


def _perceive(folder: Path, paths: dict) -> tuple[list[Observation], dict]:
    """``graspchain infer`` on the files just written (read back: the chain sees only them):
    the perceived objects and the infer JSON (with the chain's blocks)."""
    import cv2

    from grasping.chain import infer_json
    from perception import io as pio
    from perception.overlay import draw
    from perception.pipeline import analyse

    rgb = pio.read_rgb(paths["rgb"])
    depth = pio.read_depth(paths["depth"], (rgb.shape[1], rgb.shape[0]))
    camera = pio.read_camera(paths["camera"])
    try:
        analysis = analyse(rgb, pio.depth_to_metres(depth, camera.depth_scale), camera.K, camera.R, camera.t)
    except PerceptionError as exc:
        raise exc.with_source(str(paths["depth"])) from None
    result = infer_json(analysis.frame, analysis.objects)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(draw(rgb, analysis), cv2.COLOR_RGB2BGR))
    atomic_write_bytes(folder / "overlay.png", buf.tobytes())
    return analysis.objects, result


def without_traces(result: dict) -> dict:
    """``result`` without the impedance runs' time series (they go to the trace plot)."""
    out = dict(result)
    imp = result["achieved"].get("impedance")
    if imp and "adaptive" in imp:
        out["achieved"] = {**result["achieved"],
                           "impedance": {k: ({kk: vv for kk, vv in v.items() if kk != "trace"} if isinstance(v, dict)
                                             else v) for k, v in imp.items()}}
    return out


def _plot_trace(achieved: dict, path: Path) -> Path | None:
    """Liquid held and mean stiffness over time (impedance part) and the rotation trials."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    imp = achieved.get("impedance") or {}
    rot = (achieved.get("sheet") or {}).get("rotation")
    panels = int("adaptive" in imp) * 2 + int(rot is not None)
    if not panels:
        return None
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 3.4), squeeze=False)
    k = 0
    if "adaptive" in imp:
        for label, run in (("GMM adaptation", imp["adaptive"]), ("fixed stiffness", imp["fixed"])):
            tr = run["trace"]
            axes[0, 0].plot(tr["t"], 1e3 * (np.asarray(tr["mass_kg"]) - tr["mass_kg"][0]), label=f"{label}: {run['ended']}")
            axes[0, 1].plot(tr["t"], tr["K_npm"], label=label)
        axes[0, 0].set(xlabel="time (s)", ylabel="liquid in the bottle (g)", title="impedance hand, filling")
        axes[0, 1].set(xlabel="time (s)", ylabel="mean stiffness (N/m)", title="stiffness")
        axes[0, 0].legend(fontsize=7)
        axes[0, 1].legend(fontsize=7)
        k = 2
    if rot is not None:
        J = [t["J"] for t in rot["explored"]]
        fallen = [t["fallen"] for t in rot["explored"]]
        ax = axes[0, k]
        ax.plot(range(1, len(J) + 1), J, "o-", label="rotation")
        for i, f in enumerate(fallen):
            if f:
                ax.plot([i + 1], [J[i]], "rx", ms=10)
        downs = [(i + 1, t["J"], 90.0 - abs(90.0 - t["set_down_theta_deg"]))
                 for i, t in enumerate(rot["explored"]) if t.get("set_down")]
        for n, (i, before, after) in enumerate(downs):
            ax.annotate("", xy=(i, after), xytext=(i, before), arrowprops={"arrowstyle": "->", "color": "C1"})
            ax.plot([i], [after], "*", color="C1", ms=11, label="after the set-down" if n == 0 else None)
        ax.axhline(85, color="0.6", ls="--", lw=0.8)
        ax.set_xticks(range(1, len(J) + 1))
        ax.legend(fontsize=7, loc="lower right")
        ax.set(xlabel="Safe-BO trial", ylabel="J (deg)", title="sheet rotation", ylim=(-5, 95))
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path.with_suffix(".tmp.png"), dpi=90)
    plt.close(fig)
    path.with_suffix(".tmp.png").replace(path)
    return path
