"""Benchmark: past the full body's saddle, the stable furrow it would take instead.

    .venv/bin/python bench/branch_switch.py                          # mesh.size 10, switch at tau 1.0
    .venv/bin/python bench/branch_switch.py --size 20 --tau-switch 1.1 --push 30
    .venv/bin/python bench/branch_switch.py --config configs/cross_section_2d.yaml --size default --push 5

Steps the full body (by default the 3D ``configs/alpha4.yaml`` at alpha 1, exponential wedge, apical self-contact:
bench/bifurcation.py's scene) on one rank to ``--tau-switch`` in steps of ``--dtau``, where its
symmetric furrow is a saddle (``negative_directions`` > 0, bench/bifurcation.py). There it takes the
eigenvalues nearest zero of the bordered Newton matrix [K B; B^T D] (scipy ``eigsh``, shift-invert),
each mode's left-right antisymmetric share (the mirror x -> -x, nodes matched), and pushes the
state along the most negative antisymmetric mode by ``--push`` um (its largest nodal move) and
lets Newton converge at the same tau (branch switching: Newton from the saddle itself stays on it).
The state it converges to, and every step after it to ``--tau-end``, is printed beside the
symmetric path's at the same tau (continued from the saddle without the push): the negative
directions (0: a stable equilibrium), the antisymmetric share of the displacement, h and g
(docs/model.md section 10: at the ventral midline), and the furrow's tip at the observed
cross-section (the apical node there nearest the body's axis: its sideways offset x and its
distance from the axis), and the energy W: the elastic and active forces' energy the solve
minimises at the yolk's constant volume (``Simulation.energy`` times E, in pJ = Pa um^3 x 1e-6;
the contact's penalties and the rotation hold's spring aside, which are zero or nearly so at these
states), so that the tilted and the symmetric furrow at one tau compare by it. Results are
recorded in bench/README.md (section 13a, fifth and sixth addenda).
"""

from __future__ import annotations

# first, as bench/newton_iteration.py says why: it orders MPI ahead of the dolfinx bindings
import dolfinx_solver  # noqa: F401

# isort: split
import argparse
import dataclasses
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from common import CONFIGS, header
from dolfinx import fem
from mpi4py import MPI
from scipy.spatial import cKDTree

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.observables import OBSERVABLES, ObservedStep
from vfurrow_fenicsx.solver.errors import ModelLimit, SolverDivergedError

SCENE = ["active.alpha=1", "active.wedge=exponential", "self_contact.surfaces=apical", "geometry.symmetry=full"]


class Mirror:
    """The left-right mirror x -> -x of the displacement dofs (serial: every node owned)."""

    def __init__(self, sim: Simulation):
        V = sim.u.function_space
        self.bs = V.dofmap.index_map_bs
        self.n = sim.problem.n_owned
        self.X = V.tabulate_dof_coordinates()[: self.n // self.bs, : self.bs]
        self.flip = np.array([-1.0, 1.0, 1.0][: self.bs])
        dist, self.image = cKDTree(self.X).query(self.X * self.flip)
        assert dist.max() < 1e-6, "the mesh is not mirror-symmetric"

    def antisymmetric_share(self, v: np.ndarray) -> float:
        v = v[: self.n].reshape(-1, self.bs)
        mv = v[self.image] * self.flip
        a, s = np.sum((v - mv) ** 2), np.sum((v + mv) ** 2)
        return float(a / (a + s))


def modes(sim: Simulation, k: int):
    """The k eigenpairs of the bordered Newton matrix nearest zero at the current fields (a new
    factorisation there), ascending."""
    p = sim.problem
    p.linearise()
    ai, aj, av = p.Kr.getValuesCSR()
    n = p.Kr.getSize()[0]
    K = sp.csr_matrix((av, aj, ai), shape=(n, n))
    if p.borders_r:
        B = sp.csr_matrix(np.array([b.getArray(readonly=True) for b in p.borders_r]).T)
        K = sp.bmat([[K, B], [B.T, sp.diags(p.diagonals)]])
    A = (0.5 * (K + K.T)).tocsc()
    w, V = sla.eigsh(A, k=k, sigma=-1e-6, which="LM")
    order = np.argsort(w)
    return w[order], V[:, order]


def tip(sim: Simulation, mirror: Mirror) -> tuple[float, float]:
    """The furrow's tip at the observed cross-section: the apical node in its axial band nearest the
    body's axis, as (sideways offset x, distance from the axis), um."""
    X = mirror.X
    x = X + sim.u.x.array[: mirror.n].reshape(-1, mirror.bs)
    r0 = np.hypot(X[:, 0], X[:, 1])
    band = np.ones(len(X), dtype=bool)  # 2D: the ring is the section
    if mirror.bs == 3:
        z_obs = sim.scene.output.cross_section_z - 0.5 * sim.scene.geometry.length
        band = np.abs(X[:, 2] - z_obs) < 0.6 * (sim.scene.mesh.size or sim.scene.mesh.size_axial)
    apical = band & (r0 > r0[band].max() - 1e-3 * sim.scene.geometry.thickness)
    nodes = np.flatnonzero(apical)
    r = np.hypot(x[nodes, 0], x[nodes, 1])
    i = nodes[int(np.argmin(r))]
    return float(x[i, 0]), float(r.min())


_ENERGY: dict[int, fem.Form] = {}


def energy(sim) -> float:
    """pJ: the elastic and active forces' energy of the current state (Simulation.energy is per E,
    in um^3; times E in Pa, 1e-6 to pJ), summed over the ranks."""
    form = _ENERGY.setdefault(id(sim), fem.form(sim.energy))
    local = fem.assemble_scalar(form)
    return sim.comm.allreduce(local) * sim.scene.material.E * 1e-6


def state(sim, mirror, tau, rec) -> str:
    step = ObservedStep(sim, tau, rec)
    h, g = OBSERVABLES["h"](step), OBSERVABLES["g"](step)
    off, axis = tip(sim, mirror)
    share = mirror.antisymmetric_share(sim.u.x.array)
    return (f"{rec.negative_directions:4d} {share:9.3f} {h:8.3f} {g:8.3f} {off:+8.2f} {axis:7.2f} "
            f"{rec.iterations:3d} {energy(sim):12.6f}")


def path(sim, mirror, tau0: float, tau_end: float, dtau: float) -> dict[float, str]:
    """Step from tau0 (the current state) to tau_end on the grid of dtau, cutting failed steps as a
    run does: the state at each converged tau, as :func:`state` prints it (the steps it reached)."""
    states = {}

    def on_step(tau, rec):
        states[round(tau, 6)] = state(sim, mirror, tau, rec)

    stepper = dataclasses.replace(sim.stepper(on_step), tau_end=tau_end, steps=max(1, round(tau_end / dtau)))
    try:
        stepper.run(tau0=tau0, dtau=dtau)
    except (SolverDivergedError, ModelLimit) as err:
        states["end"] = f"stopped at tau {stepper.tau:.4f}: {str(err)[:120]}"
    return states


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(CONFIGS / "alpha4.yaml"))
    ap.add_argument("--size", default="10", help="mesh.size (um), or 'default' (the default preset's mesh)")
    ap.add_argument("--tau-switch", type=float, default=1.0)
    ap.add_argument("--push", type=float, default=10.0, help="the push's largest nodal move (um)")
    ap.add_argument("--dtau", type=float, default=0.05)
    ap.add_argument("--tau-end", type=float, default=1.9)
    ap.add_argument("--modes", type=int, default=12)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    overrides = SCENE + ([] if args.size == "default" else [f"mesh.size={args.size}"]) + args.overrides
    print(header("branch_switch", "one rank"))
    print(f"scene {args.config} {' '.join(overrides)}; to tau {args.tau_switch} in steps of {args.dtau}, "
          f"push {args.push} um, then to {args.tau_end}")
    t0 = time.perf_counter()
    sim = Simulation(load_scene(args.config, overrides), MPI.COMM_SELF)
    mirror = Mirror(sim)
    head = "  tau    | neg  antisym        h        g    tip x  tip r  its       W (pJ)"
    print(f"{sim.dofs} dofs\n\nthe symmetric path\n{head}")
    before = path(sim, mirror, 0.0, args.tau_switch, args.dtau)
    if "end" in before:
        raise SystemExit(f"the symmetric path {before['end']}")
    for tau, line in before.items():
        print(f"  {tau:.4f} | {line}")
    saddle_u = sim.u.x.array.copy()
    saddle_l = [float(c.multiplier.value) for c in sim.problem.constraints]
    w, V = modes(sim, args.modes)
    shares = [mirror.antisymmetric_share(V[:, i]) for i in range(len(w))]
    print(f"\nat tau {args.tau_switch}: eigenvalues nearest zero (antisymmetric share):")
    print("  " + ", ".join(f"{e:+.3e} ({s:.2f})" for e, s in zip(w, shares)))
    unstable = [i for i in range(len(w)) if w[i] < 0 and shares[i] > 0.5]
    if not unstable:
        raise SystemExit("no negative antisymmetric mode among them: not a symmetry-breaking saddle")
    mode = V[: mirror.n, unstable[0]]
    mode = mode / np.abs(mode).max()
    symmetric = path(sim, mirror, args.tau_switch, args.tau_end, args.dtau)  # on from the saddle
    sim.u.x.array[:] = saddle_u
    for c, value in zip(sim.problem.constraints, saddle_l):
        c.multiplier.value = value
    sim.apply_tau(args.tau_switch)
    sim.u.x.array[: mirror.n] += args.push * mode
    sim.u.x.scatter_forward()
    rec = sim.solve_step()
    print(f"\npushed {args.push} um along the {w[unstable[0]]:+.3e} mode and converged at the same tau "
          f"({'converged' if rec.converged else 'FAILED'}); then on, beside the symmetric path")
    print(f"{head}   | the symmetric path: neg antisym h g tip x tip r its W")
    print(f"  {args.tau_switch:.4f} | {state(sim, mirror, args.tau_switch, rec)}")
    if rec.converged:
        switched = path(sim, mirror, args.tau_switch, args.tau_end, args.dtau)
        for tau in sorted({*switched, *symmetric} - {"end"}):
            print(f"  {tau:.4f} | {switched.get(tau, '-'):61s}   | {symmetric.get(tau, '-')}")
        print(f"  switched: {switched.get('end', 'reached tau_end')}; symmetric: {symmetric.get('end', 'reached tau_end')}")
    print(f"\nwall {time.perf_counter() - t0:.0f} s")
    sim.destroy()


if __name__ == "__main__":
    main()
