"""The ``fwbev`` command: ``fwbev <study> [args]`` runs ``python -m studies.<study> [args]``; ``fwbev params ...``
and ``fwbev cycles ...`` run ``python -m fwbev_ocp.params`` / ``python -m fwbev_ocp.cycles``.

Also ``python -m studies <study> [args]``. ``fwbev sweep NAME`` accepts the name of a shipped sweep
(``studies/sweeps/NAME.yaml``, installed as package data) where a sweep file is expected.
Nothing else happens here: each command's own parser, output and exit status apply.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

TOOLS = {"params": "fwbev_ocp.params.__main__", "cycles": "fwbev_ocp.cycles.__main__"}
SWEEPS_DIR = Path(__file__).resolve().parent / "sweeps"


def studies() -> list[str]:
    """The study modules of this package (``studies/<name>.py``)."""
    return sorted(m.name for m in pkgutil.iter_modules([str(Path(__file__).parent)])
                  if not m.ispkg and not m.name.startswith("_"))


def shipped_sweep(arg: str) -> str:
    """``arg``, or the shipped sweep file it names when no file ``arg`` exists."""
    candidate = SWEEPS_DIR / f"{arg}.yaml"
    return str(candidate) if not Path(arg).exists() and arg.isidentifier() and candidate.is_file() else arg


def usage() -> str:
    sweeps = ", ".join(sorted(p.stem for p in SWEEPS_DIR.glob("*.yaml")))
    return (f"usage: fwbev COMMAND [args]   (fwbev COMMAND --help for its options)\n"
            f"studies: {', '.join(studies())}\ntools: {', '.join(TOOLS)}\n"
            f"shipped sweeps (fwbev sweep NAME): {sweeps}\n")


def main(argv: list[str] | None = None) -> None:
    from fwbev_ocp.cli import run

    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        (sys.stdout if args else sys.stderr).write(usage())
        sys.exit(0 if args else 2)
    command, rest = args[0].replace("-", "_"), args[1:]
    if command in TOOLS:
        module = TOOLS[command]
    elif command in studies():
        module = f"studies.{command}"
        if command == "sweep" and rest and not rest[0].startswith("-"):
            rest[0] = shipped_sweep(rest[0])
    else:
        sys.stderr.write(f"fwbev: error: unknown command {args[0]!r}; studies: {', '.join(studies())}; "
                         f"tools: {', '.join(TOOLS)}\n")
        sys.exit(2)
    sys.argv = [f"fwbev {args[0]}", *rest]
    run(importlib.import_module(module).main)


if __name__ == "__main__":
    main()
