"""``python -m fwbev_ocp.params list|show NAME [--set SET.section.key=VALUE ...] [--overlay FILE ...] [--json]``."""

from __future__ import annotations

import json

from ..cli import ArgumentParser, run
from . import available, load
from .derived import derived


def main() -> None:
    ap = ArgumentParser(prog="python -m fwbev_ocp.params", description="Show the shipped parameter sets.")
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the shipped parameter sets")
    show = sub.add_parser("show", help="print a resolved parameter set with the source of every value")
    show.add_argument("name", help="set name (bev, hv) or path to a YAML file")
    show.add_argument("--set", action="append", default=[], metavar="SET.section.key=VALUE",
                      help="override one value, e.g. hv.flywheel.inertia_kgm2=0.3 (repeatable)")
    show.add_argument("--overlay", action="append", default=[], metavar="FILE",
                      help="overlay YAML file with the same sections (repeatable, applied before --set)")
    show.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args()
    if args.command == "list":
        for name in available():
            p = load(name)
            print(f"{name:6s} {p.architecture:4s} {p.description}")
        return
    p = load(args.name, sets=args.set, overlays=args.overlay)
    extra = derived(p)
    if args.json:
        print(json.dumps({**p.to_dict(), "derived": extra}, indent=2))
        return
    print(f"# parameter set {p.name} ({p.architecture}): {p.description}")
    print(f"# files: {', '.join(p.files)}")
    width = max(len(k) for k, _, _ in p.rows())
    for key, value, source in p.rows():
        text = (json.dumps(value) if isinstance(value, (list, bool))
                else (f"{value:g}" if isinstance(value, float) else str(value)))
        print(f"{key:<{width}}  {text:<24}  {source}")
    print("# derived")
    for key, value in extra.items():
        print(f"{key:<{width}}  {value:<24.6g}  derived")


if __name__ == "__main__":
    run(main)
