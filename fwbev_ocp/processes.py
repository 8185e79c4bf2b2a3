"""Signals and child processes: stop promptly, leave no orphan.

:func:`signals_raise` turns SIGINT, SIGTERM and SIGHUP (the terminal closed) into
:class:`~fwbev_ocp.errors.Interrupted` in the main process. Worker processes (a study's compute process, a
sweep's pool) call :func:`worker_setup`: they ignore SIGINT (the parent decides, so Ctrl-C to the whole process
group is handled once), keep SIGTERM's and SIGHUP's default (immediate end, even inside compiled code) and are
killed by the kernel if their parent dies (Linux ``PR_SET_PDEATHSIG``), so that no worker outlives its driver.
"""

from __future__ import annotations

import contextlib
import os
import signal

from .errors import Interrupted

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _raise(signum, _frame):
    raise Interrupted(signum)


def signals_raise() -> None:
    """SIGINT, SIGTERM and SIGHUP raise Interrupted in the main thread from now on."""
    for s in STOP_SIGNALS:
        signal.signal(s, _raise)


@contextlib.contextmanager
def signals_deferred():
    """The stop signals held until the block ends (a short critical step, e.g. renaming a finished run)."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def signals_dropped(for_good: bool = False):
    """The stop signals held during the block and dropped at its end: for the step that decides a run's outcome
    (the commit of a finished run, the record of a stopped one). A signal that arrives then is too late to change
    anything; raised after the commit, it would report a complete run as interrupted. ``for_good``: ignored from
    then on too (a command line that only has to exit: printing, interpreter shutdown)."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    handlers = {s: signal.getsignal(s) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s in STOP_SIGNALS:
            signal.signal(s, signal.SIG_IGN)                  # POSIX: a pending signal set to SIG_IGN is discarded
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        for s, handler in handlers.items():
            if not for_good:
                signal.signal(s, signal.SIG_DFL if handler is None else handler)


def die_with_parent(parent_pid: int | None = None) -> None:
    """Ask the kernel to send SIGKILL to this process when its parent ends (Linux; elsewhere nothing)."""
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)          # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if parent_pid is not None and os.getppid() != parent_pid:  # the parent ended before prctl
        os._exit(1)


def worker_setup(parent_pid: int | None = None) -> None:
    """For a worker process: SIGINT ignored, SIGTERM and SIGHUP default, killed with its parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGHUP, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)     # a fork inside signals_deferred blocks them
    die_with_parent(parent_pid)


def stop_process(proc, grace_s: float = 3.0) -> None:
    """End a multiprocessing Process or subprocess.Popen: SIGTERM, then SIGKILL after ``grace_s``; reaped."""
    import subprocess

    with signals_deferred():
        if isinstance(proc, subprocess.Popen):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(grace_s)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
            return
        if proc.is_alive():
            proc.terminate()
            proc.join(grace_s)
            if proc.is_alive():
                proc.kill()
        proc.join()
