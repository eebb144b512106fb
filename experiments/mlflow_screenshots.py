"""Screenshots of the MLflow UI with the committed ablation_size sweep (headless Chromium).

    .venv/bin/python experiments/mlflow_screenshots.py [--out paper_figures]

Imports ``paper_figures/metrics/`` into a fresh store in a temporary folder
(``python -m zubov_exp.tracking_import``), starts ``mlflow server`` on 127.0.0.1 at a free
port, saves the runs table of the ``ablation_size`` experiment (metric columns, sorted by
validation RMSE) as ``mlflow_runs.png`` and the compare view of its 16 members as
``mlflow_compare.png``, and stops the server. Needs Debian's ``chromium`` (an optional system
package: ``apt-get install -y chromium``); without it the script says so and exits 0.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EXPERIMENT = "ablation_size"
COLUMNS = ["params.`network.depth`", "params.`network.width`", "metrics.`evaluate.val_rmse`",
           "metrics.`evaluate.val_rmse_inner`", "metrics.`evaluate.val_verdict_false_stable_rate`",
           "metrics.`train.n_parameters`", "metrics.`train.epochs_run`"]
CHROMIUM = ["--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=20000"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def shoot(browser: str, url: str, path: Path, size: str) -> None:
    for _ in range(3):  # chromium occasionally exits before writing under load
        path.unlink(missing_ok=True)
        subprocess.run([browser, *CHROMIUM, f"--window-size={size}", f"--screenshot={path}", url],
                       capture_output=True, timeout=240)
        if path.exists() and path.stat().st_size > 20_000:
            return
    raise SystemExit(f"chromium wrote no screenshot of {url}")


def share_view(client, exp_id: str, parent: str) -> str:
    """A shared view state (MLflow's viewStateShareKey): metric columns, sorted by RMSE."""
    state = {"selectedColumns": COLUMNS, "runsExpanded": {parent: True},
             "orderByKey": "metrics.`evaluate.val_rmse`", "orderByAsc": True}
    client.set_experiment_tag(exp_id, "mlflow.sharedViewState.zubov", json.dumps(state))
    return "zubov"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "paper_figures")
    ap.add_argument("--metrics", type=Path, default=REPO / "paper_figures" / "metrics")
    args = ap.parse_args(argv)
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("mlflow_screenshots: no chromium on PATH (apt-get install -y chromium); nothing done")
        return 0
    from mlflow.tracking import MlflowClient

    from zubov_exp.tracking_import import import_metrics

    with tempfile.TemporaryDirectory(prefix="mlflow_shots_") as tmp:
        uri = f"sqlite:///{tmp}/mlflow.db"
        import_metrics(args.metrics, uri)
        client = MlflowClient(uri)
        exp = client.get_experiment_by_name(EXPERIMENT)
        runs = client.search_runs([exp.experiment_id])
        parent = next(r.info.run_id for r in runs if r.data.tags.get("zubov.role") == "parent")
        children = [r.info.run_id for r in runs if r.data.tags.get("zubov.role") == "child"]
        key = share_view(client, exp.experiment_id, parent)
        port = free_port()
        env = dict(os.environ, MLFLOW_SERVER_ENABLE_JOB_EXECUTION="false")
        server = subprocess.Popen([sys.executable, "-m", "mlflow", "server", "--backend-store-uri", uri,
                                   "--host", "127.0.0.1", "--port", str(port), "--workers", "1"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                                  start_new_session=True)
        base = f"http://127.0.0.1:{port}"
        try:
            for _ in range(120):
                try:
                    urllib.request.urlopen(base, timeout=2)
                    break
                except OSError:
                    time.sleep(1)
            else:
                raise SystemExit("mlflow server did not answer within 2 min")
            args.out.mkdir(parents=True, exist_ok=True)
            shoot(browser, f"{base}/#/experiments/{exp.experiment_id}/runs?viewStateShareKey={key}",
                  args.out / "mlflow_runs.png", "1900,1000")
            ids = json.dumps(children, separators=(",", ":"))
            shoot(browser, f"{base}/#/compare-runs?runs={ids}&experiments=[\"{exp.experiment_id}\"]",
                  args.out / "mlflow_compare.png", "1900,1400")
        finally:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)
    print(f"mlflow_screenshots: wrote {args.out / 'mlflow_runs.png'} and {args.out / 'mlflow_compare.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
