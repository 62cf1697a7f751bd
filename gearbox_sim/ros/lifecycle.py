"""The process lifecycle of every executable (simulator, diagnostics, recorder, replay, bringup).

Command line: ROS arguments (``--ros-args ...``) pass through to rclpy untouched; everything
else is parsed with :mod:`argparse` (:func:`parse`), so ``<exe> --help`` works with or without a
ROS graph.

Process: :func:`run` owns the rest, the ros2/examples ``main`` for one node or several:
``rclpy.init``, the nodes, the spin, the stop, ``destroy_node()`` and ``rclpy.try_shutdown()``,
with one-line errors for user mistakes. A node takes part through two optional attributes:

* ``done``, an :class:`rclpy.task.Future`: the run ends when it completes (a replay at the end
  of its bag, a recorder stopped by a write error);
* ``error``: not None once the node was destroyed means that it failed (exit status 1).

Signals: SIGINT and SIGTERM raise :class:`KeyboardInterrupt` in the main thread and leave the
rclpy context up (rclpy's own handlers would shut it down at once, before a recorder could
close its bag and log its summary); from the first SIGINT / SIGTERM on, further ones are
ignored, so a second Ctrl-C cannot cut a bag's closing (SIGKILL still stops the process;
``gearbox rebuild`` then restores the bag). The handlers are installed (and the previous ones
restored) only when :func:`run` is called from the main thread, where Python delivers signals.
Python runs a handler only between bytecodes, so the spin leaves the middleware's wait every
:data:`WAKE_PERIOD` s.
"""

import argparse
import signal
import sys
import threading
import time

#: longest wait of the spin in the middleware before a signal is seen, s
WAKE_PERIOD = 0.1
#: longest wait for the callbacks still running on an executor's threads at the stop, s
SHUTDOWN_TIMEOUT = 10.0

_STOP_REQUESTED = threading.Event()
_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def split_ros_args(argv):
    """Split ``argv`` into (own arguments, ROS arguments).

    Parameters
    ----------
    argv : list of str or None
        Arguments without the program name; None means ``sys.argv[1:]``.

    Returns
    -------
    own : list of str
        Arguments before ``--ros-args`` (and after a closing ``--``).
    ros : list of str
        ``['--ros-args', ...]`` up to the closing ``--``, or an empty list.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--ros-args" not in argv:
        return argv, []
    start = argv.index("--ros-args")
    end = argv.index("--", start) if "--" in argv[start:] else len(argv)
    return argv[:start] + argv[end + 1:], argv[start:end]


def parse(prog, description, argv=None, add_arguments=None, epilog=None):
    """Parse an executable's own arguments; return (namespace, ROS arguments).

    Parameters
    ----------
    prog : str
        Executable name shown in ``--help``.
    description : str
        One paragraph on what the executable does.
    argv : list of str or None
        Arguments without the program name; None means ``sys.argv[1:]``.
    add_arguments : callable or None
        ``add_arguments(parser)`` adds the executable's own options.
    epilog : str or None
        Text after the option list (topics, parameters).
    """
    parser = argparse.ArgumentParser(
        prog=prog, description=description, epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    if add_arguments is not None:
        add_arguments(parser)
    own, ros = split_ros_args(argv)
    return parser.parse_args(own), ros


def _interrupt(signum, frame):
    _STOP_REQUESTED.set()
    _ignore_signals()       # a second Ctrl-C must not interrupt the handling of the first
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _on_main_thread():
    # Python delivers signals to the main thread only, and installs handlers only from there
    return threading.current_thread() is threading.main_thread()


def _ignore_signals():
    if _on_main_thread():
        for sig in _SIGNALS:
            signal.signal(sig, signal.SIG_IGN)


def _restore_signals(previous):
    if _on_main_thread():
        for sig, handler in previous.items():
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)


def run(prog, ros_args, *factories, threads=1, duration=None, drain=0.0, interrupted=None):
    """Own the process of one node or several, from ``rclpy.init`` on; return the exit status.

    The nodes are spun until SIGINT / SIGTERM, a node's ``done`` future completes, or
    ``duration`` has passed. Exit status 0, or 2 after a user mistake - a bad ``--ros-args``,
    a :class:`~gearbox_sim.errors.GearboxError` or an rclpy parameter error, printed as
    ``<prog>: error: ...`` without a traceback -, or 1 if a node failed (its ``error``).
    A stop that lands inside an rclpy call, where the KeyboardInterrupt surfaces as another
    exception (a ``RuntimeError`` from pybind11), is still a stop.

    Parameters
    ----------
    prog : str
        Executable name for messages.
    ros_args : list of str
        ``['--ros-args', ...]`` or empty.
    *factories : callable
        Each returns a node; called in order after ``rclpy.init``. The first is the source
        of the data when there are several (see ``drain``); they are destroyed in this order.
    threads : int
        1: a single-threaded executor; more: a multi-threaded one with that many threads.
    duration : float, optional
        Wall-clock seconds to run.
    drain : float
        Seconds the nodes after the first are still spun once the run stopped (the first is
        not), so that the messages it sent arrive before they are destroyed.
    interrupted : str, optional
        Printed as ``<prog>: <interrupted>`` on stderr when a signal stopped the run.
    """
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.executors import (ExternalShutdownException, MultiThreadedExecutor,
                                 SingleThreadedExecutor)
    from rclpy.signals import SignalHandlerOptions

    from gearbox_sim.errors import GearboxError

    try:
        rclpy.init(args=[prog, *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # bad --ros-args (missing params file, syntax)
        print(f"{prog}: error: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    _STOP_REQUESTED.clear()
    previous = {sig: signal.getsignal(sig) for sig in _SIGNALS}
    nodes = []
    executor = None
    status = 0
    try:
        if _on_main_thread():
            for sig in _SIGNALS:
                signal.signal(sig, _interrupt)
        executor = (MultiThreadedExecutor(num_threads=threads) if threads > 1
                    else SingleThreadedExecutor())
        for make in factories:
            nodes.append(make())
        _spin(executor, nodes, duration)
    except (GearboxError, ParameterException) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        _stopped(prog, interrupted)
    except Exception:
        if not _STOP_REQUESTED.is_set():
            raise
        _stopped(prog, interrupted)     # the interrupt surfaced inside an rclpy call
    finally:
        _ignore_signals()
        status = max(status, _close(prog, executor, nodes, drain))
        rclpy.try_shutdown()
        _restore_signals(previous)
    return status


def _stopped(prog, interrupted):
    if interrupted is not None:
        print(f"{prog}: {interrupted}", file=sys.stderr)


def _spin(executor, nodes, duration):
    """Spin ``nodes`` until a ``done`` future completes or ``duration`` s have passed."""
    futures = [node.done for node in nodes if hasattr(node, "done")]
    for node in nodes:
        executor.add_node(node)
    for future in futures:
        future.add_done_callback(lambda _: executor.wake())
    deadline = None if duration is None else time.monotonic() + duration
    while not any(f.done() for f in futures):
        if deadline is not None and time.monotonic() >= deadline:
            return
        executor.spin_once(timeout_sec=WAKE_PERIOD)


def _close(prog, executor, nodes, drain):
    """Stop the executor, drain the consumers, destroy every node; return 1 if one failed.

    The executor is shut down first, so that no callback starts any more; every node is
    destroyed whatever fails before (a recorder must close its bag).
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.task import Future

    status = 0
    if executor is not None:
        try:
            executor.shutdown(timeout_sec=SHUTDOWN_TIMEOUT)
            # rclpy 7.1 (Jazzy): shutdown() returns without waiting (it tests the shutdown
            # flag right after setting it); wait on the executor's own count of running work
            tracker = getattr(executor, "_work_tracker", None)
            if tracker is not None and not tracker.wait(SHUTDOWN_TIMEOUT):
                print(f"{prog}: callbacks still running after {SHUTDOWN_TIMEOUT} s",
                      file=sys.stderr)
        except Exception as exc:  # keep going: the nodes must be destroyed
            print(f"{prog}: executor shutdown: {exc}", file=sys.stderr)
    consumers = nodes[1:]
    if consumers and drain > 0 and rclpy.ok():
        ex = SingleThreadedExecutor()
        try:
            for node in consumers:
                ex.add_node(node)
            ex.spin_until_future_complete(Future(), timeout_sec=drain)
        except ExternalShutdownException:
            pass
        finally:
            ex.shutdown()
    for node in nodes:
        name = type(node).__name__
        try:
            name = node.get_name()
            node.destroy_node()
        except Exception as exc:
            print(f"{prog}: destroying {name}: {exc}", file=sys.stderr)
            status = 1
        if getattr(node, "error", None) is not None:
            status = 1
    return status
