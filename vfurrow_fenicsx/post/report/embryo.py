"""Report figure 5: the embryo's apical surface in 3D, drawn with matplotlib's mplot3d.

Owns the ventral view and the cut-away at the observed section at tau = 0, about 1.2 and
the last written time, coloured by region, a half or quarter body mirrored to the whole
embryo (painter's algorithm over the apical quads; no OpenGL).
"""

from __future__ import annotations

import logging

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ...model.sections import NOT_TRUNK, SectionError, material_section
from ...results import MissingData, Solution
from ..section_drawing import REGIONS, YOLK, cell_corners, cell_field, cut_cells, ordered_section, segment_regions
from .cases import Case
from .drawing import value_at

logger = logging.getLogger(__name__)



# --------------------------------------------------------------------------- 3D embryo
ZOOM = {"ventral": 2.2, "cut-away": 1.2}
VIEWS = {"ventral": (-76.0, -90.0), "cut-away": (-30.0, -35.0)}  # (elevation, azimuth) in plot coordinates


def _apical_quads(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """Apical faces: (quads, 4) node indices in polygon order and their cell."""
    corners = cell_corners(sol, 3)
    level = sol.structure[corners, 2]
    on = level == 0
    cells = np.flatnonzero(on.sum(axis=1) == 4)
    nodes = corners[cells][on[cells]].reshape(-1, 4)
    # the polygon order of the four corners: the one of the three cyclic orders with the shortest perimeter
    X = sol.X[nodes]
    orders = np.array([[0, 1, 2, 3], [0, 1, 3, 2], [0, 2, 1, 3]])
    perim = np.stack([np.linalg.norm(X[:, o] - X[:, np.roll(o, -1)], axis=2).sum(axis=1) for o in orders], axis=1)
    best = orders[np.argmin(perim, axis=1)]
    return np.take_along_axis(nodes, best, axis=1), cells


def _plot_coords(x: np.ndarray) -> np.ndarray:
    """Physical (x, y, z) -> plot (z, x, y): the AP axis horizontal, posterior pole left."""
    return x[..., [2, 0, 1]]


def _shade(colours: np.ndarray, normals: np.ndarray, light: np.ndarray) -> np.ndarray:
    lam = np.clip(np.abs(normals @ light), 0.0, 1.0)
    out = colours.copy()
    out[:, :3] *= (0.5 + 0.5 * lam)[:, None]
    return out


def _eye(elev: float, azim: float) -> np.ndarray:
    e, a = np.radians(elev), np.radians(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _embryo_faces(sol: Solution, scene: dict, i: int | None, view: str) -> list[Poly3DCollection]:
    """The polygons facing the eye at written time i (None: tau = 0), shaded, in plot coordinates:
    the apical surface with its mesh edges, then (cut-away) the cut face, drawn on top of it (it lies
    in the section plane, in front of all that is kept), unsmoothed so that its seams do not show."""
    geo = scene["geometry"]
    x = sol.X + (0.0 if i is None else sol.values("displacement", i))
    region = cell_field(sol, "region", 0 if i is None else i).astype(int)
    quads, cells = _apical_quads(sol)
    zs = float(scene["output"]["cross_section_z"]) - float(geo["length"]) / 2
    inner = x[cell_corners(sol, 3)[cells]].mean(axis=1)  # outward: away from the cell's centre
    pieces = []
    for flip in _copies(geo):
        keep = np.ones(len(quads), dtype=bool)
        if view == "cut-away":  # the part posterior of the section
            keep = (sol.X[quads, 2] * flip[2]).max(axis=1) <= zs + 1e-9
        polys = x[quads[keep]] * flip
        tags = region[cells[keep]]
        if flip[2] < 0:  # a quarter body's mirror image: its anterior cap is the posterior one
            tags = np.select([tags == 3, tags == 4], [4, 3], tags)
        pieces.append((polys, _outward(polys, inner[keep] * flip), _region_rgba(tags), "surface"))
    if view == "cut-away":
        try:
            pieces += _cut_face(sol, scene, x, region, zs)
        except (MissingData, SectionError) as why:
            logger.info("embryo_3d: no cut face: %s", why)
    eye = _eye(*VIEWS[view])
    layers: dict[str, tuple[list, list]] = {"surface": ([], []), "cut": ([], [])}
    for p, n, c, layer in pieces:
        n_plot = _plot_coords(n)
        facing = n_plot @ eye > -0.02
        layers[layer][0].extend(_plot_coords(q) for q in p[facing])
        layers[layer][1].append(_shade(c[facing], n_plot[facing], eye))
    out = []
    for layer, (polys, colours) in layers.items():
        if polys:
            face = np.vstack(colours)
            surface = layer == "surface"
            coll = Poly3DCollection(polys, facecolors=face, edgecolors=(0, 0, 0, 0.3) if surface else face,
                                    linewidths=0.4 if surface else 0.3, antialiased=surface, zorder=len(out) + 1)
            coll.set_rasterized(True)
            coll.set_clip_on(False)  # see figure_embryo
            out.append(coll)
    return out


def _copies(geo: dict) -> list[np.ndarray]:
    """The mirror images that make the whole embryo: x -> -x for a half body, and z -> -z for a quarter."""
    copies = [np.ones(3)]
    if geo["symmetry"] != "full":
        copies.append(np.array([-1.0, 1.0, 1.0]))
    if geo["symmetry"] == "quarter":
        copies += [c * [1.0, 1.0, -1.0] for c in copies]
    return copies


def _region_rgba(regions: np.ndarray) -> np.ndarray:
    from matplotlib.colors import to_rgba

    return np.array([to_rgba(REGIONS.get(int(r), ("", "#cccccc"))[1]) for r in regions]).reshape(-1, 4)


def _unit(n: np.ndarray) -> np.ndarray:
    return n / (np.linalg.norm(n, axis=-1, keepdims=True) + 1e-300)


def _outward(polys: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """Unit normals of quads, turned away from the points ``inner``."""
    n = np.cross(polys[:, 2] - polys[:, 0], polys[:, 3] - polys[:, 1])
    return _unit(n * np.sign(np.einsum("ij,ij->i", n, polys.mean(axis=1) - inner))[:, None])


def _cut_face(sol: Solution, scene: dict, x: np.ndarray, region: np.ndarray, zs: float) -> list[tuple]:
    """The cut-away's faces: the tissue at the section by region, the yolk, and the strip of apical
    surface between the section and the posterior node line of the cut cells."""
    from matplotlib.colors import to_rgba
    from matplotlib.path import Path as PolygonPath
    from matplotlib.tri import Triangulation

    geo, mesh = scene["geometry"], scene["mesh"]
    args = (float(geo["length"]) / 2, 3, int(mesh["degree"]))
    mirror = geo["symmetry"] != "full"
    a, aref, _ = ordered_section(material_section(sol.X, x, sol.structure, "apical", zs + args[0], *args), mirror)
    b, _, _ = ordered_section(material_section(sol.X, x, sol.structure, "basal", zs + args[0], *args), mirror)
    cells, angles = cut_cells(sol, scene)
    tissue = _region_rgba(segment_regions(aref, angles, region[cells], mirror))
    quads = np.stack([a, np.roll(a, -1, axis=0), np.roll(b, -1, axis=0), b], axis=1)
    towards = np.tile([0.0, 0.0, 1.0], (len(quads), 1))  # the cut face looks anterior (+z)
    faces = [(quads, towards, tissue, "cut")]
    tri = Triangulation(b[:, 0], b[:, 1])
    triangles = tri.triangles[PolygonPath(b[:, :2]).contains_points(b[tri.triangles, :2].mean(axis=1))]
    if len(triangles):
        faces.append((b[triangles], np.tile([0.0, 0.0, 1.0], (len(triangles), 1)),
                      np.tile(to_rgba(YOLK), (len(triangles), 1)), "cut"))
    # the apical node line nearest the section on the kept (posterior) side, in the picture's z
    apical = (sol.structure[:, 2] == 0) & (sol.structure[:, 1] != NOT_TRUNK)
    _, line_of = np.unique(sol.structure[apical, 1], return_inverse=True)
    z_lines = np.bincount(line_of, sol.X[apical, 2]) / np.bincount(line_of)
    if geo["symmetry"] == "quarter":
        z_lines = np.concatenate([z_lines, -z_lines])
    z_lo = float(z_lines[z_lines <= zs + 1e-9].max())
    line, _, _ = ordered_section(material_section(sol.X, x, sol.structure, "apical", z_lo + args[0], *args), mirror)
    strip = np.stack([a, np.roll(a, -1, axis=0), np.roll(line, -1, axis=0), line], axis=1)
    axis_point = strip.mean(axis=1) * [0.0, 0.0, 1.0]
    faces.append((strip, _outward(strip, axis_point), tissue, "surface"))
    return faces


def time_picks(times: list[float]) -> list[int | None]:
    """tau = 0 (None), the written time nearest 1.2 (or the middle one) and the last."""
    last = len(times) - 1
    mid = int(np.argmin(np.abs(np.array(times) - 1.2))) if times[-1] > 1.2 + 1e-9 else last // 2
    picks = [None] + sorted({mid, last})
    return picks if last > 0 else [None, last]


def figure_embryo(case: Case, title: str | None = None) -> tuple[Figure, str]:
    """Paper figure 5: ventral view and cut-away at tau = 0, about 1.2 and the last time; ``title``
    names the case (``CaseSet.case_title``: its swept values), else its id."""
    if case.dimension != 3:
        raise MissingData(f"case {case.id} is not 3D")
    sol, scene = case.solution(), case.scene
    if sol.structure is None:
        raise MissingData("no solution_structure.npy")
    times = sol.times()
    picks = time_picks(times)
    geo = scene["geometry"]
    zs = float(scene["output"]["cross_section_z"]) - float(geo["length"]) / 2
    x = sol.X + sol.values("displacement", len(times) - 1)
    pts = np.vstack([p * f for f in _copies(geo) for p in (sol.X, x)])
    z_ref = np.concatenate([sol.X[:, 2] * f[2] for f in _copies(geo) for _ in (0, 1)])
    limits = {"ventral": pts, "cut-away": pts[z_ref <= zs + 1e-9]}
    # one row per time, as the paper's pairs (a, b), (c, d), (e, f); mplot3d draws into a square box
    # of the row's height: the wide ventral view is zoomed out of it (unclipped) into its wide cell
    # the cells as wide as what mplot3d draws in them at this row height (wider left a gap between the columns)
    fig = Figure(figsize=(10.5, 3.1 * len(picks) + 1.0), layout="constrained")
    grid = fig.add_gridspec(len(picks), 2, width_ratios=[6.2, 3.6])
    for col, view in enumerate(VIEWS):
        lo, hi = _plot_coords(limits[view]).min(axis=0), _plot_coords(limits[view]).max(axis=0)
        for row, i in enumerate(picks):
            ax = fig.add_subplot(grid[row, col], projection="3d")
            ax.computed_zorder = False
            for coll in _embryo_faces(sol, scene, i, view):
                ax.add_collection3d(coll)
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_zlim(lo[2], hi[2])
            ax.set_box_aspect(hi - lo, zoom=ZOOM[view])
            ax.view_init(*VIEWS[view])
            ax.set_axis_off()
            tau = 0.0 if i is None else times[i]
            w = 0.0 if i is None or case.obs is None or "omega_ac" not in case.obs else value_at(case.obs, "omega_ac", tau)
            where = "ventral view, posterior pole left" if view == "ventral" else (
                f"cut at {float(scene['output']['cross_section_z']):g} um from the posterior pole, from anterior")
            ax.set_title(f"{where}\ntau = {tau:.3g}, omega_ac = {w:.3g}", fontsize="small")
    handles = [Patch(color=c, label=n) for n, c in REGIONS.values()] + [Patch(color=YOLK, label="yolk (cut face)")]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small", frameon=False)
    title = title or case.id
    fig.suptitle(f"{title}: the embryo's apical surface, coloured by region (paper figure 5)")
    caption = (f"{title}: the apical surface seen from the ventral side (top) and cut away at the observed "
               "section, seen from the anterior (bottom; tissue by region, yolk grey), at tau = 0, about 1.2 and the "
               "last written time; a half (quarter) body is mirrored (paper figure 5). Drawn with matplotlib's mplot3d "
               "(painter's algorithm: an occasional face may be drawn in the wrong order).")
    return fig, caption


