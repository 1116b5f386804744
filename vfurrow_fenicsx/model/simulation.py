"""Simulation: a scene assembled into forms and fields, and one load step of it.

Owns the assembly of the model from a :class:`~vfurrow_fenicsx.config.Scene` (body,
active strain, material, active forces, yolk, boundary conditions, contact, the SNES problem) and what
the stepping asks of it: the det Fa limit check before a step, one load step (with its
active-set sweeps), the output fields after it, and minima over the quadrature points.
Nothing here is global: every object hangs off one :class:`Simulation`. The run (its
folder, its record, the observers of each step) is ``runs.runner``'s; the simulation does
not know it.

The energy is divided by E (``material.E`` only scales stresses and reactions), so the
Newton tolerances are in um^2 and the deformed shape is independent of E by
construction, as the paper observes (section 3.3).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import logging
import math
import time

import basix
import numpy as np
import ufl
from dolfinx import fem, la
from dolfinx import mesh as dmesh
from mpi4py import MPI

from ..config import ConfigError, Scene
from ..solver.bordered import EquilibriumProblem, StepRecord
from ..solver.stepping import LoadStepper
from .activation import ActivationFields
from .active import ActiveStrain, ActiveStrainLimitError, Schedule, circumferential_frame
from .body import Body, load_body
from .contact import ContactConstraints, PenaltyContact
from .forces import ActiveForces
from .geometry import APICAL, BASAL, SYMMETRY_X, SYMMETRY_Z, MeshGenerationError, furrow_angle, rigid_pins, rotation_hold_point
from .material import Gent, Material, NeoHookean, elastic_energy_parts, reduced_rule
from .pressure import CarriedPressure
from .probes import SurfaceProbe
from .rotation_hold import RotationHold
from .sections import NOT_TRUNK
from .self_contact import SelfContact
from .vitelline import MirrorPlane, membrane_for
from .yolk import YolkConstraint

logger = logging.getLogger(__name__)


class Simulation:
    """The model of one scene on one communicator."""

    def __init__(self, scene: Scene, comm: MPI.Comm = MPI.COMM_WORLD):
        self.scene, self.comm = scene, comm
        geo, msh = scene.geometry, scene.mesh
        t0 = time.perf_counter()
        self.body: Body = load_body(geo, msh, comm, scene.varying_fields)
        mesh = self.body.mesh
        self.mesh = mesh
        d = geo.dimension
        deg = msh.degree
        qdeg = msh.quadrature_degree or 2 * deg
        self.V = fem.functionspace(mesh, ("Lagrange", deg, (d,)))
        self.u = fem.Function(self.V, name="displacement")
        v, du = ufl.TestFunction(self.V), ufl.TrialFunction(self.V)
        dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": qdeg})
        self.ds = ufl.Measure("ds", domain=mesh, subdomain_data=self.body.facet_tags)

        self.schedule = Schedule(*scene.active.rates)
        self.tau = 0.0
        e_t, e_n = circumferential_frame(mesh, self.body.normal)
        fields = scene.activation.fields()
        self.activation = ActivationFields(mesh, geo, fields) if fields else None
        self.active = ActiveStrain(mesh, self.body.xi, e_t, e_n, self.body.chi_meso, self.body.chi_ecto,
                                   scene.active.wedge, scene.active.ectoderm, scene.active.shortening, scene.active.frame,
                                   self.activation, scene.active.rates)
        E, nu = scene.material.E, scene.material.nu
        mu, lmbda = NeoHookean.lame(E, nu)
        # energy / E: the Lame constants enter divided by E (see the module docstring)
        mat = scene.material
        self.material: Material = (
            Gent(fem.Constant(mesh, mu / E), fem.Constant(mesh, lmbda / E), fem.Constant(mesh, mat.jm))
            if mat.model == "gent" else NeoHookean(fem.Constant(mesh, mu / E), fem.Constant(mesh, lmbda / E)))
        I = ufl.Identity(d)
        F = I + ufl.grad(self.u)
        self.Fe = F * self.active.tensor(inverse=True)
        energy, volumetric = elastic_energy_parts(self.material, self.Fe, self.active.det(), dx, deg, mat.volumetric)
        # the active forces and the passive basal cortex, per E as the rest of the energy
        self.forces = ActiveForces(mesh, geo, scene.forces, E, mat.basal_tension, self.body.chi_meso,
                                   self.body.chi_ecto, e_n)
        facets = {"quadrature_degree": qdeg}
        work = self.forces.energy(F, dx, self.ds(APICAL, metadata=facets), self.ds(BASAL, metadata=facets))
        if work is not None:
            energy = energy + work
        # the elastic and the forces' energy over E (the yolk's constraint aside)
        self.energy = energy if volumetric is None else energy + volumetric
        residual = ufl.derivative(energy, self.u, v)
        jacobian = ufl.derivative(residual, self.u, du)
        # the reduced rule's volumetric part: its Newton matrix from the pressure Newton carries
        self.pressure, volumetric_jacobian = None, None
        if volumetric is not None:
            self.pressure = CarriedPressure(self.u, self.material.lmbda, self.Fe, self.active.det(), reduced_rule(dx, deg))
            residual = residual + ufl.derivative(volumetric, self.u, v)
            volumetric_jacobian = self.pressure.hessian(v, du)

        self.yolk: YolkConstraint | None = None
        constraints = []
        if scene.yolk.enabled:
            y = scene.yolk
            self.yolk = YolkConstraint(self.u, self.ds(BASAL), E, geo.thickness, y.method, y.penalty,
                                       y.volume_fraction, 2 * deg + 1)
            residual = residual + self.yolk.residual_term()
            jacobian = jacobian + ufl.derivative(self.yolk.residual_term(), self.u, du)
            constraints.append(self.yolk)
        bcs, pin_dofs = self._boundary_conditions()
        self.membrane = None  # the vitelline obstacle, set by _contact when the scene has one
        self._dg_fields: list[tuple[fem.Function, fem.Expression]] = []  # made by output_fields
        self._contact_fields: list[fem.Function] = []
        self.apical = SurfaceProbe(self.u, self.body, "apical")
        self._activation_totals: dict[str, fem.Form] = {}  # activation_total's forms, compiled when first asked
        self.basal = SurfaceProbe(self.u, self.body, "basal")
        self._check_sections()
        self.contact = self._contact(bcs)
        surfaces = scene.self_contact_surfaces
        self.self_contact = (SelfContact(self, bcs, surfaces, scene.self_contact.penalty, scene.self_contact.depth,
                                         scene.self_contact.clearance, scene.self_contact.shape,
                                         scene.self_contact.edges)
                             if surfaces else None)
        held = rotation_hold_point(geo, scene.vitelline.surface if scene.vitelline.enabled else None)
        self.rotation_hold = RotationHold(self.V, *held, geo.thickness, scene.mesh.size) if held else None
        terms = [term for term in (self.self_contact, self.rotation_hold) if term]
        jacobians = [jacobian] if volumetric_jacobian is None else [jacobian, volumetric_jacobian]
        self.problem = EquilibriumProblem(self.u, residual, jacobians, bcs, constraints,
                                          scene.solver.petsc_options, reduction=self.contact,
                                          terms=terms,
                                          states=[self.pressure] if self.pressure else [])
        self.problem.set_pins(pin_dofs)
        self.stiffness_scale, self.absolute_tolerance = self._absolute_tolerance()

        # derived quantities at quadrature points and for output
        self.det_F = ufl.det(F)
        self.det_Fe = ufl.det(self.Fe)
        self.det_Fa = self.active.det()
        self.thickness_stretch = self.active.thickness_stretch()
        self.quadrature_points = basix.make_quadrature(mesh.basix_cell(), qdeg)[0]  # the volume rule's points
        # the displacement's nodes in the reference cell (Q1: its corners): where the solution is
        # drawn, so det F there says whether a viewer shows the cell inverted
        self.node_points = self.V.element.interpolation_points
        self._expr_cache: dict[tuple[int, str], fem.Expression] = {}
        self.setup_time = time.perf_counter() - t0

    # ------------------------------------------------------------------ set-up pieces
    def _absolute_tolerance(self) -> tuple[float, float]:
        """(the stiffness scale, SNES's atol): the residual of a unit displacement of the stiffest
        dof at u = 0, and ``solver.atol_displacement`` times it unless the scene sets ``snes_atol``.
        At u = 0 always, so a resumed run has the tolerance of the run it goes on with. The
        residual's round-off floor grows with that stiffness (lambda / E as nu -> 0.5, the penalty
        membrane's springs, elongated cells), so a fixed atol stalls stiff scenes that have
        converged. The yolk penalty is not in it: it enters the bordered system as the compliance
        D of the pressure row, never as a stiffness of the displacement rows."""
        scale = self.problem.stiffness_scale()
        if isinstance(self.contact, PenaltyContact):
            scale = max(scale, self.contact.largest_spring())
        given = self.scene.solver.petsc_options.get("snes_atol")
        atol = float(given) if given is not None else self.scene.solver.atol_displacement * scale
        self.problem.set_absolute_tolerance(atol)
        return scale, atol

    def _check_sections(self) -> None:
        """Every section the scene observes lies in both surfaces' trunks, before any step (the
        scene's own check knows the apical trunk only, from geometry.cap_length: the basal one
        is shorter where the outline's normal tilts towards the poles)."""
        geo, out = self.scene.geometry, self.scene.output
        if geo.dimension != 3:
            return
        spans = [probe.trunk_span(geo.length / 2) for probe in (self.apical, self.basal)]
        start, end = max(s for s, _ in spans), min(e for _, e in spans)
        tol = 1e-9 * geo.length
        for key, s in out.sections():
            if not start - tol <= s <= end + tol:
                raise ConfigError(f"{key}: {s:g} um has no section on the basal surface, whose trunk spans "
                                  f"{start:.6g} to {end:.6g} um from the posterior pole on this body (the "
                                  f"outline's normal tilts towards the poles near the caps)")

    def _boundary_conditions(self):
        """Symmetry planes (normal displacement 0) and the minimal pin (geometry.rigid_pins)."""
        mesh, V = self.mesh, self.V
        tdim = mesh.topology.dim
        fdim = tdim - 1
        mesh.topology.create_connectivity(fdim, tdim)
        mesh.topology.create_connectivity(0, tdim)
        bcs, pin_dofs = [], []
        for tag, comp in ((SYMMETRY_X, 0), (SYMMETRY_Z, 2)):
            facets = self.body.facet_tags.find(tag)
            if self.comm.allreduce(len(facets)) == 0:
                continue
            dofs = fem.locate_dofs_topological(V.sub(comp), fdim, facets)
            bcs.append(fem.dirichletbc(0.0, dofs, V.sub(comp)))
        size = self.scene.mesh.size
        bs = V.dofmap.index_map_bs
        vit = self.scene.vitelline
        for point, comps in rigid_pins(self.scene.geometry, vit.surface if vit.enabled else None):
            p = np.array(point[: mesh.geometry.dim])
            vertices = dmesh.locate_entities(
                mesh, 0, lambda x, p=p: np.linalg.norm(x[: len(p)].T - p, axis=1) < 1e-6 * size)
            if self.comm.allreduce(len(vertices)) == 0:
                raise MeshGenerationError(f"pin point {point} is not a mesh vertex")
            for comp in comps:
                dofs = fem.locate_dofs_topological(V.sub(comp), 0, vertices)
                bcs.append(fem.dirichletbc(0.0, dofs, V.sub(comp)))
                owned = dofs[dofs < V.dofmap.index_map.size_local * bs]
                pin_dofs.extend(owned.tolist())
        return bcs, np.array(pin_dofs, dtype=np.int32)

    def _contact(self, bcs) -> ContactConstraints | None:
        """The apical contact constraints the scene asks for: membrane, furrow closure, or none."""
        scene, geo, vit = self.scene, self.scene.geometry, self.scene.vitelline
        if not scene.has_contact:
            return None
        closure = scene.has_closure
        V = self.V
        d, bs = geo.dimension, V.dofmap.index_map_bs
        nodes = self.apical.nodes  # owned apical displacement nodes
        X = V.tabulate_dof_coordinates()[nodes]
        membrane = None
        if vit.enabled:
            membrane = self.membrane = membrane_for(scene, self.apical.X)
        obstacles = [membrane] + ([MirrorPlane(0, d)] if closure else [])
        theta = np.degrees(np.abs(furrow_angle(self.scene.geometry, X[:, 0], X[:, 1])))
        # the pole caps are the nodes off the trunk's axial lines (the mesh's own structure: a
        # test of |z| against the cap border sorted the nodes on the border line by round-off)
        in_cap = self.body.node_structure(V)[nodes, 1] == NOT_TRUNK
        unilateral = (theta < vit.unilateral_half_angle) | (in_cap & vit.unilateral_caps)
        locked = np.zeros(len(self.u.x.array), bool)
        for bc in bcs:
            dofs = bc.dof_indices()[0]
            locked[dofs] = True
        locked = locked.reshape(-1, bs)[nodes]
        args = (V, nodes, obstacles, ~unilateral, locked, vit.tolerance, vit.max_sweeps)
        if vit.method == "penalty":
            # the pressure penalty * E * gap / thickness on the area each node carries, in the
            # energy's units (divided by E)
            contact = PenaltyContact(*args, stiffness=vit.penalty / geo.thickness * self.surface_weights("apical", nodes),
                                     step_solves=vit.penalty_step_solves)
        else:
            contact = ContactConstraints(*args)
        if membrane is not None:
            contact.hold_all_on(0, self.u)
        return contact

    def activation_total(self, name: str) -> float:
        """The active strain's total ``name`` (``ActiveStrain.totals``) at the current load and
        parameters: its integral over the modelled body's reference apical surface (collective;
        the form compiled once)."""
        forms = self._activation_totals
        if name not in forms:
            forms[name] = fem.form(self.active.totals()[name] * self.ds(APICAL))
        return self.comm.allreduce(float(fem.assemble_scalar(forms[name])), op=MPI.SUM)

    def probe(self, surface: str) -> SurfaceProbe:
        """The probe of the ``surface``, apical or basal."""
        return self.apical if surface == "apical" else self.basal

    def surface_weights(self, surface: str, nodes: np.ndarray) -> np.ndarray:
        """The reference area of the ``surface`` (apical or basal; 2D: length per unit depth) each
        of ``nodes`` carries: the integral of its shape function there (positive for Q1 and Q2)."""
        v = ufl.TestFunction(self.V)
        ones = ufl.as_vector([1.0] * self.scene.geometry.dimension)
        vec = fem.assemble_vector(fem.form(ufl.inner(ones, v) * self.ds(APICAL if surface == "apical" else BASAL)))
        vec.scatter_reverse(la.InsertMode.add)
        return vec.array.reshape(-1, self.V.dofmap.index_map_bs)[nodes, 0].copy()

    def stepper(self, on_step=lambda tau, rec: None, on_attempt=lambda tau, rec: None) -> LoadStepper:
        """The scene's load stepping of this model (``load.*``), calling back per step."""
        load = self.scene.load
        return LoadStepper(self, load.tau_end, load.steps, load.min_step, load.max_cuts, on_step, on_attempt,
                           predictor=load.predictor, stops=tuple(load.stops), branch=load.branch,
                           pushes=tuple(load.branch_pushes))

    def destroy(self) -> None:
        """Free the PETSc objects of the problem and the contact."""
        self.problem.destroy()
        if self.contact is not None:
            self.contact.destroy()

    def solve_step(self) -> StepRecord:
        """One load step (with contact: Newton and the active-set sweeps)."""
        return self.problem.solve() if self.contact is None else self.contact.solve_step(self.problem)

    def output_fields(self) -> list[fem.Function]:
        """DG0 fields written with the displacement (evaluated at cell midpoints)."""
        mesh, d = self.mesh, self.mesh.geometry.dim
        D0 = fem.functionspace(mesh, ("DG", 0))
        E = self.scene.material.E
        sigma = E * self.material.cauchy_stress(self.Fe)
        szz = E * self.material.cauchy_zz(self.Fe)
        s3 = sigma if d == 3 else ufl.as_matrix([[sigma[0, 0], sigma[0, 1], 0], [sigma[1, 0], sigma[1, 1], 0], [0, 0, szz]])
        dev = s3 - ufl.tr(s3) / 3 * ufl.Identity(3)
        x = ufl.SpatialCoordinate(mesh) + self.u
        r = ufl.sqrt(x[0] ** 2 + x[1] ** 2 + 1e-12)
        e_t = ufl.as_vector([-x[1] / r, x[0] / r] + ([0.0] if d == 3 else []))
        w_ac, w_el = self.active.omega_fields()
        exprs = {
            "omega_ac": w_ac, "omega_el": w_el,
            "von_mises": ufl.sqrt(1.5 * ufl.inner(dev, dev)),
            "sigma_circumferential": ufl.dot(e_t, sigma * e_t),
            "det_Fe": self.det_Fe,
        }
        for name in self.forces.acting:  # Pa um (tensions) or Pa (the lateral stress), at the cell midpoints
            exprs[name] = E * (self.forces.basal_tension() if name == "basal_tension" else self.forces.local(name))
        mid = D0.element.interpolation_points
        self._dg_fields = []
        region = fem.Function(D0, name="region")
        for tag in np.unique(self.body.cell_tags.values):
            region.x.array[D0.dofmap.list[self.body.cell_tags.find(tag), 0]] = tag
        region.x.scatter_forward()
        for name, e in exprs.items():
            f = fem.Function(D0, name=name)
            self._dg_fields.append((f, fem.Expression(e, mid)))
        self._contact_fields = []
        if self.contact is not None:
            Q = fem.functionspace(mesh, ("Lagrange", self.scene.mesh.degree))
            self._contact_fields = [fem.Function(Q, name=n) for n in ("contact_status", "contact_gap", "contact_reaction")]
        fields = self.activation.output_fields() if self.activation is not None else []
        return [self.u, region] + [f for f, _ in self._dg_fields] + self._contact_fields + fields + self.forces.output_fields()

    def update_output_fields(self) -> None:
        for f, expr in self._dg_fields:
            f.interpolate(expr)
        if self._contact_fields:
            # status: -1 not apical, 0 free, 1 held on the membrane, 2 on the mirror plane;
            # gap (um, > 0 outside); normal reaction of the obstacle on the node (pN; > 0
            # pushes, < 0 would pull: only bilateral nodes and penalty springs carry that)
            c = self.contact
            status, gap, reaction = self._contact_fields
            gap_now = c.gaps(self.u)
            values = (c.status + 1.0, gap_now, np.where(c.status >= 0, c.reaction * self.scene.material.E, 0.0))
            for f, v, empty in zip(self._contact_fields, values, (-1.0, np.nan, 0.0)):
                f.x.array[:] = empty
                f.x.array[c.nodes] = v
                f.x.scatter_forward()

    # ------------------------------------------------------------------ evaluation
    def quadrature_min(self, expr) -> float:
        """The least value of a UFL expression over the volume quadrature points (collective)."""
        return self._least(expr, "quadrature", self.quadrature_points)

    def node_min(self, expr) -> float:
        """The least value of a UFL expression over every cell's element nodes (collective): each
        cell evaluated at the reference nodes, so a node shared by cells counts once per cell."""
        return self._least(expr, "nodes", self.node_points)

    def _least(self, expr, where: str, points: np.ndarray) -> float:
        key = (id(expr), where)
        if key not in self._expr_cache:
            self._expr_cache[key] = fem.Expression(expr, points)
        n = self.mesh.topology.index_map(self.mesh.topology.dim).size_local
        values = self._expr_cache[key].eval(self.mesh, np.arange(n, dtype=np.int32))
        return self.comm.allreduce(float(values.min()) if values.size else math.inf, op=MPI.MIN)

    def apply_tau(self, tau: float) -> None:
        self.tau = tau  # the load the forms are at (a sensitivity that changes the schedule re-applies it)
        self.active.set_tau(self.schedule, tau)
        self.forces.set_tau(tau)

    def check_active_limit(self, tau: float) -> None:
        """det Fa > 0 at every quadrature point, before the step is tried; with the paper's
        shortening also its thickness stretch 1 - omega_el > 0 (its determinant stays 1)."""
        self.apply_tau(tau)
        w_ac, w_el = self.schedule.omegas(tau)
        for expr, what, reason in self._active_limits():
            m = self.quadrature_min(expr)
            if m <= 0:
                raise ActiveStrainLimitError(reason(m, tau, w_ac, w_el), what)

    def _active_limits(self):
        """(an expression that must stay positive, the limit's name, the reason when it does not) of
        the scene's active forms."""
        active = self.scene.active
        limits = []
        if active.shortening == "paper" and active.ectoderm:
            limits.append((self.thickness_stretch, "1 - omega_el <= 0 (the paper's shortening)", lambda m, tau, w_ac, w_el: (
                f"the ectoderm's thickness stretch 1 - omega_el = {m:.3g} <= 0 at tau = {tau:.4g} (omega_el = "
                f"{w_el:.4g}): the paper's shortening J_el(-omega_el) ends at omega_el = 1. This is the model's "
                "limit for active.shortening: paper, not a solver failure; use active.shortening: inverse, or end "
                "the run earlier (load.tau_end).")))
        limits.append((self.det_Fa, ActiveStrainLimitError.what, lambda m, tau, w_ac, w_el: (
            f"det Fa = {m:.3g} <= 0 at tau = {tau:.4g} (omega_ac = {w_ac:.4g}, omega_el = {w_el:.4g}): "
            f"the '{active.wedge}' wedge 1 + omega_ac xi turns negative at a quadrature point. "
            "This is the model's limit for this wedge, mesh.layers and quadrature, not a solver failure; "
            "use active.wedge: exponential, or end the run earlier (load.tau_end).")))
        return limits

    @property
    def dofs(self) -> int:
        return self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs + self.problem.n_extra
