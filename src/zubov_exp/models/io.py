"""A trained ``V_NN`` with its metadata: evaluation on numpy arrays, save and load.

A saved model is a folder with two small files:

* ``model.pt`` -- the network's ``state_dict`` (weights and normalisation buffers),
* ``model.json`` -- everything needed to rebuild it (architecture, region, dim, state names,
  system name, alpha, M, training config), in plain JSON types and no paths,

so :func:`load_zubov_model` works on a copy of the folder anywhere (a fresh clone, a DVC cache).

Evaluation (:func:`evaluate_nets`) checks and converts the states once per call and runs every
network of a model (one, or a composite's two) over the same batches; the default float64
path gives the bits of one ``net(x)`` per batch. ``load_model(folder, dtype="float32")`` or
``model.astype("float32")`` casts the weights to float32 (the feature map and normalisation stay
float64, the outputs are float64 arrays): less time per state, max ``|dV|`` 4.7e-7 on the NE39
validation set (benchmarks/README.md).

Region and verdicts. A model knows the box it was trained on (``region_low``/``region_high``);
:meth:`ZubovModel.in_region` says which states lie in it (closed box, with a tolerance of
:data:`REGION_RTOL` of each side so a state computed on the boundary counts as inside), and
:meth:`ZubovModel.predict_doa` calls no state outside it stable: there the network
extrapolates, and "unstable" is the safe answer (``outside="raise"`` refuses such states,
``outside="extrapolate"`` keeps the bare ``V_NN < level``); ``model(x)`` returns the
extrapolated value everywhere.

Certificates. A certificate (``python -m zubov_exp.certify ... --attach``) is written beside
the model folder, as ``<folder>.certificate.json`` (:func:`certificate_path`), not inside it: the
folder is a DVC stage's output (``models/vdp`` of stage ``vdp_nn``), which another stage may not
write into. It records the level and a fingerprint of the model's files
(:func:`model_fingerprint`); :func:`load_certificate` (called by ``load_model``) attaches it to
the model only when the fingerprint matches, so a retrained model never inherits an old level.
``predict_doa`` with no ``level`` then uses the certified level (:meth:`ZubovModel.verdict_level`).
"""

from __future__ import annotations

import copy
import hashlib
import json
import warnings
from dataclasses import fields, replace
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
import torch

from zubov_exp.models.config import DTYPES, NetworkConfig, TrainerConfig
from zubov_exp.models.network import ZubovNet, count_parameters, feature_box

WEIGHTS_FILE = "model.pt"
META_FILE = "model.json"
FORMAT_VERSION = 1
#: Default level of :meth:`ZubovModel.predict_doa`, see there.
DEFAULT_LEVEL = 0.99
#: Default number of states per batch of ``model(x)``: it fixes which rows share a kernel
#: call, and so the default path's bits (a ``sigmoid`` output computes the last ``N mod 16``
#: rows of a batch with the scalar libm); measured near the fastest, benchmarks/README.md.
DEFAULT_BATCH = 65536
#: Rows per pass through the layers within a batch when torch runs one thread (no effect on
#: the float64 bits): 1.6x faster per state than whole batches, the activations stay in
#: cache. With several threads every op is a parallel region whose threads must all get a
#: core, and on a shared machine such small blocks waited 2.7x longer than whole batches
#: (benchmarks/README.md), so there the layers run on whole batches (see evaluate_nets).
DEFAULT_BLOCK = 8192
_TORCH_DTYPES = {"float64": torch.float64, "float32": torch.float32}
#: ``in_region`` tolerance, relative to the larger of a box side's width and its bounds'
#: magnitudes: a state within a few hundred float64 ulps of a face (as ``center + halfwidth``
#: or a grid's last point) counts as inside; one outside by 1e-9 of the side does not.
REGION_RTOL = 1e-12
#: What :meth:`ZubovModel.predict_doa` does with a state outside the model's region.
OUTSIDE_POLICIES = ("unstable", "raise", "extrapolate")
#: Suffix of the certificate file beside a model folder (:func:`certificate_path`).
CERTIFICATE_SUFFIX = ".certificate.json"
#: The files whose bytes define a saved model's values (:func:`model_fingerprint`).
_MODEL_FILES = (WEIGHTS_FILE, META_FILE, "composite.json")


def _tolerance(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    return REGION_RTOL * np.maximum(high - low, np.maximum(np.abs(low), np.abs(high)))


def region_coordinates(net: ZubovNet, arr: np.ndarray, low: np.ndarray, high: np.ndarray,
                       names: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """The coordinates in which a model's region is a box, and that box: ``(z, z_low, z_high,
    z_names)`` for the float64 ``(N, dim)`` states ``arr`` and the region ``[low, high]``.

    They are the network's own inputs before the normalisation (:func:`feature_box`): the
    states themselves for ``input: state``, and for the angle inputs each angle minus the
    reference angle, the other states as they are. A network on angle differences cannot tell
    two states apart that differ by a common shift of every angle (the line of equilibria of a
    power system), so neither may its region: a trajectory that drifts along that line stays
    where the model has learned. ``angle_trig`` sees each difference only through its sine and
    cosine, so a difference counts modulo 2 pi (wrapped into ``[z_low, z_low + 2 pi)``).
    """
    angles = net.cfg.angle_indices if net.cfg.needs_angles() else None
    keep, is_angle, z_low, z_high = feature_box(low, high, angles)
    z = arr[:, keep]
    z_names = [str(names[k]) for k in keep]
    if angles is not None:
        ref = int(angles[-1])
        z = z - np.where(is_angle, arr[:, ref: ref + 1], 0.0)
        z_names = [f"{n} - {names[ref]}" if a else n for n, a in zip(z_names, is_angle)]
        if net.trig:
            z[:, is_angle] = z_low[is_angle] + np.mod(z[:, is_angle] - z_low[is_angle], 2 * np.pi)
    return z, z_low, z_high, z_names


def region_mask(arr: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``True`` for each row of ``arr`` inside the closed box ``[low, high]``, each side
    widened by :data:`REGION_RTOL` of its scale (see there)."""
    tol = _tolerance(low, high)
    return np.all((arr >= low - tol) & (arr <= high + tol), axis=1)


def nets_region_mask(nets: Sequence[ZubovNet], arr: np.ndarray, low: np.ndarray,
                     high: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """``True`` for each state inside the region of every net (each in its own coordinates,
    :func:`region_coordinates`)."""
    inside = np.ones(len(arr), dtype=bool)
    for net in nets:
        z, z_low, z_high, _ = region_coordinates(net, arr, low, high, names)
        inside &= region_mask(z, z_low, z_high)
    return inside


def check_outside(outside: Any) -> str:
    """``outside`` if it is one of :data:`OUTSIDE_POLICIES`, else ``ValueError``."""
    if not isinstance(outside, str) or outside not in OUTSIDE_POLICIES:
        raise ValueError(f"outside must be one of {list(OUTSIDE_POLICIES)}, got {outside!r}")
    return outside


def outside_error(nets: Sequence[ZubovNet], arr: np.ndarray, inside: np.ndarray,
                  low: np.ndarray, high: np.ndarray, names: Sequence[str]) -> ValueError:
    """The one-line error for ``outside="raise"``: how many rows lie outside, and the first
    one's first coordinate outside its bounds (:func:`region_coordinates`)."""
    bad = np.nonzero(~inside)[0]
    i = int(bad[0])
    for net in nets:
        z, z_low, z_high, z_names = region_coordinates(net, arr[i: i + 1], low, high, names)
        tol = _tolerance(z_low, z_high)
        out = np.nonzero((z[0] < z_low - tol) | (z[0] > z_high + tol))[0]
        if out.size:
            j = int(out[0])
            break
    return ValueError(
        f"{bad.size} of {len(arr)} states lie outside the model's region (the box it was "
        f"trained on); first: row {i}, {z_names[j]} = {float(z[0, j])!r} not in "
        f"[{float(z_low[j])!r}, {float(z_high[j])!r}] (outside='unstable' calls them unstable, "
        "outside='extrapolate' keeps V_NN < level)")


def check_level(level: Any) -> float:
    if isinstance(level, bool) or not isinstance(level, (int, float, np.floating)) \
            or not 0.0 < level <= 1.0:
        raise ValueError(f"level must lie in (0, 1], got {level!r}")
    return float(level)


def region_verdict(model, x: Any, level: Optional[float], outside: str) -> np.ndarray:
    """:meth:`ZubovModel.predict_doa` for any model with ``check_states``, ``region_low``,
    ``region_high``, ``state_names``, ``verdict_level`` and ``__call__`` (also a composite)."""
    check_outside(outside)
    level, _ = model.verdict_level(level)
    arr = model.check_states(x)
    called = model(arr) < level
    if outside == "extrapolate":
        return called
    inside = model.in_region(arr)
    if outside == "raise" and not inside.all():
        raise outside_error(model.nets, arr, inside, model.region_low, model.region_high,
                            model.state_names)
    return called & inside


def certified_level(certificate: Optional[dict], level: Optional[float]) -> tuple[float, str]:
    """``(level, why)`` for a verdict: the given ``level`` (``why = "given"``), else the
    certificate's (``"certified"``), else :data:`DEFAULT_LEVEL` (``"default"``)."""
    if level is not None:
        return check_level(level), "given"
    if certificate is not None and certificate.get("level") is not None:
        return float(certificate["level"]), "certified"
    return DEFAULT_LEVEL, "default"


def certificate_path(folder: str | Path) -> Path:
    """Where a model folder's certificate lives: ``models/vdp`` -> ``models/vdp.certificate.json``
    (beside the folder, see the module docstring)."""
    folder = Path(folder)
    if folder.name in ("", ".", ".."):  # "." or "..": name the folder itself
        folder = folder.resolve()
    return folder.parent / (folder.name + CERTIFICATE_SUFFIX)


def model_fingerprint(folder: str | Path) -> str:
    """SHA-256 over the saved model's files in ``folder`` (``model.pt``, ``model.json`` and
    ``composite.json`` at any depth; their paths relative to ``folder`` and their bytes): it
    changes whenever the model's values can."""
    folder = Path(folder)
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.name in _MODEL_FILES)
    if not files:
        raise FileNotFoundError(f"{folder} holds no saved model (no {' or '.join(_MODEL_FILES)})")
    h = hashlib.sha256()
    for p in files:
        h.update(p.relative_to(folder).as_posix().encode() + b"\0")
        h.update(p.read_bytes())
    return h.hexdigest()


def attach_certificate(folder: str | Path, certificate: dict) -> Path:
    """Write ``certificate`` (a dict with ``kind`` and ``level``) with the model's fingerprint
    to :func:`certificate_path` ``(folder)``; returns that path. A certificate without a
    level (a statistical one that found none) raises ``ValueError``."""
    if certificate.get("level") is None:
        raise ValueError(f"the {certificate.get('kind', '')} certificate has no level to attach "
                         f"to {folder}")
    out = {**certificate, "model_sha256": model_fingerprint(folder)}
    path = certificate_path(folder)
    path.write_text(json.dumps(out, indent=2, default=_plain) + "\n")
    return path


def load_certificate(folder: str | Path) -> Optional[dict]:
    """The certificate attached to the model in ``folder`` (:func:`attach_certificate`), with
    ``path`` added, or ``None`` when there is none; one whose fingerprint does not match the
    folder's files (the model was retrained or edited since) is ignored with a warning."""
    path = certificate_path(folder)
    if not path.is_file():
        return None
    cert = json.loads(path.read_text())
    if cert.get("model_sha256") != model_fingerprint(folder):
        warnings.warn(f"{path} certifies other weights than those in {folder} (model_sha256 "
                      "differs): ignored; rerun the certificate", stacklevel=3)
        return None
    return {**cert, "path": str(path)}


def check_dtype(dtype: Any) -> str:
    """``dtype`` if it is one of :data:`~zubov_exp.models.config.DTYPES`, else ``ValueError``."""
    if not isinstance(dtype, str) or dtype not in DTYPES:
        raise ValueError(f"dtype must be one of {list(DTYPES)}, got {dtype!r}")
    return dtype


def check_batch_size(batch_size: Any, what: str = "batch_size") -> int:
    if isinstance(batch_size, bool) or not isinstance(batch_size, (int, np.integer)) \
            or batch_size < 1:
        raise ValueError(f"{what} must be an integer >= 1, got {batch_size!r}")
    return int(batch_size)


def weights_dtype(net: ZubovNet) -> str:
    """``"float64"`` or ``"float32"``: the dtype of the net's layers."""
    return str(net.out.weight.dtype).removeprefix("torch.")


def cast_net(net: ZubovNet, dtype: str) -> ZubovNet:
    """A copy of ``net`` with its layers' weights in ``dtype``; the normalisation buffers
    (``center``, ``halfwidth``) stay float64, so the feature map is computed as before."""
    net = copy.deepcopy(net)
    net.cfg = replace(net.cfg, dtype=dtype)
    for layer in (*net.hidden, net.out):
        layer.to(_TORCH_DTYPES[dtype])
    return net.eval()


def _blocks(n: int, block: int) -> list[tuple[int, int]]:
    """``[start, stop)`` row ranges covering ``n`` rows: one block if ``n <= block``, else
    ``ceil(n / block)`` blocks of nearly equal size (none under ``block // 2`` rows, so never
    the 1-3 rows for which MKL's GEMM takes another path and other bits)."""
    k = -(-n // block)
    edges = [n * i // k for i in range(k + 1)]
    return list(zip(edges[:-1], edges[1:]))


def feature_sharing(nets: Sequence[ZubovNet]) -> list[Optional[int]]:
    """For each net of ``nets``, the index of an earlier one whose feature map it shares
    (:meth:`ZubovNet.same_features`), or ``None``."""
    return [next((j for j in range(i) if nets[j].same_features(net)), None)
            for i, net in enumerate(nets)]


def evaluate_nets(nets: Sequence[ZubovNet], arr: np.ndarray, batch_size: int = DEFAULT_BATCH,
                  block: Optional[int] = None,
                  share: Optional[Sequence[Optional[int]]] = None) -> list[np.ndarray]:
    """Every net of ``nets`` on the checked float64 ``(N, dim)`` states ``arr``, in one pass.

    One numpy -> torch conversion for the call and one loop over batches of ``batch_size``
    rows. Within a batch the layers run on blocks of about ``block`` rows (see
    :func:`_blocks`; ``None``: :data:`DEFAULT_BLOCK` when torch runs one thread, the whole
    batch with more), each block through every net (a
    feature map shared with an earlier net of the list is computed once,
    :meth:`ZubovNet.same_features`); the output squash (``sigmoid``) runs on the whole batch,
    as ``net(batch)`` does. In float64 the values are those of ``net(batch)`` per batch, bit
    for bit (tests/test_inference.py: the feature map, GEMM and ``tanh`` give each row the
    same bits whatever the other rows of its block, while ``sigmoid`` computes the last
    ``len mod 16`` entries of a call with the scalar libm, so it must see the same batches).
    ``share``: :func:`feature_sharing` of ``nets``, when the caller has it already (a
    composite model computes it once). Returns one float64 ``(N,)`` array per net.
    """
    batch_size = check_batch_size(batch_size)
    if block is None:
        block = DEFAULT_BLOCK if torch.get_num_threads() == 1 else batch_size
    block = check_batch_size(block, "block")
    device = nets[0].center.device
    share = feature_sharing(nets) if share is None else share
    outs = [np.empty(arr.shape[0], dtype=np.float64) for _ in nets]
    for net in nets:
        if net.training:  # eval() walks every submodule: a third of a small call's time
            net.eval()
    if any(st < 0 for st in arr.strides):  # a reversed view: torch takes no negative strides
        arr = np.ascontiguousarray(arr)
    with torch.inference_mode():
        xt = torch.as_tensor(arr)  # shares the memory (no copy)
        for s in range(0, arr.shape[0], batch_size):
            xs = xt[s:s + batch_size]
            parts: list[list[torch.Tensor]] = [[] for _ in nets]  # per net, its blocks' logits
            for a, b in _blocks(xs.shape[0], block):
                xb = xs[a:b].to(device)  # a no-op on the CPU
                feats: list[torch.Tensor] = []
                for net, j, part in zip(nets, share, parts):
                    z = net.features(xb) if j is None else feats[j]
                    feats.append(z)
                    part.append(net.logits(z))
            raw = [p[0] if len(p) == 1 else torch.cat(p) for p in parts]
            for net, r, out in zip(nets, raw, outs):
                out[s:s + batch_size] = net.squash(r).cpu().numpy()
    return outs


class ZubovModel:
    """A trained network ``V_NN`` plus what it was trained for.

    Parameters
    ----------
    net : ZubovNet
        The network.
    region_low, region_high : (dim,) array_like
        Region box of the training data.
    state_names : sequence of str, optional
        Names of the state components (default ``x1, x2, ...``).
    trainer : TrainerConfig or dict, optional
        How it was trained (metadata only).
    system : str, optional
        Name of the system.
    alpha, M : float, optional
        Algorithm 1's constants behind the labels ``V = tanh(alpha I)``.
    extra : dict, optional
        Further plain-type metadata (e.g. final metrics), saved with the model.
    """

    def __init__(self, net: ZubovNet, region_low, region_high, *,
                 state_names: Optional[Sequence[str]] = None,
                 trainer: TrainerConfig | dict | None = None, system: Optional[str] = None,
                 alpha: Optional[float] = None, M: Optional[float] = None,
                 extra: Optional[dict] = None):
        self.net = net.eval()
        self.dim = net.dim
        self.region_low = np.asarray(region_low, dtype=np.float64).reshape(-1)
        self.region_high = np.asarray(region_high, dtype=np.float64).reshape(-1)
        names = list(state_names) if state_names is not None else [
            f"x{i + 1}" for i in range(self.dim)]
        if len(names) != self.dim:
            raise ValueError(
                f"state_names has {len(names)} entries but the model has dim {self.dim}")
        self.state_names = names
        self.trainer = trainer.to_dict() if isinstance(trainer, TrainerConfig) else trainer
        self.system = system
        self.alpha = None if alpha is None else float(alpha)
        self.M = None if M is None else float(M)
        self.extra = dict(extra or {})
        #: the attached certificate (:func:`load_certificate`), or ``None``
        self.certificate: Optional[dict] = None

    @property
    def network(self) -> NetworkConfig:
        return self.net.cfg

    @property
    def dtype(self) -> str:
        """The weights' dtype, ``"float64"`` (as trained, the default) or ``"float32"``."""
        return weights_dtype(self.net)

    def astype(self, dtype: str) -> "ZubovModel":
        """A copy of this model with its weights cast to ``dtype`` (``"float64"`` or
        ``"float32"``); the feature map and normalisation stay float64 and ``model(x)`` still
        returns float64. float32 takes less time per state; its error against the float64
        model is measured in benchmarks/README.md (NE39 validation set: max ``|dV|`` 4.7e-7,
        no verdict changed) and bounded in tests/test_inference.py.
        A bad ``dtype`` raises ``ValueError`` naming it and the choices."""
        net = cast_net(self.net, check_dtype(dtype))
        out = ZubovModel(net, self.region_low, self.region_high, state_names=self.state_names,
                         trainer=copy.deepcopy(self.trainer), system=self.system,
                         alpha=self.alpha, M=self.M, extra=copy.deepcopy(self.extra))
        out.certificate = copy.deepcopy(self.certificate)  # proven for the saved weights
        return out

    @property
    def n_parameters(self) -> int:
        return count_parameters(self.net)

    def check_states(self, x: Any) -> np.ndarray:
        """``x`` as a float64 ``(N, dim)`` array; ``(dim,)`` becomes ``(1, dim)``.

        Raises ``ValueError`` naming the bad shape or the first non-finite entry.
        """
        from zubov_exp.checks import state_batch

        return state_batch(x, self.dim, self.state_names, "x", f"this model (system {self.system!r})")

    def __call__(self, x: Any, batch_size: int = DEFAULT_BATCH) -> np.ndarray:
        """``V_NN(x)``: ``(N, dim)`` or ``(dim,)`` -> float64 ``(N,)`` (``(1,)`` for one state).

        The raw network output (not clipped to [0, 1] unless ``network.output`` says so), in
        batches of ``batch_size`` states (:func:`evaluate_nets`); the weights' dtype is
        :attr:`dtype` (see :meth:`astype`).
        """
        return evaluate_nets([self.net], self.check_states(x), batch_size)[0]

    @property
    def nets(self) -> list[ZubovNet]:
        return [self.net]

    def in_region(self, x: Any) -> np.ndarray:
        """``True`` for each state of ``x`` (``(N, dim)`` or ``(dim,)``) inside the box the
        model was trained on, ``[region_low, region_high]``, taken in the network's own
        coordinates (:func:`region_coordinates`: angles relative to the reference angle for
        the angle inputs), closed: a state on a face or corner (within :data:`REGION_RTOL` of
        the side) is inside."""
        return nets_region_mask(self.nets, self.check_states(x), self.region_low,
                                self.region_high, self.state_names)

    def verdict_level(self, level: Optional[float] = None) -> tuple[float, str]:
        """``(level, why)`` that :meth:`predict_doa` uses: ``level`` if given (``"given"``),
        else the attached certificate's (``"certified"``), else :data:`DEFAULT_LEVEL`
        (``"default"``)."""
        return certified_level(self.certificate, level)

    def predict_doa(self, x: Any, level: Optional[float] = None,
                    outside: str = "unstable") -> np.ndarray:
        """``True`` where ``x`` is predicted inside the DOA: ``V_NN(x) < level`` and ``x``
        in the model's region (:meth:`in_region`).

        The exact criterion is ``V(x) < 1``, but a network cannot separate ``V = 1 - 1e-9``
        from ``V = 1``. ``level=None`` takes the level of the model's certificate where one
        is attached (a formal one proves ``{V_NN <= c}`` inside the DOA; a statistical one
        bounds its unstable fraction), else :data:`DEFAULT_LEVEL` ``= 0.99``, the paper's
        outermost level curve: ``{V < 0.99}`` is an inner (conservative) estimate of the DOA,
        and a point with true ``V = 1`` is called stable only if the network errs by more
        than 0.01 there, about 5 times the paper's validation RMSE (2e-3). A given level
        wins; raise it towards 1 to recover more of the DOA at the price of more false
        "stable" verdicts.

        ``outside``: what a state outside the region gets, where the network only
        extrapolates: ``"unstable"`` (default, the safe answer), ``"raise"`` (``ValueError``
        naming how many rows and the first one), ``"extrapolate"`` (``V_NN < level`` as
        inside). Another policy (NaN, a fallback model) is
        ``np.where(model.in_region(x), ..., ...)`` over ``model(x)``.
        """
        return region_verdict(self, x, level, outside)

    def metadata(self) -> dict:
        """Everything :func:`load_model` needs besides the weights (plain JSON types)."""
        return {
            "format_version": FORMAT_VERSION,
            "dim": self.dim,
            "state_names": self.state_names,
            "network": self.network.to_dict(),
            "region_low": self.region_low.tolist(),
            "region_high": self.region_high.tolist(),
            "system": self.system,
            "alpha": self.alpha,
            "M": self.M,
            "trainer": self.trainer,
            "n_parameters": self.n_parameters,
            "extra": self.extra,
        }

    def __repr__(self) -> str:
        c = self.network
        return (f"ZubovModel(system={self.system!r}, dim={self.dim}, {c.depth}x{c.width} "
                f"{c.activation}, {self.n_parameters} parameters)")


def save_model(model: ZubovModel, folder: str | Path) -> Path:
    """Write ``model.pt`` and ``model.json`` into ``folder`` (created); return the folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in model.net.state_dict().items()}
    torch.save(state, folder / WEIGHTS_FILE)
    meta = model.metadata()
    (folder / META_FILE).write_text(json.dumps(meta, indent=2, default=_plain) + "\n")
    return folder


def _plain(obj: Any):
    if isinstance(obj, (np.integer, np.floating)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"model metadata must be plain JSON types; got {type(obj).__name__}: {obj!r}")


def load_zubov_model(folder: str | Path, device: str = "cpu",
                     dtype: Optional[str] = None) -> ZubovModel:
    """Rebuild a :class:`ZubovModel` saved by :func:`save_model` from ``folder`` alone.

    ``dtype`` (``"float64"`` or ``"float32"``) casts the weights after loading, as
    :meth:`ZubovModel.astype`; ``None`` keeps the saved ones (``network.dtype``). A matching
    certificate beside the folder (:func:`load_certificate`) becomes ``model.certificate``.
    :func:`zubov_exp.models.load_model` reads this kind and the classifier + regressor pair
    (:mod:`zubov_exp.models.composite`).
    """
    if dtype is not None:
        check_dtype(dtype)
    folder = Path(folder)
    missing = [n for n in (WEIGHTS_FILE, META_FILE) if not (folder / n).is_file()]
    if missing:
        raise FileNotFoundError(
            f"{folder} is not a saved ZubovModel: missing {missing} (expected {WEIGHTS_FILE} "
            f"and {META_FILE}, written by save_model)"
        )
    meta = json.loads((folder / META_FILE).read_text())
    version = meta.get("format_version")
    if version != FORMAT_VERSION:
        raise ValueError(
            f"{folder / META_FILE}: format_version {version!r}, expected {FORMAT_VERSION}")
    known = {f.name for f in fields(NetworkConfig)}
    unknown = sorted(set(meta["network"]) - known)
    if unknown:
        raise ValueError(
            f"{folder / META_FILE}: unknown network keys {unknown}; known: {sorted(known)}")
    cfg = NetworkConfig(**meta["network"])
    net = ZubovNet(int(meta["dim"]), cfg, meta["region_low"], meta["region_high"])
    state = torch.load(folder / WEIGHTS_FILE, map_location=device, weights_only=True)
    net.load_state_dict(state)
    net.to(device)
    model = ZubovModel(net, meta["region_low"], meta["region_high"],
                       state_names=meta.get("state_names"), trainer=meta.get("trainer"),
                       system=meta.get("system"), alpha=meta.get("alpha"), M=meta.get("M"),
                       extra=meta.get("extra"))
    model.certificate = load_certificate(folder)
    return model if dtype is None or dtype == model.dtype else model.astype(dtype)
