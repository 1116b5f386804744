"""Checkpoint: what a run needs to go on from its last converged step, in ``checkpoint.h5``.

Owns the file format and the move between a model's distributed state and it. The state
is the solver's (:class:`~vfurrow_fenicsx.solver.stepping.SolverState`: the displacement, the
constraint multipliers, the contact active set) made independent of the rank count, the
load stepper's (tau, the next step size, the successive cuts) and the run's (the
observables rows so far, the observables' run state, the failed attempts and the wall
time up to the step). One HDF5 file, written by rank 0 from gathered arrays after every
converged step, to a temporary file that is then renamed over the old one (a reader, or a
run killed while writing, sees the previous checkpoint or the new one, never half of one):

    attributes   format, version, step, tau, dtau, cuts, nominal (tau_end / steps),
                 failed_attempts (run.json's count), elapsed (s), mpi_size, dofs
    nodes        (N,) int64: the mesh file's node index of every displacement node
                 (``mesh.geometry.input_global_indices``), ascending
    x            (N, gdim): their reference coordinates (checked on restore)
    u            (N, gdim): the displacement
    multipliers  (m,): the constraints' unknowns (the scaled yolk pressure; m = 0 without yolk)
    contact/     nodes (M,) int64, status (M,) int64, reaction (M,): each apical node's
                 obstacle (-1 free) and normal reaction (energy units), when the scene has contact
    rows         JSON text: the observables rows (observables.csv, exactly)
    run_state    JSON text: what the observables keep across steps (closure_tau)

Nodes are keyed by the mesh file's index, so a checkpoint written on N ranks restores on
any number of ranks.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mpi4py import MPI

from ..solver.stepping import SolverState
from .collective import read_on_rank0

logger = logging.getLogger(__name__)

NAME = "checkpoint.h5"
FORMAT = "vfurrow_fenicsx checkpoint"
VERSION = 1


class CheckpointError(RuntimeError):
    """A checkpoint that is missing, unreadable or not of this model."""


@dataclass
class Checkpoint:
    """The state of a run after one converged step (on rank 0: every node; gathered)."""

    step: int
    tau: float
    dtau: float
    cuts: int
    nominal: float
    failed_attempts: int
    elapsed: float
    mpi_size: int
    dofs: int
    nodes: np.ndarray
    x: np.ndarray
    u: np.ndarray
    multipliers: np.ndarray
    rows: list[dict[str, Any]]
    run_state: dict[str, Any]
    contact: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # nodes, status, reaction


def _gather_sorted(comm, keys: np.ndarray, *values: np.ndarray):
    """Owned (key, values...) of every rank on rank 0, sorted by key (None elsewhere)."""
    parts = comm.gather((keys, *values), root=0)
    if comm.rank != 0:
        return None
    keys = np.concatenate([p[0] for p in parts])
    order = np.argsort(keys, kind="stable")
    return (keys[order], *[np.concatenate([p[i] for p in parts])[order] for i in range(1, len(values) + 1)])


def capture(sim, stepper, rows: list[dict[str, Any]], run_state: dict[str, Any], failed_attempts: int,
            elapsed: float) -> Checkpoint | None:
    """The model's state after a converged step (collective); the checkpoint on rank 0, None elsewhere."""
    comm, V = sim.comm, sim.V
    n, bs = V.dofmap.index_map.size_local, V.dofmap.index_map_bs
    state = SolverState.save(sim.problem, stepper.tau)
    keys = sim.body.node_inputs(V)
    x = V.tabulate_dof_coordinates()[:n, :bs]
    nodal = _gather_sorted(comm, keys[:n], x, state.u.reshape(-1, bs)[:n])
    contact = None
    if sim.contact is not None:
        status, reaction = state.reduction
        contact = _gather_sorted(comm, keys[sim.contact.nodes], status.astype(np.int64), reaction)
    if comm.rank != 0:
        return None
    return Checkpoint(len(rows), float(stepper.tau), float(stepper.dtau), int(stepper.cuts), float(stepper.nominal),
                      int(failed_attempts), float(elapsed), comm.size, int(sim.dofs), nodal[0], nodal[1], nodal[2],
                      np.array(state.multipliers, dtype=float), [dict(r) for r in rows], dict(run_state), contact)


def _plain(value):
    """numpy scalars as Python numbers for JSON (an int stays an int)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} in a checkpoint's rows")


def write(path: Path, ckpt: Checkpoint) -> None:
    """Write a checkpoint (rank 0): to a temporary file, then renamed over ``path``."""
    import h5py

    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with h5py.File(tmp, "w") as f:
        f.attrs.update(format=FORMAT, version=VERSION, step=ckpt.step, tau=ckpt.tau, dtau=ckpt.dtau, cuts=ckpt.cuts,
                       nominal=ckpt.nominal, failed_attempts=ckpt.failed_attempts, elapsed=ckpt.elapsed,
                       mpi_size=ckpt.mpi_size, dofs=ckpt.dofs)
        f["nodes"], f["x"], f["u"], f["multipliers"] = ckpt.nodes, ckpt.x, ckpt.u, ckpt.multipliers
        if ckpt.contact is not None:
            g = f.create_group("contact")
            g["nodes"], g["status"], g["reaction"] = ckpt.contact
        f["rows"] = json.dumps(ckpt.rows, default=_plain)  # NaN and inf as JSON's NaN and Infinity: read back exactly
        f["run_state"] = json.dumps(ckpt.run_state, default=_plain)
    os.replace(tmp, path)


def save(folder: Path, sim, stepper, rows, run_state, failed_attempts: int, elapsed: float) -> None:
    """Capture and write ``folder/checkpoint.h5`` (collective; rank 0 writes)."""
    ckpt = capture(sim, stepper, rows, run_state, failed_attempts, elapsed)
    if ckpt is not None:
        write(Path(folder) / NAME, ckpt)
        logger.debug("checkpoint: step %d, tau %.6g, next step %.4g -> %s", ckpt.step, ckpt.tau, ckpt.dtau, folder)


def read(path: Path) -> Checkpoint:
    """Read a checkpoint file; :class:`CheckpointError` if it is missing or not one."""
    import h5py

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no {path.name} in {path.parent} (the run converged no step, or predates checkpoints)")
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs
            if a.get("format") != FORMAT:
                raise CheckpointError(f"{path}: not a {FORMAT} file")
            if int(a["version"]) != VERSION:
                raise CheckpointError(f"{path}: checkpoint version {int(a['version'])}, this code reads {VERSION}")
            contact = None
            if "contact" in f:
                g = f["contact"]
                contact = (g["nodes"][()], g["status"][()], g["reaction"][()])
            return Checkpoint(int(a["step"]), float(a["tau"]), float(a["dtau"]), int(a["cuts"]), float(a["nominal"]),
                              int(a["failed_attempts"]), float(a["elapsed"]), int(a["mpi_size"]), int(a["dofs"]),
                              f["nodes"][()], f["x"][()], f["u"][()], f["multipliers"][()],
                              json.loads(f["rows"].asstr()[()]), json.loads(f["run_state"].asstr()[()]), contact)
    except CheckpointError:
        raise
    except (OSError, KeyError, ValueError) as err:
        raise CheckpointError(f"{path}: unreadable checkpoint ({err})") from None


def load(folder: Path, comm) -> Checkpoint:
    """Read ``folder/checkpoint.h5`` on rank 0 and give it to every rank (collective; the
    same :class:`CheckpointError` on every rank)."""
    return read_on_rank0(comm, lambda: read(Path(folder) / NAME), CheckpointError, CheckpointError)


def _lookup(keys: np.ndarray, wanted: np.ndarray) -> tuple[np.ndarray, bool]:
    """Positions of ``wanted`` in the ascending ``keys``, and whether every one was found."""
    idx = np.clip(np.searchsorted(keys, wanted), 0, max(len(keys) - 1, 0))
    found = len(keys) > 0 and bool(np.all(keys[idx] == wanted)) if len(wanted) else True
    return idx, found


def restore(ckpt: Checkpoint, sim) -> None:
    """Put a checkpoint's state into a freshly built model of the same scene (collective):
    the displacement (owned and ghost nodes), the multipliers and the contact active set (the
    observables' run state is ``ckpt.run_state``, for the run's observer).
    :class:`CheckpointError` if the mesh is not the one it was written for."""
    comm, V = sim.comm, sim.V
    bs = V.dofmap.index_map_bs
    keys = sim.body.node_inputs(V)
    n_global = V.dofmap.index_map.size_global
    idx, ok = _lookup(ckpt.nodes, keys)
    problem = None
    if ok and len(ckpt.nodes) == n_global and ckpt.u.shape[1] == bs:
        x = V.tabulate_dof_coordinates()[:, :bs]
        scale = max(1.0, float(np.max(np.abs(ckpt.x)))) if len(ckpt.x) else 1.0
        ok = bool(np.max(np.abs(ckpt.x[idx] - x), initial=0.0) <= 1e-9 * scale)
    else:
        ok, problem = False, f"{len(ckpt.nodes)} nodes of dimension {ckpt.u.shape[1]}, the mesh has {n_global} of {bs}"
    reduction = None
    if ok and sim.contact is not None:
        if ckpt.contact is None:
            ok, problem = False, "no contact state, the scene has contact"
        else:
            c_nodes, status, reaction = ckpt.contact
            cidx, ok = _lookup(c_nodes, keys[sim.contact.nodes])
            if ok:
                reduction = (status[cidx].astype(sim.contact.status.dtype), reaction[cidx].astype(float))
    elif ok and ckpt.contact is not None:
        ok, problem = False, "a contact state, the scene has no contact"
    if ok and len(ckpt.multipliers) != len(sim.problem.constraints):
        ok, problem = False, f"{len(ckpt.multipliers)} multipliers, the model has {len(sim.problem.constraints)}"
    if not comm.allreduce(ok, op=MPI.LAND):
        problem = comm.allreduce([problem] if problem else [], op=MPI.SUM)
        raise CheckpointError(f"{NAME} was written for another mesh or model"
                              + (f" ({problem[0]})" if problem else " (the node coordinates differ)"))
    u = ckpt.u[idx].reshape(-1)
    SolverState(ckpt.tau, u, [float(m) for m in ckpt.multipliers], reduction).restore(sim.problem)
    sim.u.x.scatter_forward()
    sim.apply_tau(ckpt.tau)


class Checkpointer:
    """The step observer that writes ``checkpoint.h5`` after every converged step (last of all,
    so that a checkpoint holds only steps already written)."""

    def __init__(self, folder: Path, sim, stepper, writer, observables, elapsed):
        self.folder, self.sim, self.stepper = Path(folder), sim, stepper
        self.writer, self.observables, self.elapsed = writer, observables, elapsed

    def on_step(self, step) -> None:
        save(self.folder, self.sim, self.stepper, self.writer.rows, self.observables.state,
             len(self.writer.record["failed_attempts"]), self.elapsed())
