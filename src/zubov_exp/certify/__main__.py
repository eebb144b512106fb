"""``python -m zubov_exp.certify --model models/vdp --system vdp --kind formal --out c.json``.

Writes the certificate JSON (and ``--figure``) only after the whole run succeeded; bad input
or a failed proof prints one line and exits with status 2, writing nothing. In the small
profile (``make run``) a failed proof says so and exits 0: its models are toy-sized.

The system is the one the model was trained on: ``--system NAME`` with the parameters recorded
in the model's ``config.yaml`` (NE39's ``D``, ``equilibrium``, ``stability``), so that
``--model models/ne39_noslip --system ne39`` labels the samples in the no-slip notion;
``--system-param KEY=VALUE`` (repeatable) overrides one of them.

``--attach`` also writes the certificate beside the model folder, as
``<MODEL>.certificate.json`` (``models/vdp`` -> ``models/vdp.certificate.json``; beside, not
inside, because the folder is another DVC stage's output), with a fingerprint of the model's
files (``model_sha256``, also in ``--out``): ``load_model(MODEL)`` then carries it, and
``predict_doa`` and the predict CLI use its level by default (a formal certificate's is proven
inside the DOA; a statistical one's bounds the unstable fraction below it). A later attach
replaces it; a retrained model no longer matches the fingerprint and ignores it.

With ``ZUBOV_EXP_PROFILE=small`` the command runs its small form (:func:`small_profile`).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def system_params(model_dir, name: str, overrides: list[str]) -> dict:
    """The parameters of system ``name`` that the model in ``model_dir`` was trained with (its
    ``config.yaml``, if that names the same system class), updated by ``KEY=VALUE`` strings
    (values parsed as YAML)."""
    import yaml
    from omegaconf import OmegaConf

    from zubov_exp.systems.registry import system_config

    target = system_config(name)["_target_"]  # also: a clear error for an unknown system
    path = Path(model_dir) / "config.yaml"
    params = {}
    if path.is_file():
        trained = OmegaConf.to_container(OmegaConf.load(path)).get("system") or {}
        if trained.pop("_target_", None) == target:
            params = trained
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--system-param {item!r}: expected KEY=VALUE")
        params[key] = yaml.safe_load(value)
    return params


def small_profile(args: argparse.Namespace) -> None:
    """The small profile (``ZUBOV_EXP_PROFILE=small``, :mod:`zubov_exp.profile`) on the parsed
    arguments: at most ``CERTIFY_N`` samples, boxes no smaller than ``CERTIFY_MIN_WIDTH`` (half
    of it with ``--enclosure affine``: two_machine's proof stops below its inner level c0 at
    0.02, reaches level 0.18 at 0.01 in ~40 s), the ``--out`` / ``--figure`` paths of
    ``paper_figures/`` moved to ``outputs/small/`` and no ``--attach`` (it would write beside
    the shipped model)."""
    from zubov_exp import profile

    if not profile.is_small():
        return
    args.n = profile.cap(args.n, profile.CERTIFY_N)
    floor = profile.CERTIFY_MIN_WIDTH
    if getattr(args, "enclosure", "interval") == "affine":
        floor = 0.5 * floor
    args.min_width = max(args.min_width or 0.0, floor)
    args.out = str(profile.output_path(args.out))
    args.figure = None if args.figure is None else str(profile.output_path(args.figure))
    if args.attach:
        print(f"certify: --attach left out in the small profile (it writes beside {args.model})",
              file=sys.stderr)
        args.attach = False


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m zubov_exp.certify", description=__doc__)
    p.add_argument("--model", required=True, help="model folder (load_model)")
    p.add_argument("--system", required=True, help="system name (load_system)")
    p.add_argument("--system-param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a system parameter the model was trained with (repeatable)")
    p.add_argument("--kind", choices=["formal", "statistical"], required=True)
    p.add_argument("--out", required=True, help="certificate JSON")
    p.add_argument("--figure", default=None, help="figure (png)")
    p.add_argument("--attach", action="store_true",
                   help="also write the certificate to MODEL.certificate.json, beside the model "
                        "folder: load_model(MODEL).predict_doa then uses its level by default")
    p.add_argument("--n", type=int, default=20000, help="statistical: fresh samples")
    p.add_argument("--epsilon", type=float, default=0.01, help="statistical: bound")
    p.add_argument("--seed", type=int, default=20_261_216, help="statistical: sample seed")
    p.add_argument("--level", type=float, default=None, help="formal: level to prove")
    p.add_argument("--min-width", type=float, default=None,
                   help="formal: smallest box side (default 2e-3, a composite 5e-4)")
    p.add_argument("--c0-fraction", type=float, default=0.7,
                   help="formal: inner level c0 as this fraction of min V_NN on the quadratic "
                        "region's boundary, in (0, 1)")
    p.add_argument("--max-seconds", type=float, default=900.0, help="formal: time budget")
    p.add_argument("--max-boxes", type=int, default=3_000_000,
                   help="formal: budget of boxes evaluated by the branch and bound")
    p.add_argument("--enclosure", choices=["interval", "affine"], default="interval",
                   help="formal, single network: the interval enclosure (re-checked in Arb), or "
                        "the affine-form one (tighter, grad V_NN . f too; float64 outward-rounded "
                        "bounds only, as a composite's regressor)")
    p.add_argument("--domain", type=float, nargs=4, default=None,
                   metavar=("LOW1", "LOW2", "HIGH1", "HIGH2"),
                   help="formal, composite: the box D of the regressor's proof (default: chosen "
                        "from the classifier on a grid)")
    p.add_argument("--no-recheck", action="store_true",
                   help="formal: skip the Arb re-check of the closing boxes (float64 outward-"
                        "rounded bounds only)")
    args = p.parse_args(argv)
    small_profile(args)

    import zubov_exp as zx
    from zubov_exp import profile
    from zubov_exp.certify import CertificationError, certify_formal, certify_statistical
    from zubov_exp.models.io import attach_certificate, model_fingerprint

    try:
        model = zx.load_model(args.model)
        fingerprint = model_fingerprint(args.model)
        params = system_params(args.model, args.system, args.system_param)
        system = zx.load_system(args.system, **params)
        if args.kind == "formal":
            dom = None if args.domain is None else (args.domain[:2], args.domain[2:])
            extra = {} if dom is None else {"domain": dom}
            if args.enclosure != "interval":
                extra["enclosure"] = args.enclosure
            cert = certify_formal(model, system, level=args.level, min_width=args.min_width,
                                  max_seconds=args.max_seconds, max_boxes=args.max_boxes,
                                  recheck=not args.no_recheck,
                                  c0_fraction=args.c0_fraction, **extra)
        else:
            cert = certify_statistical(model, system, args.n, epsilon=args.epsilon,
                                       seed=args.seed)
    except (ValueError, FileNotFoundError, CertificationError) as err:
        print(f"certify: {err}", file=sys.stderr)
        if isinstance(err, CertificationError) and profile.is_small():
            # make run's toy-sized models (4 epochs) need not admit a proof; bad input still fails
            print("certify: small profile: no certificate for this toy-sized model, nothing "
                  "written; the full stage exits 2 here", file=sys.stderr)
            return 0
        return 2
    out = {"model": str(args.model), "system": args.system, "system_params": params,
           **cert.to_dict(), "model_sha256": fingerprint}
    if args.attach and out.get("level") is None:
        print(f"certify: --attach: the {args.kind} certificate found no level to attach",
              file=sys.stderr)
        return 2
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=2) + "\n")
    if args.attach:
        print(f"certify: attached to {args.model}: {attach_certificate(args.model, out)}",
              file=sys.stderr)
    if args.figure:
        from zubov_exp.certify.figure import plot_formal, plot_statistical

        if args.kind == "formal":
            plot_formal(model, system, cert, args.figure)
        else:
            plot_statistical(cert, args.figure)
    print(json.dumps({k: v for k, v in out.items() if not isinstance(v, dict)}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
