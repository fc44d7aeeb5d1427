"""Thin-sheet commands (seed 003):

* ``graspchain train keystate --data DEMOS [--out trained/sheet]``: conv AE (IFEE), initial GRNN,
  key-state generator and the every-frame baseline from ``sheet-demos`` demonstrations;
* ``graspchain eval sheet --object NAME --trials N``: initial grasp + stand-up (+ rotation by
  safe BO unless ``--no-rotation``), closed loop on images only;
* ``graspchain eval rotation --pocket K``: safe-BO rotation of the six-pocket box.
"""

from __future__ import annotations

import argparse
import sys

from graspchain.paths import TRAINED_DIR


SET_DOWN_HELP = ("no set-down on the table after a rotation that misses 90 degrees by 5-20 (the seed's finish): "
                 "the rotation alone must meet the stop rule")


def register(top, groups) -> None:
    from grasping.cli.common import SEED_MAX, add_json_flag, add_progress_flag, int_in

    seed = int_in(0, SEED_MAX, "a seed")
    p = groups["train"].add_parser("keystate", help="train the sheet models (AE, GRNNs, key-state generator)")
    p.add_argument("--data", required=True, help="output folder of 'dataset generate datasets/sheet-demos.toml'")
    p.add_argument("--out", default="trained/sheet", help="model folder (default trained/sheet)")
    p.add_argument("--ae-epochs", type=int_in(1, 10000, "an epoch count"), default=15, help="autoencoder epochs (default 15)")
    p.add_argument("--ae-max-images", type=int_in(1, 10**7, "an image count"), default=1200, help="autoencoder training images (default 1200)")
    p.add_argument("--seed", type=seed, default=0)
    add_json_flag(p)
    add_progress_flag(p)
    p.set_defaults(func=_train)

    p = groups["eval"].add_parser("sheet", help="initial grasp + stand-up (+ rotation) with learned models")
    p.add_argument("--object", required=True, help="a sheet preset, e.g. business-card, or an object file (.toml)")
    p.add_argument("--trials", type=int_in(1, 100000, "a trial count"), default=3)
    p.add_argument("--models", default=str(TRAINED_DIR / "sheet"),
                   help="model folder (default: the shipped trained/sheet)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--no-rotation", action="store_true", help="stop after the stand-up")
    p.add_argument("--baseline", action="store_true", help="stand up with the every-frame baseline instead")
    p.add_argument("--no-set-down", action="store_true", help=SET_DOWN_HELP)
    add_json_flag(p)
    add_progress_flag(p)
    p.set_defaults(func=_eval_sheet)

    p = groups["eval"].add_parser("rotation", help="safe-BO rotation (Algorithm 1) of the pocket box or a sheet")
    p.add_argument("--pocket", type=int_in(0, 6, "a pocket number"), default=2, help="weight pocket 0-6 of the pocket box (default 2)")
    p.add_argument("--object", default="pocket-box",
                   help="object to rotate (default pocket-box), or an object file (.toml)")
    p.add_argument("--runs", type=int_in(1, 10000, "a run count"), default=1)
    p.add_argument("--max-trials", type=int_in(1, 10000, "a trial count"), default=10)
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--no-set-down", action="store_true", help=SET_DOWN_HELP)
    add_json_flag(p)
    add_progress_flag(p)
    p.set_defaults(func=_eval_rotation)


def _train(args: argparse.Namespace) -> int:
    from pathlib import Path

    from graspchain.errors import InputError
    from grasping.cli.common import emit_json, progress_bar

    data = Path(args.data)
    if not any(data.glob("*/demo.npz")) and not any(data.glob("train/*/demo.npz")):
        raise InputError("holds no sheet demonstrations (expected ITEM/demo.npz from 'graspchain dataset generate "
                         "datasets/sheet-demos.toml')", source=str(data))
    from grasping.sheet.models import TrainSettings, train

    with progress_bar(args, None, "train keystate", "step") as bar:
        def step(done: int, total: int, stage: str) -> None:  # every autoencoder epoch, then each generator
            bar.total = total
            bar.set_postfix_str(stage, refresh=done > 0)  # a new stage shows at once, the first with the bar
            bar.update(done - bar.n)

        models = train(args.data, TrainSettings(ae_epochs=args.ae_epochs, ae_max_images=args.ae_max_images,
                                                seed=args.seed), progress=step)
    folder = models.save(args.out)
    figures = {**models.info, "out": str(folder)}
    if args.json:
        emit_json(figures)
    else:
        print(f"trained on {models.info['successful']} demonstrations ({models.info['key_state_samples']} key states "
              f"of {models.info['frames']} frames) -> {folder}")
    return 0


def _eval_sheet(args: argparse.Namespace) -> int:
    from graspchain.errors import InputError
    from grasping.cli.common import emit_json, progress_bar
    from sim.objects import get as get_object
    from sim.objects.primitives import PocketBoxSpec, SheetSpec

    spec = get_object(args.object)
    if not isinstance(spec, SheetSpec) or isinstance(spec, PocketBoxSpec):
        raise InputError(f"--object: expected a sheet preset or a sheet file, got {args.object!r}")
    from grasping.sheet.rotation import optimise_rotation, rotation_json, safe_bo_settings
    from grasping.sheet.models import SheetModels
    from grasping.sheet.standup import episode, summary, to_json
    settings = safe_bo_settings(args.no_set_down)
    models = SheetModels.load(args.models)
    results, rows, combined = [], [], 0
    with progress_bar(args, args.trials, f"eval sheet {spec.name}", "trial") as bar:
        for k in range(args.trials):
            seed = args.seed * 1000 + k
            r = episode(args.object, models, seed, baseline=args.baseline)
            row = {**to_json(r), "object": spec.name}
            ok = r.success
            if not args.no_rotation and r.success:
                run = optimise_rotation(spec, seed=seed, settings=settings)
                row["rotation"] = rotation_json(run)
                ok = ok and run.success and run.falls == 0
            row["combined_success"] = bool(ok) if not args.no_rotation else None
            combined += bool(ok)
            results.append(r)
            rows.append(row)
            bar.write(f"trial {k}: stand-up {'ok' if r.success else 'failed'}"
                      + ("" if args.no_rotation else f", combined {'ok' if ok else 'failed'}"), file=sys.stderr)
            bar.update(1)
    figures = {"object": spec.name, "stand_up": summary(results), "trials": rows,
               "controller": "every-frame baseline" if args.baseline else "key-state generator"}
    if not args.no_rotation:
        figures["combined_successes"] = combined
        figures["combined_success_rate"] = combined / args.trials
    if args.json:
        emit_json(figures)
    else:
        s = figures["stand_up"]
        print(f"{spec.name}: stand-up {s['successes']}/{s['trials']}"
              + ("" if args.no_rotation else f", combined {combined}/{args.trials}"))
    return 0


def _eval_rotation(args: argparse.Namespace) -> int:
    from graspchain.errors import InputError
    from grasping.cli.common import emit_json, progress_bar
    from sim.objects import get as get_object
    from sim.objects.primitives import PocketBoxSpec, SheetSpec

    spec = get_object(args.object)
    if not isinstance(spec, SheetSpec):
        raise InputError(f"--object: expected a sheet or the pocket box, got {args.object!r}")
    if isinstance(spec, PocketBoxSpec):
        spec = spec.replace(pocket=args.pocket)
    from grasping.sheet.rotation import optimise_rotation, rotation_json, safe_bo_settings

    settings = safe_bo_settings(args.no_set_down, max_trials=args.max_trials)
    runs = []
    with progress_bar(args, args.runs, f"rotation {spec.name}", "run") as bar:
        for k in range(args.runs):
            runs.append(optimise_rotation(spec, seed=args.seed * 100 + k, settings=settings))
            bar.update(1)
    figures = {"object": spec.name, "pocket": args.pocket if isinstance(spec, PocketBoxSpec) else None,
               "runs": [rotation_json(r) for r in runs], "successes": sum(r.success for r in runs),
               "falls": sum(r.falls for r in runs), "trials": [len(r.trials) for r in runs]}
    if args.json:
        emit_json(figures)
    else:
        for k, r in enumerate(runs):
            how = " (the last by the set-down)" if r.finished_by_set_down else ""
            print(f"run {k}: {'success' if r.success else 'no success'} after {len(r.trials)} trials{how}, "
                  f"{r.falls} falls, best J {r.best.J:.1f} at {[round(1e3 * v) for v in r.best.a]} mm")
    return 0
