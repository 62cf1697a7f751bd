"""``gearbox play BAG``: publish a rosbag2 MCAP bag with its original timing (the replay node)."""

from gearbox_sim.errors import ConfigError
from gearbox_sim.ros.replay_options import add_arguments

__all__ = ["HELP", "add_arguments", "run"]

HELP = ("publish a rosbag2 MCAP bag (ours or 'ros2 bag record') on its topics with the "
        "original timing")


def run(args):
    """Play the bag until its end (or Ctrl-C); return the exit status."""
    from gearbox_sim.nodes.replay import play   # rclpy only when a bag is played

    if args.bag is None:
        raise ConfigError("no bag given: gearbox play BAG")
    return play(args, prog="gearbox play")
