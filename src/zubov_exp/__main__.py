"""``python -m zubov_exp +experiment=NAME [overrides]``: the Hydra entry point."""

from __future__ import annotations

import sys

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from zubov_exp.config import register
from zubov_exp.paths import CONF_DIR

register()


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig) -> float | None:
    from zubov_exp.app.main import run

    try:
        results = run(cfg, list(HydraConfig.get().overrides.task))
    except ValueError as exc:  # bad config or input: a clear message, no traceback
        print(f"zubov_exp: error: {exc}", file=sys.stderr)
        sys.exit(2)
    last = next(reversed(results.values()), {}) if results else {}
    value = last.get("stable_fraction")
    return float(value) if value is not None else None


if __name__ == "__main__":
    main()
