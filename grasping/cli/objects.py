"""``graspchain objects list``: the object presets and procedural families."""

from __future__ import annotations

import argparse

from grasping.cli.common import add_json_flag


def register(top, groups) -> None:
    parser = top.add_parser("objects", help="list object presets and families")
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    lst = sub.add_parser("list", help="name, family, dimensions and mass of every preset")
    add_json_flag(lst, help="print one JSON object")
    lst.set_defaults(func=_list)


def _list(args: argparse.Namespace) -> int:
    from grasping.cli.common import emit_json
    from sim.objects import FAMILIES, PRESETS

    rows = []
    for name in sorted(PRESETS):
        spec = PRESETS[name]
        rows.append({"name": name, "family": spec.family, "class": spec.label_class,
                     "mass_kg": round(spec.mass_kg, 4),
                     "dimensions_m": {k: round(v, 4) for k, v in spec.dimensions().items()},
                     "notes": spec.notes})
    if args.json:
        emit_json({"presets": rows, "families": sorted(FAMILIES)})
        return 0
    print(f"{'name':16s} {'family':8s} {'class':7s} {'mass':>8s}  dimensions")
    for r in rows:
        dims = ", ".join(f"{k[:-2]} {v * 1000:.1f} mm" for k, v in r["dimensions_m"].items())
        print(f"{r['name']:16s} {r['family']:8s} {r['class']:7s} {r['mass_kg'] * 1000:6.1f} g  {dims}")
    print(f"procedural families: {', '.join(sorted(FAMILIES))}")
    return 0
