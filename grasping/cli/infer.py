"""``graspchain infer``: objects and geometry from one RGBD image (JSON on stdout).

    graspchain infer --rgb RGB.png|.jpg --depth DEPTH.png|.npy --camera CAMERA.json [--out result.json]
                     [--overlay o.png] [--cloud cloud.ply]
    graspchain infer --scene DIR [--view N] [--out result.json] [--overlay o.png] [--cloud cloud.ply]

``--camera`` is a BOP ``scene_camera`` entry (our own camera form) or a BOP dataset's root
``camera.json``; ``--depth`` a 16-bit PNG or float metres in a ``.npy`` (see
``perception/io.py``). ``--scene`` reads a BOP scene folder: ``DIR/scene_camera.json`` (view
``N``, default 0), ``DIR/rgb/NNNNNN.png`` (or ``.jpg``) and ``DIR/depth/NNNNNN.png``. The JSON
contract is in ``docs/perception.md``. Bad input: one line naming the file, exit code 2.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from grasping.cli.common import int_in


def register(top, groups) -> None:
    parser = top.add_parser("infer", help="segment bottles and sheets in one RGBD image and measure them",
                            description="Objects and geometry from one RGBD image; JSON on stdout.")
    src = parser.add_argument_group("input (either --rgb/--depth/--camera or --scene)")
    src.add_argument("--rgb", help="8-bit colour PNG or JPEG")
    src.add_argument("--depth", help="16-bit depth PNG (0 = no reading) or float32/float64 metres in a .npy "
                                     "(NaN or 0 = no reading)")
    src.add_argument("--camera", help="camera JSON: a BOP scene_camera entry (cam_K, depth_scale, optional "
                                      "cam_R_w2c, cam_t_w2c, ...) or a BOP root camera.json (fx, fy, cx, cy, ...)")
    src.add_argument("--scene", help="BOP scene folder (scene_camera.json, rgb/ PNG or JPEG, depth/)")
    src.add_argument("--view", type=int_in(0, 999999, "a view id"), default=None, help="view id in --scene (default 0)")
    parser.add_argument("--out", help="also write the JSON result to this file")
    parser.add_argument("--overlay", help="write an overlay PNG (masks, axes, radii, rectangles, labels)")
    parser.add_argument("--cloud", help="write the segmented objects' points as a coloured binary PLY "
                                        "(metres, in the output frame)")
    parser.add_argument("--global-model", default=None,
                        help="global BO model for the bottles' grasp block (default trained/global-bo.npz)")
    parser.add_argument("--stability-model", default=None,
                        help="stability GMM for the impedance block (default trained/stability-gmm.npz)")
    parser.add_argument("--sheet-back-image", default=None,
                        help="the soft gripper's back IR image (8-bit grey PNG, 256x192) at the lock depth: "
                             "adds the sheets' grasp block (seed 003)")
    parser.add_argument("--no-plans", action="store_true", help="perception only: no grasp/impedance blocks")
    parser.set_defaults(func=_infer)


def _paths(args: argparse.Namespace) -> tuple[Path, Path, Path, int | None]:
    from graspchain.errors import InputError

    files = (args.rgb, args.depth, args.camera)
    if args.scene:
        if any(files):
            raise InputError("--scene: expected either --scene or --rgb/--depth/--camera, not both")
        view = 0 if args.view is None else args.view
        scene = Path(args.scene)
        if not scene.is_dir():
            raise InputError("scene folder not found (expected a BOP scene folder)", source=str(scene))
        rgb = scene / "rgb" / f"{view:06d}.png"
        if not rgb.exists() and rgb.with_suffix(".jpg").exists():
            rgb = rgb.with_suffix(".jpg")
        return rgb, scene / "depth" / f"{view:06d}.png", scene / "scene_camera.json", view
    if args.view is not None:
        raise InputError("--view: only with --scene")
    if not all(files):
        missing = [f"--{n}" for n, v in zip(("rgb", "depth", "camera"), files) if not v]
        raise InputError(f"expected --rgb, --depth and --camera (or --scene); missing {', '.join(missing)}")
    return Path(args.rgb), Path(args.depth), Path(args.camera), None


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse unusable ``--out``/``--overlay``/``--cloud`` names before any work."""
    from graspchain.errors import OutputError

    named = [(flag, target) for flag, target in (("--out", args.out), ("--overlay", args.overlay),
                                                 ("--cloud", args.cloud)) if target]
    for flag, target in named:
        if Path(target).is_dir():
            raise OutputError(f"{flag}: expected a file name, got a folder", source=target)
    for flag, target, suffix in (("--overlay", args.overlay, ".png"), ("--cloud", args.cloud, ".ply")):
        if target and Path(target).suffix.lower() != suffix:
            raise OutputError(f"{flag}: expected a file name ending in {suffix}, got {Path(target).suffix or 'none'}",
                              source=target)
    for i, (flag, target) in enumerate(named):
        for other, earlier in named[:i]:
            if os.path.realpath(target) == os.path.realpath(earlier):
                raise OutputError(f"{flag}: expected a file other than {other}", source=target)


def _infer(args: argparse.Namespace) -> int:
    import cv2

    from graspchain.errors import InputError, OutputError
    from graspchain.io import atomic_write_files, dumps_json
    from grasping.cli.common import emit_json
    from perception import io as pio
    from perception.overlay import draw
    from perception.pipeline import analyse

    rgb_path, depth_path, cam_path, view = _paths(args)
    _check_outputs(args)
    rgb = pio.read_rgb(rgb_path)
    depth = pio.read_depth(depth_path, (rgb.shape[1], rgb.shape[0]))
    camera = pio.read_camera(cam_path) if view is None else pio.read_scene_camera(cam_path, view)
    pio.check_size(camera, rgb, str(cam_path))
    depth_m = pio.depth_in_metres(depth, camera, str(cam_path))
    try:
        analysis = analyse(rgb, depth_m, camera.K, camera.R, camera.t)
    except InputError as exc:
        raise exc.with_source(str(depth_path)) from None
    if args.no_plans:
        result = analysis.to_json()
    else:
        from grasping.chain import GLOBAL_BO, infer_json

        back = pio.read_gray(args.sheet_back_image, "sheet back image", (256, 192)) if args.sheet_back_image else None
        result = infer_json(analysis.frame, analysis.objects, global_model=args.global_model or GLOBAL_BO,
                            stability_model=args.stability_model, sheet_back_image=back)
    outputs = {}
    if args.out:
        outputs[args.out] = dumps_json(result).encode()
    if args.overlay:
        ok, buf = cv2.imencode(".png", cv2.cvtColor(draw(rgb, analysis), cv2.COLOR_RGB2BGR))
        if not ok:  # pragma: no cover - encoding an in-memory uint8 image does not fail
            raise OutputError("cannot encode the overlay PNG", source=args.overlay)
        outputs[args.overlay] = buf.tobytes()
    if args.cloud:
        from perception.pointcloud import coloured_cloud

        points, colours = coloured_cloud(rgb, depth_m, camera.K, camera.R, camera.t, analysis.segmentation.labels > 0)
        outputs[args.cloud] = pio.ply_bytes(points, colours, analysis.frame)
    atomic_write_files(outputs)  # all or none
    emit_json(result)
    return 0
