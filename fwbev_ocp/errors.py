"""Error types shared by the library and the command-line tools.

A :class:`UserError` is a problem with what the user gave (a file, a key, a value): command-line tools print its
one-line message and exit with status 2. Any other exception is an internal failure (exit status 1).
"""

import errno

#: errors of the place being written, not of the program: a full disk, a quota, a read-only file system
STORAGE_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EFBIG)


class UserError(Exception):
    """Bad input from the user; the message names what is wrong (file, key, row, allowed range)."""


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal (SIGINT, SIGTERM, SIGHUP): command-line tools exit with 128 + the signal number
    and one line naming the signal and what was kept (``where``)."""

    def __init__(self, signum: int, where: str = ""):
        super().__init__(signum)
        self.signum, self.where = signum, where

    @property
    def status(self) -> int:
        return 128 + self.signum

    def __str__(self) -> str:
        import signal

        name = signal.Signals(self.signum).name
        return f"interrupted by {name}" + (f"; {self.where}" if self.where else "")


class ReportedFailure(Exception):
    """An internal failure already reported (e.g. the traceback printed by a worker process): exit status 1
    without a second traceback."""


def storage_error(exc: BaseException) -> "UserError | None":
    """A full disk (or a quota, a read-only file system) met while writing, as a one-line UserError naming the
    file; None for any other exception."""
    if not isinstance(exc, OSError) or exc.errno not in STORAGE_ERRNOS:
        return None
    return UserError(f"cannot write {exc.filename or 'the output'} ({exc.strerror})")
