"""Algorithm 2, step 4: fit ``V_NN`` to the training set, checked on the validation set.

:func:`train_model` runs Adam (+ cosine decay) under ``lightning.Trainer`` with a checkpoint
of the best validation loss and early stopping, then an optional full-batch L-BFGS
refinement that keeps the best-on-validation weights, then an optional PDE fine-tuning phase
(``trainer.pde_finetune_epochs``: data + Zubov-PDE loss at a low learning rate, starting
from the network fitted by the data loss alone), and saves the result with
:func:`~zubov_exp.models.io.save_model`. :func:`train_composite` trains the classifier +
regressor pair with it and calibrates the pair's threshold. Neither logs to MLflow: the
caller gets the learning curves in ``history`` and logs what it wants.

Ctrl-C or SIGTERM during ``trainer.fit`` comes out of :func:`train_model` as a plain
``KeyboardInterrupt``, as it does anywhere else in the app (which then exits 130 and ends the
MLflow run KILLED): Lightning's own handling of it (a "Detected KeyboardInterrupt" message,
SIGINT ignored from then on, ``sys.exit(1)``) never runs, see :func:`_interrupts_pass_lightning`.
"""

from __future__ import annotations

import contextlib
import copy
import json
import logging
import math
import signal
import time
import warnings
from pathlib import Path
from typing import Iterator, NamedTuple, Optional, Sequence

import lightning.pytorch as pl
import numpy as np
import torch
from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint

from zubov_exp.keys import config_key
from zubov_exp.models.composite import CompositeModel, calibrate_composite, save_composite
from zubov_exp.models.config import NetworkConfig, TrainerConfig
from zubov_exp.models.io import ZubovModel, save_model
from zubov_exp.models.lightning import FandW, ZubovDataModule, ZubovRegressor, check_dataset
from zubov_exp.models.network import ZubovNet

HISTORY_FILE = "history.json"
CHECKPOINT_DIR = "checkpoints"
log = logging.getLogger(__name__)


class NoAdvertisements(logging.Filter):
    """Drops Lightning's promotions ("Tip: ... try installing litlogger / litmodels ...") and
    its "Detected KeyboardInterrupt" line (the app says in one line of its own what an
    interrupt stopped) from the training log; every other message passes."""

    def filter(self, record: logging.LogRecord) -> bool:
        msg = record.getMessage()
        if "Detected KeyboardInterrupt" in msg:
            return False
        return not ("Tip:" in msg and ("litlogger" in msg or "litmodels" in msg))


#: the logger behind lightning's rank_zero_info, which prints the promotions
_RANK_ZERO_LOG = logging.getLogger("lightning.pytorch.utilities.rank_zero")
if not any(isinstance(f, NoAdvertisements) for f in _RANK_ZERO_LOG.filters):
    _RANK_ZERO_LOG.addFilter(NoAdvertisements())


class HistoryCallback(pl.Callback):
    """Collects the per-epoch metrics into lists (``epoch`` counts finished epochs, from 1)."""

    KEYS = ("train_loss", "val_loss", "val_rmse", "train_data", "train_pde")

    def __init__(self):
        self.history: dict[str, list] = {"epoch": [], "lr": []}
        for k in self.KEYS:
            self.history[k] = []

    def on_train_epoch_start(self, trainer: pl.Trainer, pl_module: pl.LightningModule) -> None:
        # the epoch's learning rate (the cosine schedule steps before on_train_epoch_end)
        self._lr = float(trainer.optimizers[0].param_groups[0]["lr"])

    def on_train_epoch_end(self, trainer: pl.Trainer, pl_module: pl.LightningModule) -> None:
        m = trainer.callback_metrics
        self.history["epoch"].append(int(trainer.current_epoch) + 1)
        self.history["lr"].append(self._lr)
        for k in self.KEYS:
            if k in m:
                self.history[k].append(float(m[k]))

    # stored in the resume checkpoint (``last.ckpt``), so a resumed fit keeps the epochs before
    def state_dict(self) -> dict:
        return {"history": copy.deepcopy(self.history)}

    def load_state_dict(self, state_dict: dict) -> None:
        self.history = copy.deepcopy(state_dict["history"])


class _SignalDuringFit(BaseException):
    """Raised by :func:`_interrupts_pass_lightning`'s handler of SIGINT / SIGTERM inside
    ``trainer.fit``. Not a KeyboardInterrupt, so Lightning's ``_call_and_handle_interrupt``
    takes it as any other exception: its callbacks see it, it tears down (restoring the signal
    handlers it replaced) and re-raises it. A BaseException, so that no ``except Exception``
    on the way swallows it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


class _InterruptWatch(pl.Callback):
    """Notes a KeyboardInterrupt that reached Lightning all the same (one raised by code, not
    by our signal handler): Lightning then calls ``sys.exit(1)``, which
    :func:`_interrupts_pass_lightning` turns back into the KeyboardInterrupt.

    Also keeps the signal that :func:`_interrupts_pass_lightning`'s handler took
    (``signum``) and raises it again at the next batch's or epoch's end. A Python signal
    handler runs wherever the interpreter happens to be, and where that is a finalizer
    (``__del__``, a weakref callback) or a callback from C++, the exception it raises is
    printed as "Exception ignored" and dropped: fit would go on as if no signal had come
    (seen once in a CI run: the app trained on and exited 0)."""

    def __init__(self):
        self.interrupt: KeyboardInterrupt | None = None
        self.signum: int | None = None

    def on_exception(self, trainer, pl_module, exception: BaseException) -> None:
        if isinstance(exception, KeyboardInterrupt):
            self.interrupt = exception

    def _raise_pending(self) -> None:
        if self.signum is not None:
            raise _SignalDuringFit(self.signum)

    def on_train_batch_end(self, *args, **kwargs) -> None:
        self._raise_pending()

    def on_validation_batch_end(self, *args, **kwargs) -> None:
        self._raise_pending()

    def on_train_epoch_end(self, trainer, pl_module) -> None:
        self._raise_pending()


@contextlib.contextmanager
def _interrupts_pass_lightning(watch: _InterruptWatch) -> Iterator[None]:
    """Around ``trainer.fit``: SIGINT and SIGTERM raise :class:`_SignalDuringFit` instead of
    KeyboardInterrupt, and leave the block as ``KeyboardInterrupt``; so does a
    KeyboardInterrupt that Lightning caught (``watch`` saw it) and answered with exit(1),
    with the SIGINT handler that Lightning had set to "ignore" put back. A signal whose
    exception was dropped on the way (see :class:`_InterruptWatch`) is raised again by
    ``watch`` at the next batch, or here if fit ended first. The handlers of both signals
    are restored on the way out."""
    def handler(signum, frame):
        watch.signum = signum
        raise _SignalDuringFit(signum)

    sigs = (signal.SIGINT, signal.SIGTERM)
    previous = {s: signal.getsignal(s) for s in sigs}
    try:
        for s in sigs:
            signal.signal(s, handler)
        installed = True
    except ValueError:  # not the main thread: signals are the main thread's business
        installed = False
    try:
        yield
        if watch.signum is not None:  # its exception was dropped and fit ended all the same
            raise _SignalDuringFit(watch.signum)
    except _SignalDuringFit as exc:
        raise KeyboardInterrupt(f"signal {exc.signum} during training") from None
    except SystemExit:
        if watch.interrupt is None:
            raise
        raise KeyboardInterrupt(*watch.interrupt.args) from None
    finally:
        if installed:
            for s, h in previous.items():
                if h is not None:  # None: set outside Python, cannot be put back
                    signal.signal(s, h)


def _accelerator(cfg: TrainerConfig) -> str:
    if cfg.accelerator == "cpu":
        return "cpu"
    if torch.cuda.is_available():
        return "gpu"
    if cfg.accelerator == "gpu":
        warnings.warn("trainer.accelerator='gpu' but CUDA is not available; training on the CPU",
                      stacklevel=2)
    return "cpu"


@torch.no_grad()
def _mse(net: ZubovNet, x: torch.Tensor, v: torch.Tensor, batch: int = 65536) -> float:
    was_training = net.training
    net.eval()
    sse = 0.0
    for s in range(0, x.shape[0], batch):
        e = net(x[s:s + batch]) - v[s:s + batch]
        sse += float((e * e).sum())
    net.train(was_training)
    return sse / x.shape[0]


def _lbfgs(module: ZubovRegressor, xt, vt, xv, vv, cfg: TrainerConfig, best_val: float,
           progress: bool) -> dict:
    """Full-batch L-BFGS on the training loss; keeps the best weights on ``val``."""
    net = module.net
    opt = torch.optim.LBFGS(net.parameters(), lr=1.0, max_iter=cfg.lbfgs_max_iter,
                            history_size=50, line_search_fn="strong_wolfe",
                            tolerance_grad=1e-12, tolerance_change=1e-16)

    def closure():
        opt.zero_grad()
        loss, _ = module.total_loss(xt, vt)
        loss.backward()
        return loss

    best_state = copy.deepcopy(net.state_dict())
    out = {"lbfgs_step": [], "lbfgs_train_loss": [], "lbfgs_val_loss": []}
    steps = range(1, cfg.lbfgs_steps + 1)
    if progress:
        from tqdm.auto import tqdm

        steps = tqdm(steps, desc="L-BFGS", leave=False)
    net.train()
    for k in steps:
        opt.step(closure)
        loss = float(module.total_loss(xt, vt)[0].detach())
        val = _mse(net, xv, vv)
        if not (math.isfinite(loss) and math.isfinite(val)):
            break
        out["lbfgs_step"].append(k)
        out["lbfgs_train_loss"].append(loss)
        out["lbfgs_val_loss"].append(val)
        if val < best_val:
            best_val = val
            best_state = copy.deepcopy(net.state_dict())
    net.load_state_dict(best_state)
    return out


def _pde_finetune(module: ZubovRegressor, xt, vt, xv, vv, cfg: TrainerConfig,
                  progress: bool) -> dict:
    """``cfg.pde_finetune_epochs`` epochs of Adam at the constant rate ``cfg.pde_finetune_lr``
    on the data loss plus ``cfg.pde_weight`` times the PDE term (mini-batches of
    ``cfg.batch_size``, shuffled by a generator seeded with ``cfg.seed``); the last weights
    are kept, and ``module.pde_weight`` stays at ``cfg.pde_weight``."""
    net = module.net
    module.pde_weight = float(cfg.pde_weight)
    opt_cls = torch.optim.Adam if cfg.optimizer == "adam" else torch.optim.AdamW
    opt = opt_cls(net.parameters(), lr=cfg.pde_finetune_lr, weight_decay=cfg.weight_decay)
    gen = torch.Generator().manual_seed(cfg.seed)
    out: dict = {k: [] for k in ("finetune_epoch", "finetune_train_loss", "finetune_train_data",
                                 "finetune_train_pde", "finetune_val_loss")}
    epochs = range(1, cfg.pde_finetune_epochs + 1)
    if progress:
        from tqdm.auto import tqdm

        epochs = tqdm(epochs, desc="PDE fine-tuning", leave=False)
    n = xt.shape[0]
    net.train()
    for k in epochs:
        order = torch.randperm(n, generator=gen).to(xt.device)
        sums = {"loss": 0.0, "data": 0.0, "pde": 0.0}
        for s in range(0, n, cfg.batch_size):
            idx = order[s:s + cfg.batch_size]
            loss, parts = module.total_loss(xt[idx], vt[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            m = int(idx.shape[0])
            sums["loss"] += float(loss.detach()) * m
            sums["data"] += float(parts["train_data"]) * m
            sums["pde"] += float(parts["train_pde"]) * m
        val = _mse(net, xv, vv)
        out["finetune_epoch"].append(k)
        out["finetune_train_loss"].append(sums["loss"] / n)
        out["finetune_train_data"].append(sums["data"] / n)
        out["finetune_train_pde"].append(sums["pde"] / n)
        out["finetune_val_loss"].append(val)
        if not math.isfinite(val):
            raise FloatingPointError(
                f"PDE fine-tuning diverged at epoch {k} (validation loss {val}); lower "
                f"trainer.pde_finetune_lr={cfg.pde_finetune_lr}")
    return out


def train_model(
    train: dict,
    val: dict,
    *,
    network: NetworkConfig,
    trainer: TrainerConfig,
    region_low,
    region_high,
    out_dir: str | Path,
    f_and_W: Optional[FandW] = None,
    alpha: Optional[float] = None,
    progress: bool = True,
    state_names: Optional[Sequence[str]] = None,
    system_name: Optional[str] = None,
    M: Optional[float] = None,
) -> tuple[ZubovModel, dict]:
    """Fit ``V_NN`` (Algorithm 2) and save it into ``out_dir``.

    Parameters
    ----------
    train, val : dict
        Data sets ``{"x": (N, dim), "V": (N,), "kind": (N,)}`` from Algorithm 1.
    network, trainer : NetworkConfig, TrainerConfig
        Architecture and training schedule.
    region_low, region_high : (dim,) array_like
        Region box (input normalisation), e.g. ``system.region.low/high``.
    out_dir : path
        Receives ``model.pt`` + ``model.json`` (:func:`save_model`), ``history.json`` and
        ``checkpoints/best.ckpt`` (best Adam epoch, weights only).
    f_and_W : callable, optional
        ``x -> (f(x), W(x))`` on float64 tensors (e.g. ``system.f_and_W``), needed when
        ``trainer.pde_weight > 0``.
    alpha : float, optional
        Scale of the labels ``V = tanh(alpha I)``; needed when ``trainer.pde_weight > 0``,
        stored in the model's metadata in any case.
    progress : bool
        Lightning's progress bar and model summary (and a tqdm bar for L-BFGS).
    state_names, system_name, M : optional
        Metadata stored with the model.

    Returns
    -------
    model : ZubovModel
        The best-on-validation network, on the CPU, in eval mode.
    history : dict
        ``epoch``, ``train_loss``, ``val_loss``, ``val_rmse``, ``lr`` (lists, one entry per
        Adam epoch), ``lbfgs_step``, ``lbfgs_train_loss``, ``lbfgs_val_loss`` (per outer
        L-BFGS step), with ``trainer.pde_finetune_epochs > 0`` ``finetune_epoch``,
        ``finetune_train_loss``, ``finetune_train_data``, ``finetune_train_pde``,
        ``finetune_val_loss`` (per fine-tuning epoch), and scalars ``initial_val_loss`` (untrained network),
        ``best_val_loss`` (validation MSE of the returned model), ``best_epoch`` (best
        epoch of the Adam phase), ``epochs_run``, ``seconds_adam``, ``seconds_lbfgs``,
        ``seconds_finetune``.
    """
    dim, (xt, vt), (xv, vv) = _checked_data(train, val, network, trainer)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)

    with _training_settings(trainer, progress):
        pl.seed_everything(trainer.seed, workers=True, verbose=False)
        net = ZubovNet(dim, network, region_low, region_high)
        module = ZubovRegressor(net, trainer, f_and_W=f_and_W, alpha=alpha)
        data = ZubovDataModule(train, val, dim, trainer.batch_size, seed=trainer.seed)
        xv_t, vv_t = torch.as_tensor(xv), torch.as_tensor(vv)
        initial = _mse(net, xv_t, vv_t)
        accel = _accelerator(trainer)
        key = _resume_key(xt, vt, xv, vv, network, trainer, region_low, region_high, alpha,
                          f_and_W is not None)
        adam = _fit_adam(module, data, trainer, accel, out_dir, progress, initial, key)
        history = adam.history
        t1 = time.perf_counter()
        if trainer.lbfgs_steps > 0:
            device = torch.device("cuda") if accel == "gpu" else torch.device("cpu")
            module.to(device)
            tensors = [torch.as_tensor(a, device=device) for a in (xt, vt, xv, vv)]
            lb = _lbfgs(module, *tensors, cfg=trainer, best_val=adam.best_val, progress=progress)
            module.to("cpu")
            history.update(lb)
        else:
            history.update({"lbfgs_step": [], "lbfgs_train_loss": [], "lbfgs_val_loss": []})
        seconds_lbfgs = time.perf_counter() - t1
        t2 = time.perf_counter()
        if trainer.pde_finetune_epochs > 0:
            device = torch.device("cuda") if accel == "gpu" else torch.device("cpu")
            module.to(device)
            tensors = [torch.as_tensor(a, device=device) for a in (xt, vt, xv, vv)]
            history.update(_pde_finetune(module, *tensors, cfg=trainer, progress=progress))
            module.to("cpu")
        seconds_finetune = time.perf_counter() - t2

    net = module.net.cpu().eval()
    final_val = _mse(net, xv_t, vv_t)
    history.update({
        "initial_val_loss": float(initial),
        "best_val_loss": float(final_val),
        "best_epoch": int(adam.best_epoch),
        "epochs_run": len(history["epoch"]),
        "seconds_adam": float(adam.seconds),
        "seconds_lbfgs": float(seconds_lbfgs),
        "seconds_finetune": float(seconds_finetune),
    })
    extra = {k: history[k] for k in ("initial_val_loss", "best_val_loss", "best_epoch",
                                     "epochs_run", "seconds_adam", "seconds_lbfgs",
                                     "seconds_finetune")}
    extra["val_rmse"] = math.sqrt(final_val)
    extra["n_train"], extra["n_val"] = int(xt.shape[0]), int(xv.shape[0])
    model = ZubovModel(net, region_low, region_high, state_names=state_names, trainer=trainer,
                       system=system_name, alpha=alpha, M=M, extra=extra)
    save_model(model, out_dir)
    (out_dir / HISTORY_FILE).write_text(json.dumps(history, indent=1) + "\n")
    return model, history


def _checked_data(train, val, network, trainer):
    """``(dim, (x, V) of train, (x, V) of val)`` as checked arrays; a one-line error for
    configs of the wrong type or data of the wrong shape."""
    if not isinstance(network, NetworkConfig) or not isinstance(trainer, TrainerConfig):
        raise TypeError(
            f"network and trainer must be NetworkConfig and TrainerConfig, got "
            f"{type(network).__name__} and {type(trainer).__name__}"
        )
    if not isinstance(train, dict) or np.ndim(train.get("x")) != 2:
        got = np.shape(train.get("x")) if isinstance(train, dict) else type(train).__name__
        raise ValueError(f"train must be a dict whose 'x' has shape (N, dim), got {got}")
    dim = int(np.shape(train["x"])[1])
    return dim, check_dataset(train, dim, "train"), check_dataset(val, dim, "val")


@contextlib.contextmanager
def _training_settings(trainer: TrainerConfig, progress: bool) -> Iterator[None]:
    """Inside the block: torch's threads are ``trainer.num_threads`` and, without
    ``progress``, Lightning logs warnings only; both are put back on the way out."""
    threads = torch.get_num_threads()
    torch.set_num_threads(trainer.num_threads)
    lightning_log = logging.getLogger("lightning.pytorch")
    log_level = lightning_log.level
    if not progress:
        lightning_log.setLevel(logging.WARNING)
    try:
        yield
    finally:
        torch.set_num_threads(threads)
        lightning_log.setLevel(log_level)


class _AdamResult(NamedTuple):
    history: dict  # the per-epoch lists of :class:`HistoryCallback` (empty ones dropped)
    best_val: float  # the validation MSE of the best epoch (the untrained one's if none)
    best_epoch: int  # 0: no epoch beat the untrained network's checkpoint
    seconds: float


def _resume_key(xt, vt, xv, vv, network, trainer, region_low, region_high, alpha,
                pde: bool) -> str:
    """What a resumable Adam phase must match: the data's bytes, the network and trainer
    configs, the region, ``alpha`` and whether the PDE term is on."""
    import dataclasses

    return config_key(*(np.asarray(a) for a in (xt, vt, xv, vv)),
                      [dataclasses.asdict(network), dataclasses.asdict(trainer),
                       np.asarray(region_low, float).tolist(),
                       np.asarray(region_high, float).tolist(), alpha, pde])


def _fit_adam(module: ZubovRegressor, data: ZubovDataModule, trainer: TrainerConfig, accel: str,
              out_dir: Path, progress: bool, initial: float, key: str) -> _AdamResult:
    """The Adam phase under ``lightning.Trainer``: a checkpoint of the best validation loss
    (``out_dir/checkpoints/best.ckpt``), early stopping if configured, interrupts passed on
    as KeyboardInterrupt; ``module`` ends with the best epoch's weights.

    Resumable: after every epoch the whole training state (weights, optimiser, schedule,
    callbacks, the history so far) goes to ``checkpoints/last.ckpt`` beside ``last.key``
    (``key``: :func:`_resume_key`). A rerun whose key matches continues with the epoch that
    was running instead of epoch 0 (an interrupted 45-minute fit loses that epoch); any other
    key starts afresh. A resumed fit reaches the same number of epochs but is not the same
    bits as an uninterrupted one (the batches' shuffling restarts with the seed). Both files
    are removed once the phase has finished."""
    ckpt_dir = out_dir / CHECKPOINT_DIR
    ckpt = ModelCheckpoint(dirpath=ckpt_dir, filename="best",
                           monitor="val_loss", mode="min", save_top_k=1,
                           save_weights_only=True, enable_version_counter=False)
    # at each epoch's end, after the history took the epoch (its place in ``callbacks``)
    last = ModelCheckpoint(dirpath=ckpt_dir, filename="last", monitor=None, save_top_k=1,
                           every_n_epochs=1, enable_version_counter=False,
                           save_on_train_epoch_end=True)
    last_ckpt, last_key = ckpt_dir / "last.ckpt", ckpt_dir / "last.key"
    resume = (last_ckpt.is_file() and last_key.is_file()
              and last_key.read_text().strip() == key)
    if not resume:
        last_ckpt.unlink(missing_ok=True)
    ckpt_dir.mkdir(parents=True, exist_ok=True)
    last_key.write_text(key + "\n")
    if resume:
        log.info("training: resuming from %s", last_ckpt)
    hist_cb = HistoryCallback()
    watch = _InterruptWatch()
    callbacks = [ckpt, hist_cb, last, watch]
    if trainer.early_stopping_patience:
        callbacks.append(EarlyStopping(monitor="val_loss", mode="min",
                                       patience=trainer.early_stopping_patience))
    fit = pl.Trainer(
        accelerator=accel, devices=1, max_epochs=trainer.max_epochs, logger=False,
        callbacks=callbacks, enable_progress_bar=progress, enable_model_summary=progress,
        num_sanity_val_steps=0, log_every_n_steps=trainer.log_every_n_steps,
        default_root_dir=out_dir,
    )
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r".*does not have many workers.*")
        warnings.filterwarnings("ignore", message=r".*log_every_n_steps.*")
        warnings.filterwarnings("ignore", message=r".*LeafSpec.*")
        warnings.filterwarnings("ignore", message=r".*exists and is not empty.*")  # last.key
        with _interrupts_pass_lightning(watch):
            fit.fit(module, datamodule=data, ckpt_path=last_ckpt if resume else None)
    seconds = time.perf_counter() - t0
    last_ckpt.unlink(missing_ok=True)  # finished: nothing to resume
    last_key.unlink(missing_ok=True)

    best_val, best_epoch = initial, 0
    if ckpt.best_model_path:
        state = torch.load(ckpt.best_model_path, map_location="cpu", weights_only=True)
        module.load_state_dict(state["state_dict"])
        best_val = float(ckpt.best_model_score)
        vals = hist_cb.history["val_loss"]
        best_epoch = int(np.argmin(vals)) + 1 if vals else 0
    history = {k: v for k, v in hist_cb.history.items() if v or k in ("epoch", "val_loss")}
    return _AdamResult(history, best_val, best_epoch, seconds)


def train_composite(
    train: dict,
    val: dict,
    calib: dict,
    *,
    network: NetworkConfig,
    classifier_network: NetworkConfig,
    trainer: TrainerConfig,
    classifier_trainer: TrainerConfig,
    out_dir: str | Path,
    false_stable_target: float,
    threshold: Optional[float] = None,
    false_unstable_target: Optional[float] = None,
    f_and_W: Optional[FandW] = None,
    **common,
) -> tuple[CompositeModel, dict, dict]:
    """Fit the classifier + regressor pair (:mod:`zubov_exp.models.composite`), calibrate its
    threshold on the calibration samples ``calib`` (``x``, ``V``) and save it into ``out_dir``.

    The regressor (``network``, ``trainer``, the PDE term through ``f_and_W``) learns ``V`` on
    the stable rows (``V < 1``) of ``train`` and ``val``; the classifier
    (``classifier_network``, ``classifier_trainer``, no PDE term) learns ``1{V >= 1}`` on all
    rows. Each is trained by :func:`train_model` into ``regressor/`` and ``classifier/``;
    ``threshold``, ``false_stable_target`` and ``false_unstable_target`` go to
    :func:`~zubov_exp.models.composite.calibrate_composite`, and
    :func:`~zubov_exp.models.composite.save_composite` writes the folder. ``common``: the
    other arguments of :func:`train_model` (region, ``alpha``, metadata), the same for both.

    Returns the model and the learning curves of the regressor and of the classifier.
    """
    out_dir = Path(out_dir)
    stable_tr, stable_va = train["V"] < 1, val["V"] < 1
    regressor, history = train_model(
        {k: v[stable_tr] for k, v in train.items()}, {k: v[stable_va] for k, v in val.items()},
        network=network, trainer=trainer, out_dir=out_dir / "regressor", f_and_W=f_and_W,
        **common)

    def unstable_label(d: dict) -> dict:
        return {**d, "V": (d["V"] >= 1).astype(np.float64)}

    classifier, clf_history = train_model(
        unstable_label(train), unstable_label(val), network=classifier_network,
        trainer=classifier_trainer, out_dir=out_dir / "classifier", **common)
    model = calibrate_composite(classifier, regressor, calib, false_stable_target,
                                threshold=threshold, false_unstable_target=false_unstable_target)
    save_composite(model, out_dir)
    return model, history, clf_history
