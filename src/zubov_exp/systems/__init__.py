"""Systems: one module per ODE, one ``conf/system/<name>.yaml`` per configuration."""

from zubov_exp.systems.base import Box, System
from zubov_exp.systems.registry import available_systems, load_system

__all__ = ["Box", "System", "available_systems", "load_system"]
