"""Command-line handling shared by the executables (simulator, diagnostics, recorder, ...).

ROS arguments (``--ros-args ...``) pass through to rclpy untouched; everything else is parsed
with :mod:`argparse`, so ``<exe> --help`` works with or without a ROS graph.
"""

import argparse
import sys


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


def run_node(prog, make_node, ros_args, before_spin=None):
    """Own a node's process lifetime, the Jazzy way; return the exit status.

    ``rclpy.init`` (a bad ``--ros-args`` is a one-line error), the node from ``make_node()``,
    ``rclpy.spin`` until SIGINT / SIGTERM (rclpy's handlers raise
    ``ExternalShutdownException``), then ``destroy_node()`` and ``rclpy.try_shutdown()``.
    A :class:`~gearbox_sim.errors.GearboxError` or an rclpy parameter error (a user
    mistake) is printed as ``<prog>: error: ...`` with status 2, never as a traceback.

    Parameters
    ----------
    prog : str
        Executable name for messages.
    make_node : callable
        Returns the node; called after ``rclpy.init``.
    ros_args : list of str
        ``['--ros-args', ...]`` or empty.
    before_spin : callable, optional
        ``before_spin(node)`` after construction (e.g. to print where a bag goes).
    """
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.executors import ExternalShutdownException

    from gearbox_sim.errors import GearboxError

    try:
        rclpy.init(args=[prog, *ros_args])
    except Exception as exc:  # bad --ros-args (missing params file, syntax)
        print(f"{prog}: error: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    node = None
    status = 0
    try:
        node = make_node()
        if before_spin is not None:
            before_spin(node)
        rclpy.spin(node)
    except (GearboxError, ParameterException) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
        # SIGINT / SIGTERM while the node was being built: rclpy's handler shut the context
        # down under the constructor, which then fails; that is a stop, not an error
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
