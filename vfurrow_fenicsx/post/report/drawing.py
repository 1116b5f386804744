"""Report drawing helpers: what several report figures share beyond the drawn section.

Owns the report's resolution and panel limit, alpha as text, clipping an axis above the bulk of
its values and an observable at a tau. How a section is drawn (regions, yolk, panel grids, the
legend) is ``post.section_drawing``'s.
"""

from __future__ import annotations

import math

import numpy as np

DPI = 150
MAX_PANELS = 30


# --------------------------------------------------------------------------- figures
def alpha_text(a: float) -> str:
    """alpha as a tick or title text ("inf" for alpha = inf)."""
    return "inf" if a == math.inf else f"{a:g}"


def clip_outliers(ax, points: list[tuple[float, float, str]]) -> None:
    """Cut the y axis above the bulk of the values; write the ones beyond at the top edge."""
    v = np.array([p[1] for p in points if math.isfinite(p[1])])
    if len(v) < 4:
        return
    bulk = float(np.percentile(v, 75))
    if bulk <= 0 or v.max() <= 3 * bulk:
        return
    cap = 2.2 * bulk
    ax.set_ylim(min(0.0, float(v.min())), cap)
    for x, y, colour in points:
        if math.isfinite(y) and y > cap:
            ax.annotate(f"{y:.3g} (off the axis)", (x, cap), xytext=(10, -20), textcoords="offset points", ha="left",
                        va="center", bbox={"boxstyle": "round", "fc": "white", "ec": colour, "lw": 0.6},
                        color=colour, fontsize="small", arrowprops={"arrowstyle": "-|>", "color": colour},
                        annotation_clip=False)


def value_at(obs: dict[str, np.ndarray], name: str, tau: float) -> float:
    """The observable ``name`` at the converged step nearest ``tau``."""
    k = int(np.argmin(np.abs(obs["tau"] - tau)))
    return float(obs[name][k])


