"""Exit-status convention of every command-line tool of the project.

``run(main)`` calls ``main()`` and maps its outcome to the exit status of the results contract:
0 on success, 2 on a :class:`~fwbev_ocp.errors.UserError` (one-line message on stderr, no traceback),
1 on any other exception (an internal failure: the traceback is printed).
"""

from __future__ import annotations

import argparse
import sys
import traceback
from typing import Callable

from .errors import UserError


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse`` parser whose usage errors exit with status 2 and a single line."""

    def error(self, message: str) -> None:  # noqa: D102 (argparse API)
        self.exit(2, f"{self.prog}: error: {message}\n")


def run(main: Callable[[], int | None]) -> None:
    """Run ``main`` and exit with the project's status convention."""
    try:
        status = main()
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    except Exception:  # internal failure: show everything
        traceback.print_exc()
        sys.exit(1)
    sys.exit(0 if status is None else int(status))
