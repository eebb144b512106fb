"""Print a benchmark's numbers as an aligned table and optionally save them as JSON."""

from __future__ import annotations

import json


def report(out: dict, json_path: str | None, width: int = 40) -> dict:
    for k, v in out.items():
        print(f"{k:{width}s} {v:.4g}" if isinstance(v, float) else f"{k:{width}s} {v}")
    if json_path:
        with open(json_path, "w") as fh:
            json.dump(out, fh, indent=2)
    return out
