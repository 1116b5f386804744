"""Meshing: the structured hexahedral shell (3D) and quadrilateral ring (2D), and their cache.

This module owns building the tagged mesh in numpy: the node lines round the body (uniform, or
graded from the fine zone that the scene's activation needs, ``fine_extent``, to
``mesh.size_dorsal``) and along it (uniform, or fine over the edges of axial extents,
``axial_fine_zones``); the apical surface as structured quad blocks (the trunk in (theta,
meridian arc length), each pole cap an O-grid of a central square and a ring, so that no cell
degenerates at the poles), extruded inward along the outline normal in ``mesh.layers`` layers,
duplicate nodes merged, cells oriented to positive Jacobians; handing it to Gmsh as discrete
entities with physical groups; and the mesh cache (a .msh per hash of the geometry and mesh
parameters), read back quietly."""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import FieldSet, SceneFields
from ..config import Geometry as GeometryConfig
from ..config import Mesh as MeshConfig
from .activation import variation_extent
from .geometry import (
    ANTERIOR,
    APICAL,
    BASAL,
    CELL_REGIONS,
    ECTODERM,
    FACET_REGIONS,
    MESODERM,
    POSTERIOR,
    SYMMETRY_X,
    SYMMETRY_Z,
    MeshGenerationError,
    Outline,
    furrow_angle,
    outline_for,
    ventral_angle,
)
from .sections import NOT_TRUNK

VaryingFields = FieldSet | SceneFields  # the fields a graded mesh refines for (activation's, forces')

# Gmsh element types by (topological dimension, degree)
_GMSH_TYPE = {(3, 1): 5, (3, 2): 12, (2, 1): 3, (2, 2): 10, (1, 1): 1, (1, 2): 8}


STRUCTURE = ("circumferential", "axial", "level")
"""The structured indices every node carries from the builder to the observables.

- circumferential: the node line's index about z, 0 on the ventral midline, increasing
  with theta (towards +x) up to n/2 on the dorsal midline, negative on the -x side, so
  ordering by it orders a section by angle; -1 ... are on the -x side (full body only).
- axial: the trunk's node line along the meridian, 0 at the posterior trunk/cap border;
  ``NOT_TRUNK`` in the pole caps (their O-grids have no axial lines).
- level: 0 on the apical surface up to layers * degree on the basal one.
Q2 midside lines are node lines too. Sections are built from these indices, never by
matching coordinates (see ``sections``).
"""


# ------------------------------------------------------------------ structured shell
@dataclass
class ShellArrays:
    """A tagged mesh as plain arrays, cells and facets in Gmsh node order."""

    gdim: int
    degree: int
    nodes: np.ndarray        # (N, 3)
    cells: np.ndarray        # (nc, nodes per cell)
    cell_tags: np.ndarray    # (nc,)
    facets: np.ndarray       # (nf, nodes per facet)
    facet_tags: np.ndarray   # (nf,)
    structure: np.ndarray    # (N, 3) int32 node-line indices, see ``STRUCTURE``


def theta_nodes(geo: GeometryConfig, n_theta: int) -> tuple[np.ndarray, int]:
    """Angles of the n_theta + 1 circumferential nodes (periodic, theta_0 = 0).

    The mesoderm borders +-h are node lines and the spacing is nearly uniform; theta = 0
    (ventral) and theta = pi (dorsal) are node lines, so the mirror plane x = 0 is one.
    Without a mesoderm (h = 0, the control) the spacing is uniform and n_meso is 0.
    """
    h = np.radians(geo.mesoderm_half_angle)
    if h == 0:
        half = n_theta // 2  # n_theta is a multiple of 8: both halves end exactly on pi
        theta = np.concatenate([np.linspace(0.0, np.pi, half + 1), np.linspace(np.pi, 2 * np.pi, n_theta - half + 1)[1:]])
        return theta, 0
    n_meso = max(2, 2 * int(round(h / (2 * np.pi / n_theta))))
    n_meso = min(n_meso, n_theta - 2)
    n_ecto = n_theta - n_meso
    t_meso = np.linspace(-h, h, n_meso + 1)
    t_ecto = np.linspace(h, 2 * np.pi - h, n_ecto + 1)
    theta = np.concatenate([t_meso[n_meso // 2:], t_ecto[1:], t_meso[1:n_meso // 2 + 1] + 2 * np.pi])
    return theta, n_meso


def fine_extent(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None) -> float:
    """The reference arclength (um) from the ventral midline over which a graded mesh keeps its
    fine size: the mesoderm with its border, the slopes of the activation profiles, and
    ``mesh.fine_margin`` beyond the furthest of them (the flanks the furrow pulls in)."""
    R = geo.diameter / 2
    h = np.radians(geo.mesoderm_half_angle)
    extent = R * h + geo.border_width / 2 if h > 0 else 0.0
    for field in (activation.fields().values() if activation is not None else ()):
        extent = max(extent, variation_extent(field))
    return extent + msh.fine_margin


def axial_fine_zones(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None) -> list[list[float]]:
    """The stretches of the body, in um from the posterior pole along the axis, over which a graded
    mesh refines along the body to ``mesh.size_axial_edge``: each edge of an activation field's
    axial extent that reaches into the trunk (``Activation.trunk_edges``: where the strain varies
    along the body), and ``mesh.fine_margin`` either side of it, merged; none for an ungraded
    mesh, in 2D, or where ``size_axial`` is already as fine. An edge inside a pole cap is not
    graded for: the caps' rings keep ``size_axial``."""
    if not msh.graded or geo.dimension != 3 or activation is None or msh.size_axial_edge >= msh.axial:
        return []
    spans = []
    for field, at in activation.trunk_edges(geo):
        reach = field.axial_edge / 2 + msh.fine_margin  # the smooth edge is centred on its end
        spans.append([at - reach, at + reach])
    merged: list[list[float]] = []
    for lo, hi in sorted(spans):
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return [[round(lo, 9), round(hi, 9)] for lo, hi in merged]


def trunk_arclengths(geo: GeometryConfig, msh: MeshConfig, outline: Outline, s_p: float, s_a: float,
                     activation: VaryingFields | None) -> np.ndarray:
    """Meridian arclengths of the trunk's node lines from s_p to s_a: an even count, uniform at
    ``mesh.size_axial``, or, over the ``axial_fine_zones``, ``mesh.size_axial_edge`` growing by
    ``mesh.growth`` per element back to it. The lines are mirror-symmetric about the middle of the
    trunk when the zones are (a quarter body's plane z = 0 stays a node line)."""
    zones = axial_fine_zones(geo, msh, activation)
    if not zones:
        n_s = max(2, 2 * int(round((s_a - s_p) / msh.axial / 2)))
        return np.linspace(s_p, s_a, n_s + 1)
    a = geo.length / 2
    at = [[float(outline.arclength(np.array([outline.phi_at_z(z - a)]))[0]) for z in zone] for zone in zones]
    s = np.linspace(s_p, s_a, 40001)
    distance = np.full_like(s, np.inf)
    for lo, hi in at:
        distance = np.minimum(distance, np.maximum(0.0, np.maximum(lo - s, s - hi)))
    # element sizes grow linearly with the distance from a zone: neighbours in the ratio mesh.growth
    h = np.minimum(msh.axial, msh.size_axial_edge + (msh.growth - 1.0) * distance)
    count = np.concatenate([[0.0], np.cumsum(np.diff(s) * 0.5 * (1 / h[1:] + 1 / h[:-1]))])
    n_s = max(2, 2 * int(round(count[-1] / 2)))
    nodes = np.interp(np.linspace(0.0, count[-1], n_s + 1), count, s)
    nodes[0], nodes[-1] = s_p, s_a
    mirrored = s_p + s_a - nodes[::-1]
    if np.allclose(nodes, mirrored, rtol=0, atol=1e-6 * (s_a - s_p)):
        half = n_s // 2
        nodes[half + 1:] = mirrored[half + 1:]
        nodes[half] = 0.5 * (s_p + s_a)
    return nodes


def _growing_sizes(length: float, fine: float, far: float, growth: float, odd: bool | None = None) -> np.ndarray:
    """Element sizes that grow from ``fine`` by ``growth`` per element up to ``far`` and fill
    ``length`` exactly (all scaled by one factor); ``odd``: an odd (True) or even (False) count."""
    def sizes(n: int) -> np.ndarray:
        return np.minimum(fine * growth ** np.arange(1, n + 1), far)

    n = 1
    while sizes(n).sum() < length:
        n += 1
    candidates = [k for k in (n - 1, n, n + 1) if k >= 1 and (odd is None or k % 2 == int(odd))]
    best = min(candidates, key=lambda k: abs(np.log(sizes(k).sum() / length)))
    d = sizes(best)
    return d * (length / d.sum())


def graded_theta_nodes(geo: GeometryConfig, msh: MeshConfig, extent: float) -> np.ndarray:
    """Angles of the node lines round the body of a graded mesh, [0, 2 pi], mirror-symmetric about
    theta = 0 (ventral) and theta = pi (dorsal), both node lines, as are the mesoderm borders:
    ``mesh.size_circumferential`` up to ``extent`` um of apical arclength (at the widest
    section), then growing by ``mesh.growth`` per element up to ``mesh.size_dorsal``. Each half
    has an even count, so that the pole caps' O-grid has a node on the pole."""
    R = geo.diameter / 2
    fine, far = msh.circumferential, msh.size_dorsal
    h = np.radians(geo.mesoderm_half_angle)
    segments = []  # (start, end, count) of the uniform pieces
    start = 0.0
    if h > 0:
        segments.append([0.0, h, max(1, int(round(R * h / fine)))])
        start = h
    end = min(max(extent / R, start), np.pi)
    if end > start:
        segments.append([start, end, max(1, int(round(R * (end - start) / fine)))])
    n_uniform = sum(k for _, _, k in segments)
    pieces = [np.zeros(1)]
    if end < np.pi:
        grown = _growing_sizes(R * (np.pi - end), fine, far, msh.growth, odd=n_uniform % 2 == 1)
    else:
        grown = np.zeros(0)
        if n_uniform % 2:
            segments[-1][2] += 1
    for a, b, k in segments:
        pieces.append(np.linspace(a, b, k + 1)[1:])
    pieces.append(end + np.cumsum(grown) / R)
    half = np.concatenate(pieces)
    half[-1] = np.pi
    if len(half) < 5:  # the caps' O-grid needs at least 4 elements per half
        half = np.linspace(0.0, np.pi, 5)
    return np.concatenate([half, 2 * np.pi - half[::-1][1:]])


def _refine(values: np.ndarray, degree: int) -> np.ndarray:
    """Insert degree - 1 equally spaced values in each interval (node lines of Q2)."""
    if degree == 1:
        return values
    out = np.empty((len(values) - 1) * degree + 1)
    out[::degree] = values
    for k in range(1, degree):
        out[k::degree] = values[:-1] + (values[1:] - values[:-1]) * k / degree
    return out


def circumferential_nodes(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None) -> np.ndarray:
    """Angles of the node lines round the body, [0, 2 pi]: uniform (``theta_nodes``, a multiple
    of 8 elements) or graded (``graded_theta_nodes``, when ``mesh.size_dorsal`` grades them, fine
    over the ``fine_extent`` of the scene's activation)."""
    if msh.graded:
        return graded_theta_nodes(geo, msh, fine_extent(geo, msh, activation))
    R = geo.diameter / 2
    n_theta = max(8, 8 * int(round(2 * np.pi * R / msh.circumferential / 8)))
    return theta_nodes(geo, n_theta)[0]


def _uniform_cap_square(N: int, deg: int, c: float) -> tuple[np.ndarray, np.ndarray]:
    """The O-grid's central square (half-width c) and its perimeter nodes, N / 4 elements a side."""
    m = N // (4 * deg)
    k = np.arange(N + 1)
    p = (8 * c * k / N) % (8 * c)
    # perimeter of the square from (0, -c), counter-clockwise (increasing theta)
    sx = np.select([p < c, p < 3 * c, p < 5 * c, p < 7 * c], [p, c, c - (p - 3 * c), -c], default=-c + (p - 7 * c))
    sy = np.select([p < c, p < 3 * c, p < 5 * c, p < 7 * c], [-c, -c + (p - c), c, c - (p - 5 * c)], default=-c)
    g = np.linspace(-c, c, m * deg + 1)
    GX, GY = np.meshgrid(g, g, indexing="ij")
    return np.stack([sx, sy], axis=-1), np.stack([GX, GY], axis=-1)


def _graded_cap_square(theta_r: np.ndarray, deg: int, c: float) -> tuple[np.ndarray, np.ndarray]:
    """The O-grid's central quadrilateral for graded node lines round the body, and its perimeter.

    Its corners sit on node lines (2 j elements on the ventral and the dorsal side, N/2 - 2 j on
    each lateral one, j chosen to put them nearest 45 and 135 deg), on the uniform square's
    ventral and dorsal sides; each side's nodes are spaced as the node lines' angles between its corners,
    so the ring's lines run nearly radially, and the interior is their transfinite (Coons) patch.
    """
    N = len(theta_r) - 1
    half = N // 2
    cells = half // deg
    js = np.arange(1, (cells - 1) // 2 + 1) * deg
    j = int(js[np.argmin(np.abs(theta_r[js] - np.pi / 4) + np.abs(theta_r[half - js] - 3 * np.pi / 4))])
    corner_index = [j, half - j, half + j, N - j]  # counter-clockwise from the ventral right corner
    # on the uniform square's ventral and dorsal sides (Y = -c, +c), where the corner's node line
    # meets them (X = c tan of its angle from the Y axis, at most 1.5 c), so that the patch stays
    # centred on the pole however unequal the two sides are
    away = np.abs(np.tan(theta_r[corner_index]))
    x = c * np.minimum(away, 1.5)
    corners = np.stack([x * np.array([1, 1, -1, -1]), c * np.array([-1, 1, 1, -1])], axis=-1)
    edge = np.empty((N + 1, 2))
    for side in range(4):
        lo, hi = corner_index[side], corner_index[(side + 1) % 4]
        idx = np.arange(lo, hi + 1) if hi > lo else np.concatenate([np.arange(lo, N + 1), np.arange(1, hi + 1)])
        a0, a1 = theta_r[lo], theta_r[hi] + (2 * np.pi if hi < lo else 0.0)
        t = np.where(idx >= lo, theta_r[idx], theta_r[idx] + 2 * np.pi) if hi < lo else theta_r[idx]
        w = ((t - a0) / (a1 - a0))[:, None]
        edge[idx] = (1 - w) * corners[side] + w * corners[(side + 1) % 4]
    edge[0] = edge[N]
    # the patch: i along the ventral side (increasing X), l from the ventral to the dorsal side
    nI, nL = 2 * j, half - 2 * j
    bottom = edge[(np.arange(-j, j + 1)) % N]
    top = edge[half + j - np.arange(nI + 1)]
    right = edge[j + np.arange(nL + 1)]
    left = edge[(N - j - np.arange(nL + 1)) % N]
    u = (np.arange(nI + 1) / nI)[:, None, None]
    v = (np.arange(nL + 1) / nL)[None, :, None]
    square = ((1 - v) * bottom[:, None] + v * top[:, None] + (1 - u) * left[None, :] + u * right[None, :]
              - ((1 - u) * (1 - v) * bottom[0] + u * (1 - v) * bottom[-1] + (1 - u) * v * top[0] + u * v * top[-1]))
    # the middle node onto the pole (a vertex the rigid pins need), by a bubble that is 0 on the sides
    square -= 16 * (u * (1 - u) * v * (1 - v)) * square[nI // 2, nL // 2]
    return edge, square


def _surface_blocks_3d(geo: GeometryConfig, msh: MeshConfig, outline: Outline, activation: VaryingFields | None):
    """Structured quad blocks of the apical surface: (points (na, nb, 3), tag grid or None)."""
    deg = msh.degree
    a = geo.length / 2
    theta = circumferential_nodes(geo, msh, activation)
    n_theta = len(theta) - 1
    theta_r = _refine(theta, deg)
    # the node lines are laid out about the mesoderm's centre line (theta = 0 here) and turned
    # with it, the caps' charts too: the circumferential index 0 is that line, and the body is the
    # centred one turned (its rotation is held on a node line, ``geometry.rotation_hold_point``)
    centre = np.radians(geo.mesoderm_center)
    phi_p = outline.phi_at_z(-a + geo.cap_length)
    phi_a = np.pi - phi_p
    s_p, s_a = outline.arclength(np.array([phi_p, phi_a]))
    s_trunk = trunk_arclengths(geo, msh, outline, s_p, s_a, activation)
    phi_trunk = outline.phi_at_arclength(s_trunk)
    phi_trunk[0], phi_trunk[-1] = phi_p, phi_a
    phi_r = _refine(phi_trunk, deg)

    def to_xyz(phi: np.ndarray, th: np.ndarray) -> np.ndarray:
        rz = outline.point(phi)
        r, z = rz[..., 0], rz[..., 1]
        return np.stack([r * np.sin(th), -r * np.cos(th), z], axis=-1)

    blocks = []
    TH, PH = np.meshgrid(theta_r + centre, phi_r, indexing="ij")
    blocks.append(("trunk", to_xyz(PH, TH)))

    # pole caps: O-grid in a chart (X, Y) = s (sin theta, -cos theta), s = arclength from pole
    s_cap = s_p
    c = 0.4 * s_cap
    N = n_theta * deg
    square_edge, square = _graded_cap_square(theta_r, deg, c) if msh.graded else _uniform_cap_square(N, deg, c)
    circle = s_cap * np.stack([np.sin(theta_r), -np.cos(theta_r)], axis=-1)
    n_ring = max(1, int(round((s_cap - 1.2 * c) / msh.axial)))
    lam = np.linspace(0.0, 1.0, n_ring * deg + 1)
    ring = (1 - lam)[None, :, None] * square_edge[:, None, :] + lam[None, :, None] * circle[:, None, :]

    for name, chart in (("ring", ring), ("square", square)):
        s = np.linalg.norm(chart, axis=-1)
        th = ventral_angle(chart[..., 0], chart[..., 1]) + centre
        phi = outline.phi_at_arclength(s)
        if name == "ring":
            phi[:, -1] = phi_p  # the ring's outer nodes are the trunk's first node line
            th[:, -1] = theta_r + centre
        for cap in ("posterior", "anterior"):
            ph = phi if cap == "posterior" else np.pi - phi
            blocks.append((cap, to_xyz(ph, th)))
    return blocks


def _local_offsets(gmsh_type: int, degree: int) -> np.ndarray:
    """Structured-grid offsets (0..degree per direction) of a Gmsh element's nodes."""
    import gmsh

    if not gmsh.isInitialized():
        start_gmsh()
        gmsh.option.setNumber("General.Terminal", 0)
    _, dim, _, nn, local, _ = gmsh.model.mesh.getElementProperties(gmsh_type)
    local = np.asarray(local).reshape(nn, dim)
    return np.rint((local + 1) / 2 * degree).astype(int)


def _extrude_block(points: np.ndarray, normals: np.ndarray, geo: GeometryConfig, msh: MeshConfig):
    """Hex cells (Gmsh order, local node ids into this block) of one surface block."""
    deg, L = msh.degree, msh.layers
    levels = np.linspace(0.0, geo.thickness, L * deg + 1)
    na, nb = points.shape[:2]
    xyz = points[:, :, None, :] - levels[None, None, :, None] * normals[:, :, None, :]
    ids = np.arange(na * nb * len(levels)).reshape(na, nb, len(levels))
    A, B, K_ = np.meshgrid(np.arange(na), np.arange(nb), np.arange(len(levels)), indexing="ij")
    index = np.stack([A, B, K_], axis=-1).reshape(-1, 3)
    off = _local_offsets(_GMSH_TYPE[(3, deg)], deg)
    ca, cb, cl = (na - 1) // deg, (nb - 1) // deg, L
    I, J, K = np.meshgrid(np.arange(ca), np.arange(cb), np.arange(cl), indexing="ij")
    I, J, K = I.ravel() * deg, J.ravel() * deg, K.ravel() * deg
    cells = ids[I[:, None] + off[None, :, 0], J[:, None] + off[None, :, 1], K[:, None] + off[None, :, 2]]
    return xyz.reshape(-1, 3), index, cells, (I // deg, J // deg, K // deg)


def _merge_nodes(xyz: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(label per input node, the first input node of each merged node)."""
    # here, not at the top: scipy's sparse and spatial packages take about 0.4 s to import, and a
    # run whose mesh is cached never merges nodes (bench/README.md section 12)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    tree = cKDTree(xyz)
    pairs = tree.query_pairs(tol, output_type="ndarray")
    n = len(xyz)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    first = np.full(label.max() + 1, -1)
    order = np.arange(n)[::-1]
    first[label[order]] = order
    return label, first


def _orient(cells: np.ndarray, nodes: np.ndarray, gmsh_type: int, degree: int) -> np.ndarray:
    """Reflect cells with negative Jacobian in their first local direction."""
    off = _local_offsets(gmsh_type, degree)
    dim = off.shape[1]
    v = nodes[cells[:, :2 ** dim]]
    if dim == 3:
        det = np.einsum("ij,ij->i", v[:, 1] - v[:, 0], np.cross(v[:, 3] - v[:, 0], v[:, 4] - v[:, 0]))
    else:
        e1, e2 = v[:, 1] - v[:, 0], v[:, 3] - v[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    flip = det < 0
    if np.any(flip):
        mirrored = off.copy()
        mirrored[:, 0] = degree - off[:, 0]
        lookup = {tuple(o): i for i, o in enumerate(off)}
        perm = np.array([lookup[tuple(o)] for o in mirrored])
        cells = cells.copy()
        cells[flip] = cells[flip][:, perm]
    return cells


def _cell_faces(cells: np.ndarray, gmsh_cell: int, gmsh_facet: int, degree: int):
    """All faces of the cells as (local direction, side, facet node array in Gmsh order)."""
    off = _local_offsets(gmsh_cell, degree)
    foff = _local_offsets(gmsh_facet, degree)
    dim = off.shape[1]
    faces = []
    for d in range(dim):
        others = [e for e in range(dim) if e != d]
        for side in (0, degree):
            lookup = {tuple(o[others]): i for i, o in enumerate(off) if o[d] == side}
            local = [lookup[tuple(f)] for f in foff]
            faces.append((d, side, cells[:, local]))
    return faces


def _check_jacobians(nodes: np.ndarray, cells: np.ndarray, gmsh_type: int, degree: int) -> None:
    """Positive Jacobian at every corner of every cell (linear corner estimate)."""
    off = _local_offsets(gmsh_type, degree)
    dim = off.shape[1]
    corner = {tuple(o): i for i, o in enumerate(off)}
    for c in off[: 2 ** dim]:
        nb = []
        for d in range(dim):
            o = c.copy()
            o[d] = degree if c[d] == 0 else 0
            nb.append(corner[tuple(o)])
        sign = (-1) ** int(np.sum(c != 0))
        x0 = nodes[cells[:, corner[tuple(c)]]]
        e = [nodes[cells[:, j]] - x0 for j in nb]
        det = np.einsum("ij,ij->i", e[0], np.cross(e[1], e[2])) if dim == 3 else e[0][:, 0] * e[1][:, 1] - e[0][:, 1] * e[1][:, 0]
        if np.any(sign * det <= 0):
            raise MeshGenerationError(
                f"{int(np.sum(sign * det <= 0))} cells with non-positive Jacobian; refine mesh.size "
                "or use a blunter profile (geometry.profile_exponent)")


def _finish(gdim, degree, xyz, structure, cells, cell_tags, size, symmetry, facet_specs) -> ShellArrays:
    """Merge duplicate nodes, cut to the kept cells, renumber, collect tagged facets.

    A merged node keeps the structured indices of its first input node: the trunk block
    comes first, so nodes shared with the caps (and the periodic seam theta = 2 pi, the
    later copy of theta = 0) carry the trunk's indices.
    """
    label, first = _merge_nodes(xyz, 1e-7 * size)
    nodes, structure = xyz[first], structure[first]
    cells = label[cells]
    nodes[np.abs(nodes[:, 0]) < 1e-9 * size, 0] = 0.0
    nodes[np.abs(nodes[:, 2]) < 1e-9 * size, 2] = 0.0
    gcell = _GMSH_TYPE[(gdim, degree)]
    gfacet = _GMSH_TYPE[(gdim - 1, degree)]
    cells = _orient(cells, nodes, gcell, degree)
    keep = _keep(symmetry)(nodes[cells[:, : 2 ** gdim]].mean(axis=1))
    cells, cell_tags = cells[keep], cell_tags[keep]
    facets, ftags = [], []
    for tag, select in facet_specs(cells, keep):
        if len(select):
            facets.append(select)
            ftags.append(np.full(len(select), tag))
    # symmetry planes: faces of kept cells whose nodes all lie on x = 0 or z = 0
    nv = 2 ** (gdim - 1)
    for _, _, fnodes in _cell_faces(cells, gcell, gfacet, degree):
        for tag, axis in _planes(symmetry):
            on = np.all(nodes[fnodes[:, :nv], axis] == 0.0, axis=1)
            if np.any(on):
                facets.append(fnodes[on])
                ftags.append(np.full(int(on.sum()), tag))
    used = np.unique(cells)
    remap = np.full(len(nodes), -1)
    remap[used] = np.arange(len(used))
    facets_all = remap[np.concatenate(facets)]
    _check_jacobians(nodes[used], remap[cells], gcell, degree)
    return ShellArrays(gdim, degree, nodes[used], remap[cells], cell_tags,
                       facets_all, np.concatenate(ftags), structure[used].astype(np.int32))


def _planes(symmetry: str) -> list[tuple[int, int]]:
    """(facet tag, axis) of the mirror planes that bound the simulated body."""
    return {"full": [], "half": [(SYMMETRY_X, 0)], "quarter": [(SYMMETRY_X, 0), (SYMMETRY_Z, 2)]}[symmetry]


def _keep(symmetry: str):
    planes = _planes(symmetry)
    return lambda centroid: np.all([centroid[:, axis] > 0 for _, axis in planes], axis=0) \
        if planes else np.ones(len(centroid), bool)


def build_shell_3d(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None = None) -> ShellArrays:
    outline = outline_for(geo)
    blocks = _surface_blocks_3d(geo, msh, outline, activation)
    h = np.radians(geo.mesoderm_half_angle)
    deg = msh.degree
    xyz_all, index_all, cells_all, tags_all, level_all = [], [], [], [], []
    offset = 0
    for name, pts in blocks:
        r = np.hypot(pts[..., 0], pts[..., 1])
        nrz = outline.normal(np.stack([r, pts[..., 2]], axis=-1))
        er = np.stack([pts[..., 0], pts[..., 1]], axis=-1) / np.maximum(r, 1e-300)[..., None]
        normals = np.concatenate([nrz[..., :1] * er, nrz[..., 1:]], axis=-1)
        xyz, index, cells, (I, J, K) = _extrude_block(pts, normals, geo, msh)
        if name == "trunk":
            n_circ = pts.shape[0] - 1  # the last line is the periodic copy of the first
            circ = np.where(index[:, 0] > n_circ // 2, index[:, 0] - n_circ, index[:, 0])
            index = np.stack([circ, index[:, 1], index[:, 2]], axis=-1)
            centre = pts[I * 2 + 1, J * 2 + 1] if deg == 2 else 0.5 * (pts[I, J] + pts[I + 1, J + 1])
            th = furrow_angle(geo, centre[:, 0], centre[:, 1])
            tags = np.where(np.abs(th) < h, MESODERM, ECTODERM)
        else:
            tags = np.full(len(cells), POSTERIOR if name == "posterior" else ANTERIOR)
            index = np.stack([np.full(len(xyz), NOT_TRUNK), np.full(len(xyz), NOT_TRUNK), index[:, 2]], axis=-1)
        xyz_all.append(xyz)
        index_all.append(index)
        cells_all.append(cells + offset)
        tags_all.append(tags)
        level_all.append(K)
        offset += len(xyz)
    level = np.concatenate(level_all)
    gcell, gfacet = _GMSH_TYPE[(3, deg)], _GMSH_TYPE[(2, deg)]

    def facet_specs(kept_cells, keep):
        # local direction 2 runs from the apical (level 0) to the basal surface;
        # _orient reflects only the first direction, so this holds for every cell
        faces = {(d, s): f for d, s, f in _cell_faces(kept_cells, gcell, gfacet, deg)}
        lay = level[keep]
        return [(APICAL, faces[(2, 0)][lay == 0]), (BASAL, faces[(2, deg)][lay == msh.layers - 1])]

    return _finish(3, deg, np.concatenate(xyz_all), np.concatenate(index_all), np.concatenate(cells_all),
                   np.concatenate(tags_all).astype(np.int32), msh.size, geo.symmetry, facet_specs)


def build_ring_2d(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None = None) -> ShellArrays:
    deg, L = msh.degree, msh.layers
    R = geo.diameter / 2
    theta = circumferential_nodes(geo, msh, activation)
    n_theta = len(theta) - 1
    theta_r = _refine(theta, deg)
    radii = R - np.linspace(0.0, geo.thickness, L * deg + 1)
    # the node lines are laid out about the mesoderm's centre line (theta = 0 here) and turned
    # with it: the circumferential index 0 is that line
    TH, RR = np.meshgrid(theta_r + np.radians(geo.mesoderm_center), radii, indexing="ij")
    xyz = np.stack([RR * np.sin(TH), -RR * np.cos(TH), np.zeros_like(TH)], axis=-1)
    ids = np.arange(TH.size).reshape(TH.shape)
    off = _local_offsets(_GMSH_TYPE[(2, deg)], deg)
    I, K = np.meshgrid(np.arange(n_theta), np.arange(L), indexing="ij")
    I, K = I.ravel(), K.ravel()
    cells = ids[I[:, None] * deg + off[None, :, 0], K[:, None] * deg + off[None, :, 1]]
    th_c = 0.5 * (theta[I] + theta[I + 1])
    th_c = np.where(th_c > np.pi, th_c - 2 * np.pi, th_c)
    h = np.radians(geo.mesoderm_half_angle)
    cell_tags = np.where(np.abs(th_c) < h, MESODERM, ECTODERM).astype(np.int32)
    gcell, gfacet = _GMSH_TYPE[(2, deg)], _GMSH_TYPE[(1, deg)]

    def facet_specs(kept_cells, keep):
        faces = {(d, s): f for d, s, f in _cell_faces(kept_cells, gcell, gfacet, deg)}
        k = K[keep]
        return [(APICAL, faces[(1, 0)][k == 0]), (BASAL, faces[(1, deg)][k == L - 1])]

    n_circ = len(theta_r) - 1
    A, K_ = np.meshgrid(np.arange(n_circ + 1), np.arange(len(radii)), indexing="ij")
    structure = np.stack([np.where(A > n_circ // 2, A - n_circ, A), np.zeros_like(A), K_], axis=-1).reshape(-1, 3)
    return _finish(2, deg, xyz.reshape(-1, 3), structure, cells, cell_tags, msh.size, geo.symmetry, facet_specs)


def build_arrays(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None = None) -> ShellArrays:
    """The tagged mesh of a scene's body; ``activation`` places the fine zone of a graded mesh."""
    try:
        return (build_shell_3d if geo.dimension == 3 else build_ring_2d)(geo, msh, activation)
    except MeshGenerationError as err:
        if not msh.graded:
            raise
        ratio = msh.size_dorsal / msh.circumferential
        raise MeshGenerationError(
            f"{err}; or grade less: mesh.size_dorsal / mesh.size_circumferential = {ratio:.3g} (the pole caps' O-grid "
            "has been built up to about 10)") from None


# ----------------------------------------------------------------------- gmsh / cache
def start_gmsh() -> None:
    """Gmsh initialised (if it is not), with Python's signal handlers kept: Gmsh puts C handlers
    of its own on SIGTERM and SIGHUP, which would end at once a run that notes them
    (``runs.interrupts``) to stop at its last converged step."""
    import signal
    import threading

    import gmsh

    if gmsh.isInitialized():
        return
    main = threading.current_thread() is threading.main_thread()
    kept = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGHUP)} if main else {}
    gmsh.initialize(interruptible=False)
    for sig, handler in kept.items():
        if handler is not None:  # None: a handler not set from Python, which cannot be put back
            signal.signal(sig, handler)


def write_msh(arrays: ShellArrays, path: Path) -> None:
    """Hand the arrays to Gmsh as discrete entities with physical groups; write .msh."""
    import gmsh

    start_gmsh()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("vfurrow")
    gdim = arrays.gdim
    node_tags = np.arange(1, len(arrays.nodes) + 1)
    entity_tags = {}
    for tag in CELL_REGIONS.values():
        sel = arrays.cell_tags == tag
        if not np.any(sel):
            continue
        gmsh.model.addDiscreteEntity(gdim, tag)
        entity_tags[tag] = sel
    first = min(entity_tags)
    gmsh.model.mesh.addNodes(gdim, first, node_tags, arrays.nodes.ravel())
    etag = 1
    for tag, sel in entity_tags.items():
        cells = arrays.cells[sel] + 1
        gmsh.model.mesh.addElementsByType(tag, _GMSH_TYPE[(gdim, arrays.degree)],
                                          np.arange(etag, etag + len(cells)), cells.ravel())
        etag += len(cells)
        name = [k for k, v in CELL_REGIONS.items() if v == tag][0]
        gmsh.model.addPhysicalGroup(gdim, [tag], tag, name=name)
    for name, tag in FACET_REGIONS.items():
        sel = arrays.facet_tags == tag
        if not np.any(sel):
            continue
        gmsh.model.addDiscreteEntity(gdim - 1, tag)
        facets = arrays.facets[sel] + 1
        gmsh.model.mesh.addElementsByType(tag, _GMSH_TYPE[(gdim - 1, arrays.degree)],
                                          np.arange(etag, etag + len(facets)), facets.ravel())
        etag += len(facets)
        gmsh.model.addPhysicalGroup(gdim - 1, [tag], tag, name=name)
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.option.setNumber("Mesh.Binary", 1)
    gmsh.write(str(path))
    gmsh.model.remove()


def mesh_key(geo: GeometryConfig, msh: MeshConfig, activation: VaryingFields | None = None) -> str:
    """Hash of every parameter the mesh depends on (same parameters, same cached mesh)."""
    g = geo.model_dump()
    g.pop("border_width")  # region weights, not the mesh
    if g["mesoderm_center"] == 0:
        g.pop("mesoderm_center")  # a centred mesoderm's mesh has the key it had before the key existed
    m = msh.model_dump()
    m.pop("quadrature_degree")
    m.pop("cache_dir", None)
    for key in ("size_circumferential", "size_axial"):
        if m[key] is None or m[key] == m["size"]:  # the same mesh has the key it had before these keys existed
            m.pop(key)
    for key in ("size_dorsal", "growth", "fine_margin", "size_axial_edge"):  # an ungraded mesh is today's
        m.pop(key)
    if msh.graded:
        # the last entry: the caps' construction (2: corners on the square's ventral and dorsal sides)
        m["graded"] = [msh.size_dorsal, msh.growth, round(fine_extent(geo, msh, activation), 9), 2]
        zones = axial_fine_zones(geo, msh, activation)
        if zones:  # a mesh graded round the body only keeps the key it had before grading along it
            m["graded_axial"] = [msh.size_axial_edge, zones]
    blob = json.dumps({"g": g, "m": m, "v": 2}, sort_keys=True)  # v2: with the structure file
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


def structure_path(msh_path: Path) -> Path:
    """The node-structure file cached beside a .msh (``STRUCTURE`` per Gmsh node, in tag order)."""
    return msh_path.with_suffix(".structure.npy")


def cached_msh(geo: GeometryConfig, msh: MeshConfig, comm, activation: VaryingFields | None = None) -> Path:
    """Path of the scene's .msh file (and its structure file), generated on rank 0 when not cached."""
    cache = Path(os.environ.get("VFURROW_MESH_CACHE", msh.cache_dir))
    path = cache / f"{'shell3d' if geo.dimension == 3 else 'ring2d'}_{mesh_key(geo, msh, activation)}.msh"
    error = None
    if comm.rank == 0 and not (path.exists() and structure_path(path).exists()):
        try:
            cache.mkdir(parents=True, exist_ok=True)
            arrays = build_arrays(geo, msh, activation)
            # the structure first: a .msh without its structure file is rebuilt
            fd, tmp = tempfile.mkstemp(suffix=".npy", dir=cache)
            with os.fdopen(fd, "wb") as f:
                np.save(f, arrays.structure)
            os.replace(tmp, structure_path(path))
            fd, tmp = tempfile.mkstemp(suffix=".msh", dir=cache)
            os.close(fd)
            write_msh(arrays, Path(tmp))
            os.replace(tmp, path)
        except Exception as exc:  # noqa: BLE001 - re-raised collectively below
            error = str(exc) if isinstance(exc, MeshGenerationError) else f"{type(exc).__name__}: {exc}"
    error = comm.bcast(error, root=0)
    if error:
        raise MeshGenerationError(error)
    return path


def read_msh(path: Path, comm, gdim: int):
    """dolfinx.io.gmsh.read_from_msh without Gmsh's terminal chatter."""
    import dolfinx.io.gmsh
    import gmsh

    if comm.rank == 0:
        start_gmsh()
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("read")
        gmsh.merge(str(path))
        data = dolfinx.io.gmsh.model_to_mesh(gmsh.model, comm, 0, gdim=gdim)
        gmsh.model.remove()
        return data
    return dolfinx.io.gmsh.model_to_mesh(None, comm, 0, gdim=gdim)


def read_structure(path: Path, mesh) -> np.ndarray:
    """``STRUCTURE`` indices of this rank's geometry nodes (owned and ghost), (n, 3) int32.

    Gmsh node tag k is builder node k - 1, which dolfinx keeps as the node's input index;
    rank 0 reads the file and broadcasts it (no shared file system is assumed).
    """
    comm = mesh.comm
    table = np.load(structure_path(path)) if comm.rank == 0 else None
    table = comm.bcast(table, root=0)
    return table[np.asarray(mesh.geometry.input_global_indices, dtype=np.int64)]
