"""Exit-status convention of every command-line tool of the project.

``run(main)`` calls ``main()`` and maps its outcome to the exit status of the results contract:
0 on success, 2 on a :class:`~fwbev_ocp.errors.UserError` (one-line message on stderr, no traceback),
1 on any other exception (an internal failure: the traceback is printed), 128 + the signal number when SIGINT
(130), SIGTERM (143) or SIGHUP (129, the terminal closed) stopped it (one line naming the signal and what was
kept), 141 when the reader of its output went away (``... | head``: no BrokenPipeError traceback).
"""

from __future__ import annotations

import argparse
import difflib
import logging
import os
import sys
import traceback
from typing import Callable

from .errors import ReportedFailure, UserError


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse`` parser whose usage errors exit with status 2 and a single line; options are never
    abbreviated (``--cycle`` is not ``--cycles``)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # noqa: D102 (argparse API)
        self.exit(2, f"{self.prog}: error: {message}{self._suggestion(message)}\n")

    def _suggestion(self, message: str) -> str:
        """ " (did you mean --x?)" naming the parser's option close to each unrecognised one (none: ""): a word with
        one dash or two is matched loosely, a bare word only if it is an option's name without its dashes
        ("cycles" for --cycles; a value such as "us06" gets no suggestion)."""
        if not message.startswith("unrecognized arguments:"):
            return ""
        known = [o for o in self._option_string_actions if o.startswith("--")]
        words = [w.split("=")[0] for w in message.split(":", 1)[1].split()]
        pairs = [(w, c) for w in words if (c := _close_option(w, known))]
        if len(pairs) == 1:
            return f" (did you mean {pairs[0][1]}?)"
        return f" (did you mean {', '.join(f'{c} for {w}' for w, c in pairs)}?)" if pairs else ""


def _close_option(name: str, known: list[str]) -> str | None:
    """The option of ``known`` that the unrecognised command-line word ``name`` most likely meant (None: none)."""
    if not name.startswith("-"):
        return f"--{name}" if f"--{name}" in known else None
    try:
        float(name)          # a negative number is a value, not a misspelled option
        return None
    except ValueError:
        pass
    close = difflib.get_close_matches("--" + name.lstrip("-"), known, n=1, cutoff=0.75)
    return close[0] if close else None


def stdout_gone() -> None:
    """The reader of stdout went away: send the rest to /dev/null so that exiting does not fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def run(main: Callable[[], int | None]) -> None:
    """Run ``main`` and exit with the project's status convention."""
    from .errors import Interrupted
    from .processes import signals_raise

    signals_raise()
    try:
        status = main()
        sys.stdout.flush()
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except BrokenPipeError:
        stdout_gone()
        sys.exit(141)
    except Interrupted as exc:
        print(str(exc), file=sys.stderr)
        sys.exit(exc.status)
    except KeyboardInterrupt:
        print("interrupted by SIGINT", file=sys.stderr)
        sys.exit(130)
    except ReportedFailure as exc:
        if str(exc):
            print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
    except Exception:  # internal failure: show everything
        traceback.print_exc()
        sys.exit(1)
    sys.exit(0 if status is None else int(status))


def add_verbosity(ap: argparse.ArgumentParser) -> None:
    """``--quiet`` (warnings and errors only, no progress) and ``--verbose`` (details; progress lines even when
    stderr is not a terminal)."""
    group = ap.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", action="store_true", help="print only warnings and errors")
    group.add_argument("-v", "--verbose", action="store_true",
                       help="print details, and progress even when stderr is not a terminal")


def setup_logging(args) -> str:
    """Configure the ``fwbev_ocp`` logger from ``--quiet`` / ``--verbose``; returns the progress mode."""
    quiet, verbose = getattr(args, "quiet", False), getattr(args, "verbose", False)
    logger = logging.getLogger("fwbev_ocp")
    if not any(getattr(h, "_fwbev", False) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        handler._fwbev = True
        logger.addHandler(handler)
    logger.setLevel(logging.WARNING if quiet else logging.DEBUG if verbose else logging.INFO)
    logger.propagate = False
    if quiet:
        return "off"
    if verbose:
        return "bar" if sys.stderr.isatty() else "lines"
    return "auto"
