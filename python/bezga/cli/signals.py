"""SIGTERM and SIGHUP as Ctrl-C while a command runs, and the signals of a batch."""

from __future__ import annotations

from contextlib import contextmanager


@contextmanager
def batch_signals():
    """SIGINT, SIGTERM and SIGHUP during a batch (those not ignored at start): the first raises KeyboardInterrupt (the finished rows are
    kept, the plans running finish); every later one only cancels the plans still running, so that
    the shutdown is faster, and never raises again. A second KeyboardInterrupt used to break out of
    the wait for the worker threads, so the interpreter finalised while a worker was still inside
    the core; that worker then died taking the GIL back (pthread_exit's unwinding through
    pybind11's noexcept gil_scoped_acquire: "terminate called without an active exception").
    The handlers stay until run_batch has joined every worker."""
    import signal
    import threading

    from ..batch.plan import cancel_running

    if threading.current_thread() is not threading.main_thread():  # only it may set handlers
        yield
        return
    received = []

    def stop(signum, frame):
        received.append(signum)
        if len(received) == 1:
            raise KeyboardInterrupt
        cancel_running()

    previous = {sig: signal.signal(sig, stop) for sig in stop_signals() if signal.getsignal(sig) != signal.SIG_IGN}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def stop_signals() -> tuple:
    """The signals that stop a command as Ctrl-C does (SIGHUP only where the platform has it)."""
    import signal

    return tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


@contextmanager
def signals_as_ctrl_c():
    """SIGTERM and SIGHUP raise KeyboardInterrupt, as Ctrl-C does, while a command runs: the run that
    is interrupted logs itself, and the exit status is 130. A signal ignored when bezga started (as
    ``nohup`` leaves SIGHUP) stays ignored; only the main thread may set handlers."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {
        sig: signal.signal(sig, signal.default_int_handler)
        for sig in stop_signals()
        if sig != signal.SIGINT and signal.getsignal(sig) == signal.SIG_DFL
    }
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
