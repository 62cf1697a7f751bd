"""Exceptions of the gearbox simulator; each names what was wrong and why.

User mistakes (a config value out of range, a missing file, a bad bag) raise one of these and
the command line and the nodes print the message, never a traceback.
"""


class GearboxError(Exception):
    """Base class of every error this project raises on purpose."""


class ConfigError(GearboxError, ValueError):
    """A configuration value is missing, of the wrong type, or out of its allowed range."""


class IntegrationError(GearboxError, RuntimeError):
    """The integrator cannot go on: unstable step or a state that stopped being finite."""


class BagError(GearboxError, OSError):
    """A bag cannot be written or read (unwritable folder, full disk, corrupt file)."""
