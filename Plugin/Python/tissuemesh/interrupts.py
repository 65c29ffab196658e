"""Ctrl-C and SIGTERM as Python's KeyboardInterrupt, so that the command's clean-up runs.

ParaView's logger (loguru, through vtkLogger) installs its own handlers for SIGINT and SIGTERM
when pvpython starts: they print "Loguru caught a signal" and end the process at once, before
any `except` or `finally` of the command runs, and the staging folder stays behind. The command
puts Python's handlers back for these two signals. Python runs a handler between two bytecodes,
so a signal that arrives during a long C++ stage takes effect when that stage returns; the clean
up then removes the staging folder and the command prints "interrupted; nothing written".
"""
import signal

_received = []
_deferring = []


class deferred:
    """Context manager around a call into VTK: a signal that arrives meanwhile is raised when the
    call returns. Python code that runs inside the call is an observer callback, and VTK ends the
    whole process (exit status 1, no clean-up) when a KeyboardInterrupt leaves a callback."""

    def __enter__(self):
        _deferring.append(len(_received))
        return self

    def __exit__(self, *exc):
        before = _deferring.pop()
        if len(_received) > before and not _deferring and exc[0] is None:
            raise KeyboardInterrupt
        return False


def _raise(signum, _frame):
    _received.append(signum)
    if _deferring:
        return
    raise KeyboardInterrupt


def install():
    """Python's handling of SIGINT and SIGTERM, in place of the logger's (main thread only).
    The fatal signals get their default action back: the logger's handler prints a stack trace
    with malloc, which deadlocks when the crash came from a corrupted heap, so a crash became a
    process that hangs for ever."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _raise)
    for name in ("SIGSEGV", "SIGABRT", "SIGBUS", "SIGFPE", "SIGILL"):
        signal.signal(getattr(signal, name), signal.SIG_DFL)


def exit_status():
    """128 + the number of the signal that interrupted the run (130 for Ctrl-C)."""
    return 128 + (_received[-1] if _received else signal.SIGINT)
