"""The Algorithm 2 data sets of a run (:class:`~zubov_exp.data.datasets.DataSets`), for the
stages that generate or read them (``generate``, ``generate_fault_on``, ``train``,
``evaluate``). A module of its own, not a method of :class:`Context`, so that the stages that
never touch these data sets do not depend on :mod:`zubov_exp.data`.
"""

from __future__ import annotations

from pathlib import Path

from zubov_exp.app.context import Context
from zubov_exp.data.datasets import DataSets, label_options


def datasets_of(ctx: Context) -> DataSets:
    """The data sets of ``ctx``'s run: its ``data`` config, system, sampling box, ``alpha``,
    Algorithm 1's label settings and ``paths.outputs``."""
    return DataSets(ctx.cfg.data, ctx.system, ctx.sampling_box(), ctx.cfg.zubov.alpha_value,
                    label_options(ctx.solver_kwargs()), Path(ctx.cfg.paths.outputs))
