"""Observables: the numbers recorded per converged load step.

Owns the registry of observables (``OBSERVABLES``: name -> function of the running
simulation, in column order) and the geometric probes they use: the apical cross-section
at ``output.cross_section_z`` (furrow depth h, span g, h/g, closure), yolk areas at
material sections (the paper's figure 10) and the AP length. Every value is computed
collectively, so all ranks hold the same numbers; adding one is one function and one
``@observable`` line.

Definitions (docs/model.md has the figure):
- The section curve is the deformed apical (or basal) material line at reference
  distance s from the posterior pole, interpolated between the two node lines around it.
- Lips: the most ventral (smallest y) apical points of the section either side of the
  midline. h = y(midline) - y(lips) (the furrow's depth, 0 without a furrow);
  g = the distance between the two lips. Without a membrane h is measured from the lips.
- furrow_closed: the two apical flanks meet, i.e. a flank point crosses the mirror plane.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from .geometry import ventral_angle

if TYPE_CHECKING:
    from .simulation import Simulation

OBSERVABLES: dict[str, Callable[["Simulation"], float]] = {}


def observable(name: str):
    def register(fn):
        OBSERVABLES[name] = fn
        return fn
    return register


class SurfaceProbe:
    """Reference coordinates and current displacement of one surface's nodes, on all ranks."""

    def __init__(self, u: fem.Function, facet_tags, tag: int):
        V = u.function_space
        mesh = V.mesh
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        nodes = fem.locate_dofs_topological(V, fdim, facet_tags.find(tag))
        nodes = nodes[nodes < V.dofmap.index_map.size_local]
        self.u, self.nodes = u, nodes
        self.bs = V.dofmap.index_map_bs
        coords = V.tabulate_dof_coordinates()[nodes]
        self.X = np.concatenate(mesh.comm.allgather(coords))
        self.comm = mesh.comm

    def displacement(self) -> np.ndarray:
        local = self.u.x.array.reshape(-1, self.bs)[self.nodes]
        u = np.concatenate(self.comm.allgather(local))
        if self.bs == 2:
            u = np.hstack([u, np.zeros((len(u), 1))])
        return u

    def section(self, s_ref: float, half_length: float, dimension: int):
        """(theta, current xyz) of the material line at reference distance s_ref from the posterior pole."""
        X = self.X
        theta = np.round(ventral_angle(X[:, 0], X[:, 1]), 9)
        theta[theta <= -np.pi + 1e-9] = np.pi  # the dorsal line (x = -0.0 gives -pi)
        x = X + self.displacement()
        if dimension == 2:
            order = np.argsort(theta)
            return theta[order], x[order]
        z = np.round(X[:, 2] + half_length, 6)
        lines = np.unique(z)
        mirrored = s_ref < lines.min()
        if mirrored:  # a quarter body holds the anterior half: use the mirror section
            s_ref = 2 * half_length - s_ref
        i = int(np.clip(np.searchsorted(lines, s_ref), 1, len(lines) - 1))
        lo, hi = lines[i - 1], lines[i]
        w = float(np.clip((s_ref - lo) / (hi - lo), 0.0, 1.0))
        sel_lo, sel_hi = z == lo, z == hi
        t_lo, t_hi = theta[sel_lo], theta[sel_hi]
        common, i_lo, i_hi = np.intersect1d(t_lo, t_hi, return_indices=True)
        if len(common) < 3:
            raise ValueError(f"no material section at {s_ref} um from the posterior pole (cap or outside the body)")
        xs = (1 - w) * x[sel_lo][i_lo] + w * x[sel_hi][i_hi]
        if mirrored:
            xs[:, 2] *= -1
        return common, xs


def furrow_shape(theta: np.ndarray, x: np.ndarray, membrane=None, tolerance: float = 0.0) -> dict[str, float]:
    """h, g, h/g and closure of an apical section curve ordered by theta.

    Without a membrane h is measured from the lips; with one, h is the midline's distance
    below the membrane and g spans the two points where the surface leaves it.
    """
    if membrane is not None:
        return _furrow_on_membrane(theta, x, membrane, tolerance)
    mid = np.argmin(np.abs(theta))
    right, left = theta > 1e-9, theta < -1e-9
    y_mid = x[mid, 1]
    # y rounded so that a flat bottom picks the same lip on any number of ranks:
    # ties go to the point nearest the midline
    y = np.round(x[:, 1], 8)
    idx_r = np.flatnonzero(right)
    lip_r = idx_r[np.argmin(y[idx_r])]
    if np.any(left):
        idx_l = np.flatnonzero(left)[::-1]
        lip_l = idx_l[np.argmin(y[idx_l])]
        lip_pair = (x[lip_r, :2], x[lip_l, :2])
    else:  # half body: the left flank is the mirror image
        lip_pair = (x[lip_r, :2], x[lip_r, :2] * np.array([-1.0, 1.0]))
    y_lip = min(lip_pair[0][1], lip_pair[1][1])
    h = max(0.0, y_mid - y_lip)
    g = float(np.linalg.norm(lip_pair[0] - lip_pair[1])) if h > 0 else 0.0
    # closed: a flank point reached the mirror plane (held there by closure contact) or crossed it
    flank_r = right & (theta <= theta[lip_r])
    closed = bool(np.any(x[flank_r, 0] <= 1e-9))
    if np.any(left):
        flank_l = left & (theta >= theta[lip_l])
        closed |= bool(np.any(x[flank_l, 0] >= -1e-9))
    return {"h": h, "g": g, "h_over_g": h / g if g > 0 else 0.0, "furrow_closed": float(closed)}


def _furrow_on_membrane(theta, x, membrane, tolerance) -> dict[str, float]:
    d = membrane.dim
    gap = membrane.project(x[:, :d]).gap
    mid = int(np.argmin(np.abs(theta)))
    h = max(0.0, -gap[mid])
    on = gap > -max(tolerance, 1e-9) * 10
    right = np.flatnonzero((theta > 1e-9) & on)
    left = np.flatnonzero((theta < -1e-9) & on)
    if h <= 10 * tolerance or not len(right):
        return {"h": h, "g": 0.0, "h_over_g": 0.0, "furrow_closed": 0.0}
    lip_r = right[np.argmin(theta[right])]
    lip_l = left[np.argmax(theta[left])] if len(left) else None
    p_r = x[lip_r, :2]
    p_l = x[lip_l, :2] if lip_l is not None else p_r * np.array([-1.0, 1.0])
    g = float(np.linalg.norm(p_r - p_l))
    flank = (theta > 1e-9) & (theta < theta[lip_r])
    closed = bool(np.any(x[flank, 0] <= 1e-9))
    if lip_l is not None:
        closed |= bool(np.any(x[(theta < -1e-9) & (theta > theta[lip_l]), 0] >= -1e-9))
    return {"h": h, "g": g, "h_over_g": h / g if g > 0 else 0.0, "furrow_closed": float(closed)}


def section_area(theta: np.ndarray, x: np.ndarray, half: bool) -> float:
    """Area enclosed by a section curve (a half curve is closed along the mirror plane)."""
    px, py = x[:, 0], x[:, 1]
    area = 0.5 * abs(np.dot(px, np.roll(py, -1)) - np.dot(py, np.roll(px, -1)))
    return 2 * area if half else area


# --------------------------------------------------------------------- the registry
@observable("omega_ac")
def _omega_ac(sim):
    return float(sim.active.omega_ac.value)


@observable("omega_el")
def _omega_el(sim):
    return float(sim.active.omega_el.value)


@observable("yolk_volume")
def _yolk_volume(sim):
    return sim.yolk.volume() if sim.yolk else float("nan")


@observable("yolk_volume_target")
def _yolk_target(sim):
    return sim.yolk.target if sim.yolk else float("nan")


@observable("yolk_volume_error")
def _yolk_error(sim):
    return (sim.yolk.volume() - sim.yolk.target) / sim.yolk.target if sim.yolk else float("nan")


@observable("yolk_pressure")
def _yolk_pressure(sim):
    return sim.yolk.pressure(float(sim.yolk.multiplier.value)) if sim.yolk else float("nan")


@observable("newton_iterations")
def _iterations(sim):
    return sim.last_record.iterations


@observable("residual")
def _residual(sim):
    return sim.last_record.residuals[-1] if sim.last_record.residuals else float("nan")


@observable("min_det_F")
def _min_det_f(sim):
    return sim.quadrature_min(sim.det_F)


@observable("min_det_Fe")
def _min_det_fe(sim):
    return sim.quadrature_min(sim.det_Fe)


@observable("pin_reaction")
def _pin_reaction(sim):
    r = sim.problem.pin_residual
    local = float(np.max(np.abs(r))) if r is not None and len(r) else 0.0
    return sim.comm.allreduce(local, op=MPI.MAX) * sim.scene.material.E


@observable("ap_length")
def _ap_length(sim):
    if sim.scene.geometry.dimension == 2:
        return float("nan")
    z = sim.apical.X[:, 2] + sim.apical.displacement()[:, 2]
    return 2 * z.max() if sim.scene.geometry.symmetry == "quarter" else z.max() - z.min()


@observable("contact_held")
def _held(sim):
    return sim.contact.counts()[0] if sim.contact else 0


@observable("contact_free")
def _free(sim):
    return sim.contact.counts()[1] if sim.contact else 0


@observable("active_set_changes")
def _changes(sim):
    return sim.contact.changes_in_step if sim.contact else 0


@observable("contact_reaction_total")
def _reaction_total(sim):
    """Sum of the obstacles' normal reactions on the held apical nodes (pN)."""
    if not sim.contact:
        return 0.0
    return sim.comm.allreduce(float(np.sum(sim.contact.reaction[sim.contact.status >= 0]))) * sim.scene.material.E


@observable("max_penetration")
def _penetration(sim):
    return sim.contact.max_penetration(sim.u) if sim.contact else float("nan")


def _section_observables(sim) -> dict[str, float]:
    geo = sim.scene.geometry
    theta, x = sim.apical.section(sim.scene.output.cross_section_z, geo.length / 2, geo.dimension)
    return furrow_shape(theta, x, sim.membrane, sim.scene.vitelline.tolerance)


for _name in ("h", "g", "h_over_g", "furrow_closed"):
    observable(_name)(lambda sim, _name=_name: sim.cached("section", _section_observables)[_name])


def yolk_sections(sim) -> dict[str, float]:
    """Yolk areas and axial positions at the material sections of ``output.yolk_sections``."""
    geo = sim.scene.geometry
    out: dict[str, float] = {}
    if geo.dimension == 2:
        theta, x = sim.basal.section(0.0, 0.0, 2)
        out["yolk_area"] = section_area(theta, x, geo.symmetry != "full")
        return out
    for s in sim.scene.output.yolk_sections:
        theta, x = sim.basal.section(s, geo.length / 2, 3)
        out[f"yolk_area_{s:g}"] = section_area(theta, x, geo.symmetry != "full")
        out[f"section_z_{s:g}"] = float(np.mean(x[:, 2]) + geo.length / 2)
    return out


def evaluate(sim) -> dict[str, float]:
    """All registered observables, then the yolk sections, in a stable column order."""
    row = {name: fn(sim) for name, fn in OBSERVABLES.items()}
    row.update(yolk_sections(sim))
    return row
