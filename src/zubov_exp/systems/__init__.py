"""Systems: one module per ODE, one ``conf/system/<name>.yaml`` per configuration; or a system
from its equations (:class:`ExpressionSystem`), one YAML file anywhere on disk."""

from zubov_exp.systems.base import Box, System
from zubov_exp.systems.expression import ExpressionSystem
from zubov_exp.systems.grid import SwingGrid
from zubov_exp.systems.registry import available_systems, load_system

__all__ = ["Box", "ExpressionSystem", "SwingGrid", "System", "available_systems", "load_system"]
