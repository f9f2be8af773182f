"""Restore a candidate checkpoint that the package does not ship, from the project's git history.

The package ships the two checkpoints its current tables use (``policy=nomad_sim`` = v10 and
``policy=nomad_sim_v1``). The candidates of the training history (v2, v4, v5, v6, v8; see
docs/policy.md) were committed under ``odg/assets/`` until the commit named below; this command
writes one (weights + sidecar) to ``checkpoints/`` (or ``$ODG_CHECKPOINTS``), where
``conf/policy/nomad_sim_vN.yaml`` looks for it, and checks its sha256 against the digest the
records of its tables were made with. Each can also be retrained from its recipe (conf/train.yaml
lists every candidate's line), which takes hours on 2 cores and is not bit-identical.

    python runners/fetch_checkpoint.py nomad_sim_v5        # one
    python runners/fetch_checkpoint.py --all               # every candidate
"""

from __future__ import annotations

import argparse
import hashlib
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from odg.config import checkpoint_dir  # noqa: E402

#: the last commit whose odg/assets/ held the candidates, and each one's sha256
COMMIT = "0d6327307d25a99ee081c0611124e6edcec8bb4c"
CANDIDATES = {
    "nomad_sim_v2": "17a95456e171d5af89b175c383396a23bb607bcb57e5f3a966b2bbb30a61880d",
    "nomad_sim_v4": "bbcef61204cefdf69e6eb3326198ad9bdb7c5a74be00fd5aa8846641009885c3",
    "nomad_sim_v5": "42a632fc5f998a90bed3a963d376c5555d7c5ea42eaa212641874b5c328aa92f",
    "nomad_sim_v6": "e38bd8725914d9dc6e3eb4b7e2bb97eb4b5c5e3df106d58866957100a8e74ab1",
    "nomad_sim_v8": "548f7a2a22ae0ac13557de1c78d5d68bd74098603eed64837bacea82dc9d2791",
}


def _show(rev_path: str) -> bytes:
    out = subprocess.run(["git", "-C", str(ROOT), "show", rev_path], capture_output=True)
    if out.returncode != 0:
        raise SystemExit(f"fetch_checkpoint: git cannot read {rev_path} (a clone without history? "
                         f"`git fetch --unshallow`, or retrain from conf/train.yaml): {out.stderr.decode().strip()}")
    return out.stdout


def fetch(name: str, dest_dir: Path) -> Path:
    if name not in CANDIDATES:
        raise SystemExit(f"fetch_checkpoint: unknown candidate {name!r}; known: {', '.join(CANDIDATES)}")
    dest_dir.mkdir(parents=True, exist_ok=True)
    dest = dest_dir / f"{name}.pth"
    weights = _show(f"{COMMIT}:odg/assets/{name}.pth")
    digest = hashlib.sha256(weights).hexdigest()
    if digest != CANDIDATES[name]:
        raise SystemExit(f"fetch_checkpoint: {name} from {COMMIT} has sha256 {digest}, expected {CANDIDATES[name]}")
    dest.write_bytes(weights)
    (dest_dir / f"{name}.pth.json").write_bytes(_show(f"{COMMIT}:odg/assets/{name}.pth.json"))
    return dest


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="candidate names (nomad_sim_v2 ...)")
    ap.add_argument("--all", action="store_true", help="every candidate")
    ap.add_argument("--dir", type=Path, default=None, help="destination (default: checkpoints/ or $ODG_CHECKPOINTS)")
    a = ap.parse_args(argv)
    names = list(CANDIDATES) if a.all else a.names
    if not names:
        ap.error("name a candidate or pass --all")
    for n in names:
        print(f"[fetch] {n} -> {fetch(n, a.dir or checkpoint_dir())} (sha256 ok)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
