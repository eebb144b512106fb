"""Screenshots of the MLflow UI in headless Chromium: the committed ablation_size sweep and an
Optuna search.

    .venv/bin/python experiments/mlflow_screenshots.py [--out paper_figures] [--optuna-store URI]

Imports ``paper_figures/metrics/`` into a fresh store in a temporary folder
(``python -m zubov_exp.tracking_import``) and saves, from ``mlflow server`` on 127.0.0.1 at a
free port:

- ``mlflow_runs.png``: the runs table of the ``ablation_size`` experiment (metric columns,
  sorted by validation RMSE, the sweep's parent expanded);
- ``mlflow_compare.png``: the compare view of that sweep's 16 children (parallel coordinates
  of depth, width and validation RMSE, then the params and metrics side by side);
- ``mlflow_optuna_compare.png``: the compare view of the trials of the latest Optuna search
  (``+sweep=ne39_optuna``) in ``--optuna-store`` (default: ``outputs/optuna_demo/mlflow.db``;
  skipped, with a line saying so, when that store has none). The README's demo search is
  ``python -m zubov_exp -m +experiment=ablation_base +sweep=ne39_optuna +profile=small
  paths.outputs=outputs/optuna_demo``.

Chromium is driven through its DevTools protocol (a small client below, standard library only):
each page is loaded, then the script waits until the page shows the runs' names (up to
``--timeout`` s, 120 by default; the compare page renders slowly on a loaded machine), lets it
settle and captures it. Needs Debian's ``chromium`` (an optional system package:
``apt-get install -y chromium``); without it the script says so and exits 0.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path
from typing import Iterator

REPO = Path(__file__).resolve().parents[1]
EXPERIMENT = "ablation_size"
OPTUNA_EXPERIMENT = "ne39_optuna"
DEFAULT_OPTUNA_STORE = f"sqlite:///{REPO / 'outputs' / 'optuna_demo' / 'mlflow.db'}"
COLUMNS = ["params.`network.depth`", "params.`network.width`", "metrics.`evaluate.val_rmse`",
           "metrics.`evaluate.val_rmse_inner`", "metrics.`evaluate.val_verdict_false_stable_rate`",
           "metrics.`train.n_parameters`", "metrics.`train.epochs_run`"]
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                  "--hide-scrollbars", "--no-first-run", "--no-default-browser-check"]


def find_browser() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# --- a minimal DevTools (websocket) client ------------------------------------------------------

class DevTools:
    """Just enough of RFC 6455 for Chromium's DevTools: masked text frames out, frames in."""

    def __init__(self, ws_url: str, timeout: float = 30.0):
        u = urllib.parse.urlparse(ws_url)
        self.sock = socket.create_connection((u.hostname, u.port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {u.path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("DevTools closed the connection during the handshake")
            head += chunk
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise ConnectionError(f"DevTools refused the websocket: {head[:200]!r}")
        self.buf = head.split(b"\r\n\r\n", 1)[1]
        self.next_id = 0

    def _read(self, n: int) -> bytes:
        while len(self.buf) < n:
            chunk = self.sock.recv(1 << 20)
            if not chunk:
                raise ConnectionError("DevTools closed the connection")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def _frame(self) -> tuple[int, bytes]:
        b0, b1 = self._read(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack(">H", self._read(2))[0]
        elif n == 127:
            n = struct.unpack(">Q", self._read(8))[0]
        mask = self._read(4) if b1 & 0x80 else None
        data = self._read(n)
        if mask:
            data = bytes(c ^ mask[i % 4] for i, c in enumerate(data))
        return b0, data

    def _message(self) -> dict:
        parts = []
        while True:
            b0, data = self._frame()
            opcode = b0 & 0x0F
            if opcode == 0x9:  # ping: answer, keep reading
                self._send(data, opcode=0xA)
                continue
            if opcode == 0x8:
                raise ConnectionError("DevTools closed the websocket")
            parts.append(data)
            if b0 & 0x80:
                return json.loads(b"".join(parts))

    def _send(self, payload: bytes, opcode: int = 0x1) -> None:
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 1 << 16:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        self.sock.sendall(head + mask + bytes(c ^ mask[i % 4] for i, c in enumerate(payload)))

    def call(self, method: str, **params) -> dict:
        self.next_id += 1
        self._send(json.dumps({"id": self.next_id, "method": method, "params": params}).encode())
        while True:  # skip events until our answer
            msg = self._message()
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"DevTools {method}: {msg['error']}")
                return msg.get("result", {})

    def evaluate(self, expression: str):
        res = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        return res.get("result", {}).get("value")

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self.sock.close()


@contextlib.contextmanager
def chromium(browser: str, width: int, height: int) -> Iterator[DevTools]:
    """Headless Chromium with a DevTools connection to its one page."""
    port = free_port()
    profile = tempfile.mkdtemp(prefix="chromium_")
    proc = subprocess.Popen([browser, *CHROMIUM_FLAGS, f"--remote-debugging-port={port}",
                             f"--user-data-dir={profile}", f"--window-size={width},{height}", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    tools = None
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as r:
                    pages = [t for t in json.load(r) if t.get("type") == "page"]
                if pages:
                    break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise SystemExit("mlflow_screenshots: chromium did not start (no DevTools page)")
            time.sleep(0.5)
        tools = DevTools(pages[0]["webSocketDebuggerUrl"], timeout=120)
        tools.call("Page.enable")
        tools.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                   mobile=False)
        yield tools
    finally:
        if tools is not None:
            tools.close()
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=30)
        shutil.rmtree(profile, ignore_errors=True)


def _center(tools: DevTools, element_js: str):
    """The centre of the element that ``element_js`` evaluates to, or None."""
    return tools.evaluate(f"(() => {{ const e = {element_js}; if (!e) return null; const r = e.getBoundingClientRect();"
                          " return [r.x + r.width / 2, r.y + r.height / 2]; })()")


def click(tools: DevTools, element_js: str) -> bool:
    """A real mouse click (press, release) on the element: what React's handlers expect."""
    xy = _center(tools, element_js)
    if xy is None:
        return False
    for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
        tools.call("Input.dispatchMouseEvent", type=kind, x=xy[0], y=xy[1], button="left", clickCount=1)
    time.sleep(0.5)
    return True


def close_assistant(tools: DevTools) -> None:
    """MLflow 3 opens its Assistant panel over a quarter of the page: close it."""
    click(tools, "document.querySelector('button[aria-label=Close]')")


def _select_items(tools: DevTools, index: int) -> list[str]:
    return tools.evaluate(f"[...document.querySelectorAll('.du-bois-light-select')[{index}]"
                          ".querySelectorAll('.du-bois-light-select-selection-item')]"
                          ".map(e => e.innerText.trim())") or []


def choose(tools: DevTools, index: int, wanted: list[str]) -> list[str]:
    """Make the ``index``-th multi-select of the page hold exactly ``wanted`` (the compare
    view's parameter and metric pickers): remove the others, type the missing ones."""
    box = f"document.querySelectorAll('.du-bois-light-select')[{index}]"
    for _ in range(50):
        other = (f"[...{box}.querySelectorAll('.du-bois-light-select-selection-item')]"
                 f".filter(e => !{json.dumps(wanted)}.includes(e.innerText.trim()))"
                 ".map(e => e.querySelector('.du-bois-light-select-selection-item-remove'))[0]")
        if not click(tools, other):
            break
    for name in wanted:
        if name in _select_items(tools, index):
            continue
        click(tools, f"{box}.querySelector('input')")
        tools.call("Input.insertText", text=name)
        time.sleep(1.0)
        for kind in ("keyDown", "keyUp"):
            tools.call("Input.dispatchKeyEvent", type=kind, key="Enter", code="Enter", windowsVirtualKeyCode=13)
        time.sleep(0.5)
    for kind in ("keyDown", "keyUp"):
        tools.call("Input.dispatchKeyEvent", type=kind, key="Escape", code="Escape", windowsVirtualKeyCode=27)
    return _select_items(tools, index)


def shoot(browser: str, url: str, path: Path, size: tuple[int, int], must_show: list[str],
          timeout: float = 120.0, settle: float = 3.0, arrange=None) -> float:
    """Load ``url``, wait until its text contains every string of ``must_show``, let
    ``arrange(tools)`` set the page up, capture it as ``path``; returns the seconds the page
    took to show. Raises SystemExit when it never does."""
    with chromium(browser, *size) as tools:
        t0 = time.monotonic()
        tools.call("Page.navigate", url=url)
        probe = ("(() => { const t = document.body ? document.body.innerText : '';"
                 f" return {json.dumps(must_show)}.every(s => t.includes(s)); }})()")
        while not tools.evaluate(probe):
            if time.monotonic() - t0 > timeout:
                text = tools.evaluate("document.body ? document.body.innerText.slice(0, 300) : ''")
                raise SystemExit(f"mlflow_screenshots: {url} did not show {must_show} within "
                                 f"{timeout:.0f} s; the page says: {text!r}")
            time.sleep(1.0)
        took = time.monotonic() - t0
        time.sleep(1.0)
        close_assistant(tools)
        if arrange is not None:
            arrange(tools)
        tools.call("Input.dispatchMouseEvent", type="mouseMoved", x=size[0] - 5, y=5)  # no hover tooltips
        time.sleep(settle)  # charts redraw after a change
        shot = tools.call("Page.captureScreenshot", format="png")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(shot["data"]))
        return took


# --- the MLflow server and the pages ------------------------------------------------------------

@contextlib.contextmanager
def mlflow_server(uri: str, timeout: float = 180.0) -> Iterator[str]:
    port = free_port()
    env = dict(os.environ, MLFLOW_SERVER_ENABLE_JOB_EXECUTION="false")
    artifacts = tempfile.mkdtemp(prefix="mlflow_art_")
    server = subprocess.Popen([sys.executable, "-m", "mlflow", "server", "--backend-store-uri", uri,
                               "--default-artifact-root", artifacts, "--host", "127.0.0.1",
                               "--port", str(port), "--workers", "1"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + timeout
        while True:
            try:
                urllib.request.urlopen(f"{base}/health", timeout=2)
                break
            except OSError as exc:
                if server.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit(f"mlflow_screenshots: mlflow server did not answer within "
                                     f"{timeout:.0f} s") from exc
                time.sleep(1)
        yield base
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(server.pid, signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            server.wait(timeout=30)
        shutil.rmtree(artifacts, ignore_errors=True)


def share_view(client, exp_id: str, parent: str, columns: list[str], order: str) -> str:
    """A shared view state (MLflow's viewStateShareKey): metric columns, sorted by ``order``."""
    state = {"selectedColumns": columns, "runsExpanded": {parent: True}, "orderByKey": order, "orderByAsc": True}
    client.set_experiment_tag(exp_id, "mlflow.sharedViewState.zubov", json.dumps(state))
    return "zubov"


def sweep_runs(client, experiment: str, sweeper: str | None = None):
    """(experiment id, the latest parent run, its children) of ``experiment``; None if absent."""
    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        return None
    runs = client.search_runs([exp.experiment_id], order_by=["attributes.start_time DESC"])
    parents = [r for r in runs if r.data.tags.get("zubov.role") == "parent"
               and (sweeper is None or r.data.tags.get("zubov.sweeper") == sweeper)]
    if not parents:
        return None
    parent = parents[0]
    children = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    return exp.experiment_id, parent, children


def compare_url(base: str, exp_id: str, run_ids: list[str]) -> str:
    ids = json.dumps(run_ids, separators=(",", ":"))
    return f"{base}/#/compare-runs?runs={ids}&experiments={json.dumps([exp_id], separators=(',', ':'))}"


def compare_arrangement(params: list[str], metrics: list[str]):
    """Parallel coordinates of ``params`` and ``metrics``; tables showing only what differs."""
    def arrange(tools: DevTools) -> None:
        got = choose(tools, 0, params), choose(tools, 1, metrics)
        if list(got) != [params, metrics]:
            raise SystemExit(f"mlflow_screenshots: the compare view took {got}, not {[params, metrics]}")
        click(tools, "document.querySelector('button[aria-label=\"Parameters - Show diff only\"]')")
        click(tools, "document.querySelector('h1, h2')")  # the focus off the pickers
    return arrange


def shoot_compare(browser: str, base: str, client, experiment: str, path: Path, params: list[str],
                  metrics: list[str], *, sweeper: str | None = None, timeout: float = 120.0,
                  size=(1900, 1500)) -> bool:
    """The compare view of the children of ``experiment``'s latest sweep (sorted by name)."""
    found = sweep_runs(client, experiment, sweeper)
    if found is None or not found[2]:
        return False
    exp_id, _, children = found
    children = sorted(children, key=lambda r: r.info.run_name)
    took = shoot(browser, compare_url(base, exp_id, [r.info.run_id for r in children]), path, size,
                 [children[0].info.run_name, children[-1].info.run_name, "Parallel Coordinates Plot"],
                 timeout=timeout, arrange=compare_arrangement(params, metrics))
    print(f"mlflow_screenshots: {path} ({len(children)} runs of {experiment}; page ready in {took:.0f} s)")
    return True


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "paper_figures")
    ap.add_argument("--metrics", type=Path, default=REPO / "paper_figures" / "metrics")
    ap.add_argument("--optuna-store", default=DEFAULT_OPTUNA_STORE,
                    help="MLflow store with an Optuna search (experiment ne39_optuna)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds a page may take to show its runs")
    args = ap.parse_args(argv)
    browser = find_browser()
    if browser is None:
        print("mlflow_screenshots: no chromium on PATH (apt-get install -y chromium); nothing done")
        return 0
    from mlflow.tracking import MlflowClient

    from zubov_exp.tracking_import import import_metrics

    with tempfile.TemporaryDirectory(prefix="mlflow_shots_") as tmp:
        uri = f"sqlite:///{tmp}/mlflow.db"
        import_metrics(args.metrics, uri)
        client = MlflowClient(uri)
        exp_id, parent, children = sweep_runs(client, EXPERIMENT)
        key = share_view(client, exp_id, parent.info.run_id, COLUMNS, "metrics.`evaluate.val_rmse`")
        with mlflow_server(uri) as base:
            took = shoot(browser, f"{base}/#/experiments/{exp_id}/runs?viewStateShareKey={key}",
                         args.out / "mlflow_runs.png", (1900, 1000), [parent.info.run_name, "evaluate.val_rmse"],
                         timeout=args.timeout)
            print(f"mlflow_screenshots: {args.out / 'mlflow_runs.png'} (page ready in {took:.0f} s)")
            shoot_compare(browser, base, client, EXPERIMENT, args.out / "mlflow_compare.png",
                          ["network.depth", "network.width"], ["evaluate.val_rmse"], timeout=args.timeout)
    optuna_db = args.optuna_store.removeprefix("sqlite:///")
    if args.optuna_store.startswith("sqlite:///") and not Path(optuna_db).exists():
        print(f"mlflow_screenshots: no Optuna store at {optuna_db}; mlflow_optuna_compare.png not made")
        return 0
    client = MlflowClient(args.optuna_store)
    found = sweep_runs(client, OPTUNA_EXPERIMENT, "optuna")
    if found is None:
        print(f"mlflow_screenshots: no Optuna search in {args.optuna_store}; mlflow_optuna_compare.png not made")
        return 0
    with mlflow_server(args.optuna_store) as base:
        shoot_compare(browser, base, client, OPTUNA_EXPERIMENT, args.out / "mlflow_optuna_compare.png",
                      ["network.depth", "network.width", "trainer.lr", "trainer.max_epochs"], ["objective"],
                      sweeper="optuna", timeout=args.timeout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
