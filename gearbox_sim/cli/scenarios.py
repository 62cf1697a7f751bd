"""``gearbox scenarios``: list the named scenarios, or print one as a ROS-form YAML file."""

from gearbox_sim.config import load_config
from gearbox_sim.config.scenarios import SCENARIOS, get_scenario

HELP = "list the named scenarios (--show NAME prints its full configuration as YAML)"


def add_arguments(parser):
    """Add ``--show NAME`` and ``--config FILE`` to the subcommand's parser."""
    parser.add_argument("--show", metavar="NAME",
                        help="print the full configuration of scenario NAME as YAML")
    parser.add_argument("--config", metavar="FILE",
                        help="base configuration the scenario overlays (default: embedded)")


def run(args):
    """List the scenarios or print one; return the exit status."""
    if args.show is None:
        width = max(len(name) for name in SCENARIOS)
        for name, (description, _) in SCENARIOS.items():
            print(f"{name:<{width}}  {description}")
        return 0
    get_scenario(args.show)  # unknown name -> ConfigError listing the known ones
    print(load_config(args.config, scenario=args.show).to_yaml(), end="")
    return 0
