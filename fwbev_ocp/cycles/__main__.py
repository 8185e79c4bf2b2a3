"""``python -m fwbev_ocp.cycles list|show NAME|stats NAME|microtrips NAME|import FILE`` (see --help)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import yaml

from ..cli import ArgumentParser, run
from ..errors import UserError
from ..io import atomic_write_text
from ..paths import USER_CYCLES_DIR
from . import available, canonical_csv, load, split, stats
from .importers import FORMATS, read
from .registry import MANIFEST, sha256


def _print(obj, as_json: bool) -> None:
    if as_json:
        print(json.dumps(obj, indent=2))
        return
    rows = obj if isinstance(obj, list) else [obj]
    for row in rows:
        print("  ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()))


def _import(args) -> None:
    cycle = read(args.file, args.format, args.name)
    out_dir = Path(args.out_dir)
    target = out_dir / f"{args.name}.csv"
    if target.exists() and not args.force:
        raise UserError(f"{target} exists; use --force to replace it")
    atomic_write_text(target, canonical_csv(cycle))
    manifest_path = out_dir / MANIFEST
    manifest = yaml.safe_load(manifest_path.read_text()) if manifest_path.exists() else None
    manifest = manifest or {"format": "CSV, header time_s,speed_kph[,grade_pct]", "cycles": {}}
    manifest.setdefault("cycles", {})[args.name] = {
        "file": target.name, "description": args.description or f"imported from {Path(args.file).name}",
        "source": f"{args.format} file {Path(args.file).name}", "duration_s": cycle.duration_s,
        "samples": int(cycle.time_s.size), "distance_km": round(cycle.distance_km, 4),
        "max_speed_kph": round(float(cycle.speed_kph.max()), 4), "sha256": sha256(target)}
    atomic_write_text(manifest_path, yaml.safe_dump(manifest, sort_keys=False))
    print(f"wrote {target} ({cycle.time_s.size} samples, {cycle.duration_s:g} s, {cycle.distance_km:.4f} km)"
          + "".join(f"\nnote: {n}" for n in cycle.notes))


def main() -> None:
    ap = ArgumentParser(prog="python -m fwbev_ocp.cycles", description="Drive cycles: list, inspect, import.")
    common = ArgumentParser(add_help=False)
    common.add_argument("--cycles-dir", default=None, help="standard-cycle directory (default: $FWBEV_CYCLES)")
    common.add_argument("--json", action="store_true", help="print JSON")
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", parents=[common], help="cycles that can be loaded by name")
    for cmd, text in (("show", "samples and provenance"), ("stats", "statistics (thesis Fig. 40)"),
                      ("microtrips", "micro-trips (thesis 6.3)")):
        p = sub.add_parser(cmd, parents=[common], help=text)
        p.add_argument("name", help="cycle name, builtin:NAME, or path to a canonical CSV")
        if cmd == "microtrips":
            p.add_argument("--min-move-m", type=float, default=20.0, help="creeping moves shorter than this merge")
    imp = sub.add_parser("import", help="convert a file to the canonical format")
    imp.add_argument("file")
    imp.add_argument("--format", required=True, choices=FORMATS)
    imp.add_argument("--name", required=True, help="cycle name (file NAME.csv)")
    imp.add_argument("--out-dir", default=str(USER_CYCLES_DIR), help="directory (default: the repo's cycles/)")
    imp.add_argument("--description", default="", help="description for the directory's MANIFEST.yaml")
    imp.add_argument("--force", action="store_true", help="replace an existing file")
    args = ap.parse_args()

    if args.command == "import":
        return _import(args)
    if args.command == "list":
        rows = [{"name": n, "where": w} for n, w in available(args.cycles_dir)]
        if args.json:
            print(json.dumps(rows, indent=2))
        else:
            for r in rows:
                print(f"{r['name']:24s} {r['where']}")
        return
    cycle = load(args.name, args.cycles_dir)
    if args.command == "stats":
        _print(stats(cycle), args.json)
    elif args.command == "microtrips":
        rows = [{"start_s": m.start_s, "end_s": m.end_s, "distance_km": m.distance_km}
                for m in split(cycle, args.min_move_m)]
        _print(rows, args.json)
    else:
        dt = np.diff(cycle.time_s)
        info = {"name": cycle.name, "source": cycle.source, "samples": int(cycle.time_s.size),
                "step_s": float(dt[0]) if cycle.is_uniform else None, "duration_s": cycle.duration_s,
                "distance_km": cycle.distance_km, "has_grade": cycle.grade_pct is not None,
                "notes": list(cycle.notes)}
        if args.json:
            info.update(time_s=cycle.time_s.tolist(), speed_kph=cycle.speed_kph.tolist())
            if cycle.grade_pct is not None:
                info["grade_pct"] = cycle.grade_pct.tolist()
            print(json.dumps(info, indent=2))
        else:
            _print(info, False)
            print(canonical_csv(cycle), end="")


if __name__ == "__main__":
    run(main)
