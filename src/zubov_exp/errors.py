"""Exceptions shared by every layer."""


class ConfigError(ValueError):
    """A config value is out of range; the message names the key, the value and the rule."""
