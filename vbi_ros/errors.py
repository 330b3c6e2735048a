"""The project's exceptions: the errors a user can fix, reported as one clear line.

Anything else escaping to the command line or a node is an internal failure (a bug), reported
as one (``vbi-ros: internal error: ...``, exit 1; ``--debug`` shows the traceback).
"""

__all__ = ["VbiError", "ConfigError", "InputError", "BagError"]


class VbiError(Exception):
    """A user-facing error: the message names what is wrong and what is allowed."""


class ConfigError(VbiError, ValueError):
    """Bad input: a scenario value, a parameter, a command-line argument."""


class InputError(ConfigError):
    """Bad input to a model (``vbi_ros.physics``, the sensor models): a value outside its
    domain, named with what is allowed. A ValueError too, as these models raised before; the
    simulation re-raises it as a ConfigError naming the scenario part it came from."""


class BagError(VbiError):
    """A bag that cannot be read or written (the message names the file)."""
