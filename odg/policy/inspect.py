"""Check that a NoMaD checkpoint loads strictly: ``python -m odg.policy.inspect nomad.pth``.

Architecture: the sidecar's (``<path>.json``) if present, else the full-size official one
(``--arch full`` forces the official one). Exit 0 and print the parameter count on success;
exit 1 with the missing / unexpected / mis-shaped keys on a mismatch, or a one-line error for a
missing or corrupt file.
"""

from __future__ import annotations

import argparse
import sys

from odg.errors import CheckpointError
from odg.policy.checkpoint import diff_state_dict, load_into, load_state_dict_file, read_sidecar
from odg.policy.nomad import FULL_SIZE_ARCH, build_nomad


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m odg.policy.inspect", description=__doc__.splitlines()[0])
    p.add_argument("checkpoint")
    p.add_argument("--arch", choices=("auto", "full"), default="auto",
                   help="auto: sidecar architecture if present, else full-size (default)")
    p.add_argument("--max-keys", type=int, default=20, help="keys listed per category on mismatch")
    args = p.parse_args(argv)
    try:
        sd = load_state_dict_file(args.checkpoint)
        arch = dict(FULL_SIZE_ARCH)
        meta = read_sidecar(args.checkpoint) if args.arch == "auto" else None
        source = "full-size official"
        if meta and isinstance(meta.get("arch"), dict):
            arch.update(meta["arch"])
            source = "sidecar"
        model = build_nomad(**arch)
        missing, unexpected, shaped = diff_state_dict(model, sd)
        if missing or unexpected or shaped:
            n = args.max_keys
            print(f"{args.checkpoint}: does not match the {source} architecture")
            for title, items in (
                ("missing", missing),
                ("unexpected", unexpected),
                ("mis-shaped", [f"{k}: ckpt {a} vs model {b}" for k, a, b in shaped]),
            ):
                print(f"{len(items)} {title} keys")
                for k in items[:n]:
                    print(f"  {k}")
                if len(items) > n:
                    print(f"  ... {len(items) - n} more")
            return 1
        load_into(model, sd, source=args.checkpoint)
    except CheckpointError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    n_params = sum(p.numel() for p in model.parameters())
    print(f"{args.checkpoint}: OK ({source} architecture), {len(sd)} keys, {n_params:,} parameters")
    return 0


if __name__ == "__main__":
    sys.exit(main())
