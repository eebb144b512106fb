"""Algorithm 2: a neural network ``V_NN`` fitted to Algorithm 1's values of ``V``.

- :class:`NetworkConfig`, :class:`TrainerConfig` -- typed configs (``conf/network``,
  ``conf/trainer``)
- :class:`ZubovNet` -- the MLP; :func:`count_parameters`
- :func:`train_model` -- Lightning training (+ optional L-BFGS), saves the model;
  :func:`train_composite` -- the same for a classifier + regressor pair, calibrated
- :class:`ZubovModel`, :func:`save_model` -- a trained model on numpy arrays, and its folder
  format; :func:`load_model` reads it or a classifier + regressor pair (``composite``)

``train_model``, ``train_composite`` (and Lightning with them) is imported on first use, so loading and evaluating
a saved model does not import Lightning.
"""

from zubov_exp.models.composite import load_model
from zubov_exp.models.config import NetworkConfig, TrainerConfig
from zubov_exp.models.io import ZubovModel, save_model
from zubov_exp.models.network import ZubovNet, count_parameters

__all__ = [
    "NetworkConfig",
    "TrainerConfig",
    "ZubovModel",
    "ZubovNet",
    "count_parameters",
    "load_model",
    "save_model",
    "train_composite",
    "train_model",
]


def __getattr__(name: str):
    if name in ("train_model", "train_composite"):
        import zubov_exp.models.train as train

        return getattr(train, name)
    raise AttributeError(f"module 'zubov_exp.models' has no attribute {name!r}")
