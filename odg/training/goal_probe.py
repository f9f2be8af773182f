"""Does the goal image steer the samples? An open-loop probe on held-out expert data.

At a view with several alternative routes (v5 data: each with its goal view, its label), condition
the policy on each alternative's goal view in turn and on a masked goal, and ask of the mean of
its sample endpoints (the last sampled waypoint p_T, metres) which alternative's label endpoint it
lies nearest. A policy that reads its goal picks the conditioned alternative far above chance
(1 / number of alternatives); a masked goal picks it at chance by construction. This isolates the
goal encoder from closed-loop noise, which the 10 goal trials of ``runners/eval_policy.py`` carry
(the torch thread count alone moves their pass count by 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from odg.training.dataset import TrajectoryDataset, normalize_images
from odg.policy.sampler import DiffusionSampler, encode


# "ahead": the label endpoint lies within the onboard camera's half field of view of the heading
# (odg.sim.world.OnboardCameraSpec.hfov_deg = 70; not imported here: that module loads pybullet)
AHEAD_DEG = 35.0


@dataclass(frozen=True)
class ProbeRecord:
    """One (view, conditioned alternative) pair."""

    row: int                 # dataset step index t
    alt: int                 # the alternative whose goal view conditioned the policy
    n_alternatives: int      # valid alternatives at this view (chance = 1 / n)
    bearing_deg: float       # bearing of this alternative's label endpoint from the robot's heading
    hit_goal: bool           # the goal-conditioned endpoint mean lies nearest this alternative's label
    hit_masked: bool         # the masked endpoint mean lies nearest it
    dist_goal_m: float       # distance of the goal-conditioned endpoint mean to its label endpoint
    dist_masked_m: float     # the same for the masked endpoint mean


def probe_view(model: torch.nn.Module, sampler: DiffusionSampler, ds: TrajectoryDataset, k: int,
               generator: torch.Generator, num_samples: int = 8) -> list[ProbeRecord]:
    """Records for every valid alternative (a goal view and a finite label) at the dataset's
    ``k``-th sample; empty where fewer than two are valid (nothing to tell apart)."""
    sp = ds.spec
    t = int(ds.index[k])
    gi = ds.alt_goal_idx[t]
    ends = ds.alt_labels[t, :, sp.horizon - 1, :].astype(np.float64)  # (K, 2) metres, robot frame
    ok = np.flatnonzero((gi >= 0) & np.isfinite(ds.alt_labels[t, :, : sp.horizon, 0]).all(-1))
    if len(ok) < 2:
        return []
    obs = normalize_images(torch.from_numpy(np.ascontiguousarray(ds.context(np.array([k])))))

    goals = normalize_images(torch.from_numpy(np.ascontiguousarray(ds.alt_goal_frames[gi[ok]])))
    with torch.no_grad():  # one batch: each alternative's goal view, then the masked goal
        cond = torch.cat([encode(model, obs.expand(len(ok), -1, -1, -1), goals), encode(model, obs, None)])
    res = sampler.sample(model, cond, num_samples=num_samples, generator=generator)
    pos = res.positions.reshape(len(ok) + 1, num_samples, -1, 2)[:, :, -1] * sp.metres_per_unit
    mean_end = pos.mean(1).numpy().astype(np.float64)  # (n + 1, 2): per conditioned alternative, masked last
    d_mask = np.linalg.norm(ends[ok] - mean_end[-1], axis=1)
    out = []
    for j, a in enumerate(ok):
        d_goal = np.linalg.norm(ends[ok] - mean_end[j], axis=1)
        bearing = float(np.degrees(np.arctan2(ends[a, 1], ends[a, 0])))
        out.append(ProbeRecord(t, int(a), len(ok), bearing, bool(np.argmin(d_goal) == j), bool(np.argmin(d_mask) == j),
                               float(d_goal[j]), float(d_mask[j])))
    return out


def summarize_probe(records: list[ProbeRecord], ahead_deg: float = AHEAD_DEG) -> dict:
    """Hit rates against chance, and the paired comparison with the masked goal. The masked
    endpoint is nearest exactly one alternative per view, so its hit rate over all pairs equals
    chance by construction; the sign test pairs each view's two scores instead. An exact
    two-sided sign test on the views (the unit: one view; its alternatives are not independent),
    each view scored by its goal-conditioned minus masked hit count."""
    from scipy.stats import binomtest

    if not records:
        return {"pairs": 0}
    by_view: dict[int, list[ProbeRecord]] = {}
    for r in records:
        by_view.setdefault(r.row, []).append(r)
    diff = np.array([sum(r.hit_goal for r in v) - sum(r.hit_masked for r in v) for v in by_view.values()])
    better, worse = int((diff > 0).sum()), int((diff < 0).sum())
    ahead = [r for r in records if abs(r.bearing_deg) <= ahead_deg]
    return {
        "views": len(by_view),
        "pairs": len(records),
        "hit_rate_goal": float(np.mean([r.hit_goal for r in records])),
        "hit_rate_masked": float(np.mean([r.hit_masked for r in records])),
        "chance": float(np.mean([1.0 / r.n_alternatives for r in records])),
        "mean_dist_goal_m": float(np.mean([r.dist_goal_m for r in records])),
        "mean_dist_masked_m": float(np.mean([r.dist_masked_m for r in records])),
        "views_better": better,
        "views_worse": worse,
        "sign_test_p": float(binomtest(better, better + worse).pvalue) if better + worse else float("nan"),
        # the alternatives whose 8-step endpoint lies ahead, where the goal view shows what the camera sees
        "pairs_ahead": len(ahead),
        "hit_rate_goal_ahead": float(np.mean([r.hit_goal for r in ahead])) if ahead else float("nan"),
        "hit_rate_masked_ahead": float(np.mean([r.hit_masked for r in ahead])) if ahead else float("nan"),
        "chance_ahead": float(np.mean([1.0 / r.n_alternatives for r in ahead])) if ahead else float("nan"),
    }
