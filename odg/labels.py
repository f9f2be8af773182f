"""How methods and environments are named and ordered on a page: the paper's row order and row
names, shared by the tables (:mod:`odg.analysis`) and the figures and videos (:mod:`odg.render`).
Imports nothing of the package."""

from __future__ import annotations

#: Method keys in the paper's row order (Tables 1 and 2).
METHOD_ORDER: tuple[str, ...] = ("nomad", "navidiffusor", "mppi", "odg_noca", "odg_full", "odg_full_guidance_only",
                                 "odg_replan", "odg_plus", "odg_plus_geo")
#: Paper row names (LaTeX) of the known methods.
METHOD_LATEX: dict[str, str] = {
    "nomad": "NoMaD (exploration)",
    "navidiffusor": "NaviDiffusor (goal guid.)",
    "mppi": "MPPI local planner (classical)",
    "odg_noca": r"ODG-NoMaD w/o coll.\ avoid.",
    "odg_full": "ODG-NoMaD (full)",
    "odg_full_guidance_only": r"ODG-NoMaD (full), $\hat{d}_{trav}$ to guidance only",
    "odg_replan": "ODG-NoMaD + replanning",
    "odg_plus": "ODG-NoMaD plus (memory, graded rule, replanning)",
    "odg_plus_geo": "ODG-NoMaD plus, geodesic selector",
}
#: Plain-text row names (Markdown, plots).
METHOD_TEXT: dict[str, str] = {k: v.replace(r"\ ", " ").replace(r"$\hat{d}_{trav}$", "d̂_trav")
                               for k, v in METHOD_LATEX.items()}
#: Env keys in paper order (Table 1, Table 2).
ENV_ORDER: tuple[str, ...] = ("noobs", "randobs")


def ordered_methods(methods) -> list[str]:
    """Known methods in paper order (only those present), then unknown ones alphabetically."""
    present = set(methods)
    return [m for m in METHOD_ORDER if m in present] + sorted(present - set(METHOD_ORDER))


def ordered_envs(envs) -> list[str]:
    """``noobs``, ``randobs`` first (if present), then other envs alphabetically."""
    present = set(envs)
    return [e for e in ENV_ORDER if e in present] + sorted(present - set(ENV_ORDER))
