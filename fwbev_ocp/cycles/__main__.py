"""``python -m fwbev_ocp.cycles list|show NAME|stats NAME|microtrips NAME|import FILE`` (see --help)."""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import numpy as np

from .. import strict_yaml
from ..cli import ArgumentParser, run
from ..errors import UserError
from ..io import atomic_write, atomic_write_text
from ..paths import user_cycles_dir
from . import available, canonical_csv, load, split, stats
from .importers import FORMATS, read
from .registry import MANIFEST, find, read_manifest


def _print(obj, as_json: bool) -> None:
    if as_json:
        print(json.dumps(obj, indent=2))
        return
    rows = obj if isinstance(obj, list) else [obj]
    for row in rows:
        print("  ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()))


NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")


def _check_name(name: str) -> None:
    if not NAME_RE.fullmatch(name):
        raise UserError(f"--name {name!r}: a cycle name is 1-64 letters, digits, '_' or '-', starting with a letter "
                        "or digit (no path separators, dots or spaces)")


def _writable_dir(out_dir: Path) -> None:
    """Create ``out_dir`` if needed; a directory that cannot be written is a user error (before any write)."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"--out-dir {out_dir}: cannot create the directory ({exc.strerror or exc})") from None
    if not out_dir.is_dir() or not os.access(out_dir, os.W_OK | os.X_OK):
        raise UserError(f"--out-dir {out_dir}: not a writable directory")


def _write_both(target: Path, csv_text: str, manifest_path: Path, manifest_text: str) -> None:
    """Write the cycle file, then the manifest; if the manifest cannot be written, the cycle file is put back as
    it was (an import is complete or not done)."""
    old = target.read_bytes() if target.exists() else None
    try:
        atomic_write_text(target, csv_text)
        try:
            atomic_write_text(manifest_path, manifest_text)
        except BaseException:
            if old is None:
                target.unlink(missing_ok=True)
            else:
                atomic_write(target, lambda fh: fh.write(old), mode="wb")
            raise
    except OSError as exc:
        raise UserError(f"cannot write {exc.filename or target} ({exc.strerror or exc}); "
                        "nothing was imported") from None


def _import(args) -> None:
    """Validate everything (name, input file, the directory's manifest, the directory), then write."""
    _check_name(args.name)
    cycle = read(args.file, args.format, args.name)
    out_dir = Path(args.out_dir) if args.out_dir else user_cycles_dir()
    manifest_path = out_dir / MANIFEST
    manifest = dict(read_manifest(out_dir)) if out_dir.is_dir() else {}
    target = out_dir / f"{args.name}.csv"
    if target.exists() and not args.force:
        raise UserError(f"{target} exists; use --force to replace it")
    _writable_dir(out_dir)
    csv_text = canonical_csv(cycle)
    manifest.setdefault("format", "CSV, header time_s,speed_kph[,grade_pct]")
    manifest["cycles"] = dict(manifest.get("cycles") or {})
    manifest["cycles"][args.name] = {
        "file": target.name, "description": args.description or f"imported from {Path(args.file).name}",
        "source": f"{args.format} file {Path(args.file).name}", "duration_s": cycle.duration_s,
        "samples": int(cycle.time_s.size), "distance_km": round(cycle.distance_km, 4),
        "max_speed_kph": round(float(cycle.speed_kph.max()), 4),
        "sha256": hashlib.sha256(csv_text.encode("utf-8")).hexdigest()}
    _write_both(target, csv_text, manifest_path, strict_yaml.dump(manifest))
    print(f"wrote {target} ({cycle.time_s.size} samples, {cycle.duration_s:g} s, {cycle.distance_km:.4f} km)"
          + "".join(f"\nnote: {n}" for n in cycle.notes) + _shadow_note(args.name, out_dir))


def _shadow_note(name: str, out_dir: Path) -> str:
    """A note when loading ``name`` finds another directory's file first (e.g. a standard cycle's name)."""
    try:
        path, _ = find(name)
    except UserError:
        return ""
    if path is None or path.parent.resolve() == out_dir.resolve():
        return ""
    return (f"\nnote: the name {name!r} finds {path} first; load this file by its path or with "
            f"--cycles-dir {out_dir}")


def main() -> None:
    ap = ArgumentParser(prog="python -m fwbev_ocp.cycles", description="Drive cycles: list, inspect, import.")
    common = ArgumentParser(add_help=False)
    common.add_argument("--cycles-dir", default=None,
                        help="cycle directory searched first (default: $FWBEV_CYCLES; then the shipped standard "
                             "cycles)")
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
    imp.add_argument("--out-dir", default=None, help="directory (default: ./cycles of the current directory)")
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
