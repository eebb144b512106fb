"""Where the repository's folders are. Nothing below the app relies on the current directory."""

from __future__ import annotations

import os
from pathlib import Path

#: Repository root (src layout: ``<root>/src/zubov_exp/paths.py``). ``ZUBOV_EXP_ROOT`` overrides.
REPO_ROOT = Path(os.environ.get("ZUBOV_EXP_ROOT", Path(__file__).resolve().parents[2]))
#: Hydra config tree.
CONF_DIR = Path(os.environ.get("ZUBOV_EXP_CONF", REPO_ROOT / "conf"))
