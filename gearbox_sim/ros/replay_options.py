"""The command-line options of the ``replay`` executable and of ``gearbox play``.

Kept apart from the replay node, and free of rclpy, so that ``gearbox`` builds its parser
(``gearbox --help``) where ROS is not installed.
"""


def add_arguments(parser):
    """Add the options of the ``replay`` executable and ``gearbox play`` to a parser."""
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
