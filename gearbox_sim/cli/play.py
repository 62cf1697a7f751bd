"""``gearbox play BAG``: publish a rosbag2 MCAP bag with its original timing (the replay node)."""

HELP = ("publish a rosbag2 MCAP bag (ours or 'ros2 bag record') on its topics with the "
        "original timing")


def add_arguments(parser):
    """Add the options of ``gearbox play`` (also those of the ``replay`` executable)."""
    parser.add_argument("bag", nargs="?", help="bag folder or .mcap file (or -p bag:=...)")
    parser.add_argument("-r", "--rate", type=float, help="rate factor (default 1)")
    parser.add_argument("-l", "--loop", action="store_true", default=None,
                        help="start again at the end")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics")
    parser.add_argument("--remap", nargs="+", metavar="FROM:=TO",
                        help="publish bag topic FROM on TO")
    parser.add_argument("--start-offset", type=float, metavar="S",
                        help="start this many seconds into the bag")
    parser.add_argument("--clock", action="store_true", default=None,
                        help="publish /clock with the bag time (for use_sim_time nodes)")
    parser.add_argument("--wait-for-subscribers", type=float, metavar="S",
                        help="wait up to S seconds for a subscriber on every topic")


def run(args):
    """Play the bag until its end (or Ctrl-C); return the exit status."""
    from gearbox_sim.nodes.replay import play

    if args.bag is None:
        from gearbox_sim.errors import ConfigError
        raise ConfigError("no bag given: gearbox play BAG")
    return play(args, prog="gearbox play")
