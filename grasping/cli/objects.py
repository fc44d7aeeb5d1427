"""``graspchain objects list``: the object presets and procedural families; ``graspchain objects
show NAME [--family filled|squeezable] [--toml|--json] [--out FILE]``: one preset's (or object
file's) fields, as an object file with ``--toml`` (see :mod:`sim.objects.files`); ``graspchain
objects population --task T --split S --n N [--out DIR]``: the first N objects of a population
split (:mod:`sim.objects.populations`) with their drawn parameters, or as object files."""

from __future__ import annotations

import argparse

from grasping.cli.common import add_json_flag, add_population_options


def register(top, groups) -> None:
    parser = top.add_parser("objects", help="list object presets and families")
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    lst = sub.add_parser("list", help="name, family, dimensions and mass of every preset")
    add_json_flag(lst, help="print one JSON object")
    lst.set_defaults(func=_list)
    show = sub.add_parser("show", help="the fields of a preset or object file (--toml: an object file)")
    show.add_argument("name", metavar="NAME", help="a preset name or an object file (.toml)")
    show.add_argument("--family", choices=("filled", "squeezable"), default=None,
                      help="the reactive task's filled object or the pour task's squeezable bottle of that name")
    fmt = show.add_mutually_exclusive_group()
    fmt.add_argument("--toml", action="store_true", help="print an object file (TOML) that loads back to this object")
    add_json_flag(fmt, help="print the fields as one JSON object")
    show.add_argument("--out", default=None, metavar="FILE", help="write the TOML (or --json) to FILE atomically instead")
    show.set_defaults(func=_show)
    pop = sub.add_parser("population", help="the drawn objects of a population split (--out: one object file each)")
    add_population_options(pop)
    pop.add_argument("--out", default=None, metavar="DIR", help="write one object file (.toml) per object to DIR")
    add_json_flag(pop, help="print one JSON object")
    pop.set_defaults(func=_population)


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


def _show(args: argparse.Namespace) -> int:
    from graspchain.io import atomic_write_text, dumps_json
    from grasping.cli.common import emit_json
    from sim.objects import get
    from sim.objects.contents import get as get_filled
    from sim.objects.files import fields_of, is_object_file, load_object, to_toml
    from sim.objects.registry import PRESETS
    from sim.objects.squeezable import squeezable

    if args.family == "filled":
        spec = get_filled(args.name)
    elif args.family == "squeezable":
        spec = squeezable(args.name)
    elif args.name not in PRESETS and is_object_file(args.name):
        spec = load_object(args.name)
    else:
        spec = get(args.name)
    if args.json and not args.out:
        emit_json(fields_of(spec))
        return 0
    if args.json:
        text = dumps_json(fields_of(spec))
    elif args.toml or args.out:
        text = to_toml(spec)
    else:
        text = "".join(f"{k:24s} {v}\n" for k, v in _flat(fields_of(spec)))
    if args.out:
        atomic_write_text(args.out, text)
    else:
        print(text, end="")
    return 0


def _population(args: argparse.Namespace) -> int:
    from pathlib import Path

    from graspchain.io import atomic_write_text, ensure_writable_dir
    from grasping.cli.common import emit_json
    from sim.objects.files import to_toml
    from sim.objects.populations import members, population

    pop = population(args.task)
    chosen = members(pop, args.split, args.n, args.start)
    files = []
    if args.out:
        folder = ensure_writable_dir(args.out)
        files = [str(atomic_write_text(Path(folder) / f"{m.name}.toml", to_toml(m.spec))) for m in chosen]
    rows = [{"name": m.name, "index": m.index, "split": m.split, "params": m.params} for m in chosen]
    if args.json:
        emit_json({"task": args.task, "population": pop.name, "description": pop.description, "objects": rows,
                   "files": files})
        return 0
    print(f"{pop.name}: {pop.description}")
    for r in rows:
        print(f"  {r['name']}  " + ", ".join(f"{k} {v}" for k, v in r["params"].items()))
    for f in files:
        print(f"wrote {f}")
    return 0


def _flat(fields: dict, prefix: str = ""):
    """``(dotted field, value)`` pairs of nested fields."""
    for key, value in fields.items():
        if isinstance(value, dict):
            yield from _flat(value, f"{prefix}{key}.")
        else:
            yield prefix + key, value
