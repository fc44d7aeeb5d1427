"""``graspchain demo [--out demo-out] [--seed 4] [--parts pour,impedance,sheet] [--json]``: the
whole chain on the shipped models (see :mod:`grasping.demo`)."""

from __future__ import annotations

import argparse
import sys

from grasping.cli.common import SEED_MAX, add_json_flag, add_progress_flag, float_in, int_in


def register(top, groups) -> None:
    parser = top.add_parser("demo", help="the whole chain on the shipped models: render, perceive, plan, act")
    parser.add_argument("--out", default="demo-out", help="output folder (default demo-out/)")
    parser.add_argument("--seed", type=int_in(0, SEED_MAX, "a seed"), default=4, help="scene seed (default 4)")
    parser.add_argument("--parts", default="pour,impedance,sheet",
                        help="comma-separated parts to execute (default pour,impedance,sheet)")
    parser.add_argument("--liquid-rate", type=float_in(0.005, 1.0, "a rate in kg/s"), default=0.02,
                        help="liquid poured into the impedance-held bottle, kg/s (default 0.02, up to 0.2 kg)")
    add_json_flag(parser, help="print one JSON object instead of the table")
    add_progress_flag(parser)
    parser.set_defaults(func=_demo)


def _demo(args: argparse.Namespace) -> int:
    from grasping.cli.common import emit_json, progress_bar
    from grasping.demo import run_demo, without_traces

    parts = tuple(p for p in args.parts.split(",") if p)
    with progress_bar(args, 2 + len(parts), "demo", "step") as bar:  # logs: the scene, perception, each part
        def log(message: str) -> None:
            bar.write(message, file=sys.stderr)
            bar.update(1)

        result = run_demo(args.out, seed=args.seed, parts=parts, liquid_rate_kgps=args.liquid_rate, log=log)
    if args.json:
        emit_json(without_traces(result))
    else:
        print(table(result))
    return 0


def _mm(v) -> str:
    return "-" if v is None else f"{1e3 * float(v):.1f} mm"


def table(result: dict) -> str:
    """The demo's short table: what was seen, predicted and achieved, per object."""
    truth, objects = result["truth"], result["infer"]["objects"]
    bottle = next((o for o in objects if o.get("class") == "bottle"), None)
    sheet = next((o for o in objects if o.get("class") == "sheet"), None)
    rows = [("object", "seen (perceived vs true)", "predicted", "achieved in physics")]
    ach = result["achieved"]
    if bottle is not None:
        tb = truth["bottle"]
        seen = (f"r {_mm(bottle['grasp_radius_m'])} (true {_mm(tb['grasp_radius_m'])}), "
                f"h {_mm(bottle['height_m'])} (true {_mm(tb['height_m'])})")
        g = bottle.get("grasp", {})
        pred = ("global BO: thumb {thumb_rad:.2f}, index {index_rad:.2f}, mrl {mrl_rad:.2f} rad, "
                "dh {height_offset_m:+.3f} m".format(**g)) if "thumb_rad" in g else g.get("error", "-")
        if "pour" in ach:
            p = ach["pour"]
            got = p.get("skipped") or (f"pour: {'success' if p['success'] else 'failed'} (stage {p['stage']}"
                                       f"{', ' + p['failure'] if p.get('failure') else ''}; penalty {p['penalty']:.0f})")
        else:
            got = "-"
        rows.append((tb["name"], seen, pred, got))
        imp = bottle.get("impedance", {})
        pred = (f"GMM: K {', '.join(f'{k:.0f}' for k in imp['stiffness'])} N/m" if "stiffness" in imp
                else imp.get("error", "-"))
        if "impedance" in ach and "adaptive" in ach["impedance"]:
            a, f = ach["impedance"]["adaptive"], ach["impedance"]["fixed"]
            got = (f"filling: {1e3 * a['liquid_held_kg']:.0f} g held with adaptation ({a['ended']}), "
                   f"{1e3 * f['liquid_held_kg']:.0f} g without ({f['ended']})")
        else:
            got = (ach.get("impedance") or {}).get("skipped", "-")
        rows.append(("", "", pred, got))
    if sheet is not None:
        ts = truth["sheet"]
        L, W, _ = sheet["size_m"]
        seen = f"{_mm(L)} x {_mm(W)} (true {_mm(ts['size_m'][0])} x {_mm(ts['size_m'][1])})"
        if "sheet" in ach:
            s = ach["sheet"]
            su = s["stand_up"]
            pred = f"AE+GRNN close {_mm(su['d_close_m'])}; {len(su['commands'])} key-state motions"
            got = f"stand-up {'ok' if su['success'] else 'failed'}"
            if "rotation" in s:
                r = s["rotation"]
                how = " (set down on its edge)" if r.get("finished_by_set_down") else ""
                got += (f"; rotation {'ok' if r['success'] else 'not reached'} in {r['trials']} trial"
                        f"{'' if r['trials'] == 1 else 's'}{how}, {r['falls']} falls, best J {r['best_J']:.0f} deg")
        else:
            pred = got = "-"
        rows.append((ts["name"], seen, pred, got))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    t = result["timings_s"]
    lines.append(f"\nwall time {t['total_s']:.1f} s ("
                 + ", ".join(f"{k[:-2]} {v:.1f}" for k, v in t.items() if k != "total_s") + ")")
    lines.append("files: " + ", ".join(result["files"].values()))
    return "\n".join(lines)
