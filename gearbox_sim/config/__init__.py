"""Configuration: typed, frozen, validated parameters in SI units, and the named scenarios.

Every value is declared once in :mod:`gearbox_sim.config.schema` (default, unit, range, source,
live flag); the dataclasses of :mod:`gearbox_sim.config.settings` are built from it.

May import :mod:`gearbox_sim.errors` and :mod:`gearbox_sim.model` (for geometric checks).
The public API is re-exported here: ``from gearbox_sim.config import load_config``.
"""

from gearbox_sim.config.settings import (GearboxConfig, default_config_path, flatten,
                                         load_config, read_yaml)

__all__ = ["GearboxConfig", "default_config_path", "flatten", "load_config", "read_yaml"]
