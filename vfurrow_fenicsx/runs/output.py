"""Output: what a run leaves in its folder, written as the run goes.

Owns writing what a run leaves: ``solution.xdmf`` (+ ``.h5``: displacement, regions,
omega_ac, omega_el, von Mises and circumferential Cauchy stress, det Fe, the contact fields;
one grid per written step, time = tau, laid out by ``series``), ``solution_structure.npy``
(the mesh's node-line indices of the .h5's nodes, for sections drawn afterwards),
``observables.csv`` (one row per converged step, flushed at once), ``run.json`` (status,
scene, versions, sizes, timings, SNES histories; rewritten after every step, so a run that
dies leaves a truthful record) and ``run.log`` (the run's log messages, tracebacks
included). Rank 0 writes them all; the fields are gathered to it collectively (``series``).

The file names of a run folder and run.json's one writer and reader (``write_record``,
``read_record``) are ``files``' (standard library only, for the readers without the solver),
and are also importable from here; :class:`RunWriter` is the step observer that writes a
converged step (its row, its fields when due, its record) and holds the run's rows;
:func:`clear_earlier_run` removes what an earlier run left; :func:`versions` the stack's
versions for the record.

A resumed run (``runner``) reopens the folder: ``observables.csv`` rewritten with the
checkpoint's rows, then appended; ``run.log`` appended; the XDMF series cut back to the
checkpoint's tau (``series.truncate_series``) and continued in place when its mesh is this
run's (``series.same_mesh``, whatever the rank count), else in a new
``solution_resumed_<n>.xdmf`` with its own mesh.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import contextlib
import csv
import logging
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from .files import OBSERVABLES_CSV, PLOTS, RESUMED_SERIES, RUN_LOG, RUN_RECORD, SOLUTION, SOLUTION_STRUCTURE, write_record
from .files import RecordError as RecordError  # re-exported (as the next two): their home before ``files``
from .files import read_record as read_record
from .files import structure_name as structure_name
from .memory import peak_memory
from .series import FieldSeries


def clear_earlier_run(folder: Path, also: tuple[str, ...] = ()) -> None:
    """Remove what an earlier run left in ``folder`` (rank 0): the files of this layout, its
    figures and the names in ``also``, so that a new run's files never stand beside stale
    ones; files the layout does not name are left."""
    folder = Path(folder)
    xml = folder / SOLUTION
    # (.solution.xdmf.complete: the XML copy of the dolfinx-written series of earlier versions)
    names = [RUN_RECORD, OBSERVABLES_CSV, RUN_LOG, SOLUTION, xml.with_suffix(".h5").name, SOLUTION_STRUCTURE,
             f".{SOLUTION}.complete", *also]
    for path in [*(folder / n for n in names), *folder.glob(RESUMED_SERIES)]:
        path.unlink(missing_ok=True)
    shutil.rmtree(folder / PLOTS, ignore_errors=True)


def versions() -> dict[str, str]:
    """The stack's versions for run.json and ``version``: :func:`vfurrow_fenicsx.reading_versions`,
    then dolfinx, PETSc, MPI and the solver's other packages."""
    import dolfinx
    from mpi4py import MPI
    from petsc4py import PETSc

    from .. import package_version, reading_versions

    return {
        **reading_versions(),
        "dolfinx": dolfinx.__version__,
        "petsc": ".".join(map(str, PETSc.Sys.getVersion())),
        "mpi": MPI.Get_library_version().strip().splitlines()[0],
        **{
            module: package_version(module, distribution)
            for module, distribution in [
                ("scipy", "scipy"),
                ("gmsh", "gmsh"),
                ("basix", "fenics-basix"),
                ("ffcx", "fenics-ffcx"),
                ("ufl", "fenics-ufl"),
                ("mpi4py", "mpi4py"),
                ("petsc4py", "petsc4py"),
            ]
        },
    }


class RunWriter:
    """The output folder of one run, and the step observer that writes each converged step.

    Holds the run's record (``record``, written to run.json by :meth:`write_record`) and its
    rows (``rows``, one per converged step, as observables.csv has them).
    """

    def __init__(self, folder: Path, comm, mesh=None, fields: list | None = None, write_xdmf: bool = True,
                 xdmf_name: str = SOLUTION, append_xdmf: bool = False, append_log: bool = False,
                 every: int = 1, update_fields=None):
        """A resumed run goes on with its folder: ``append_xdmf`` goes on with the XDMF series
        (its mesh is already there), ``append_log`` appends to run.log. The fields are
        written every ``every`` steps and at the last, after ``update_fields()``; the fields of a
        step not written are kept (:meth:`write_unwritten`: a run that fails or is interrupted
        still leaves its last converged step's)."""
        self.folder, self.comm = Path(folder), comm
        if comm.rank == 0:
            self.folder.mkdir(parents=True, exist_ok=True)
        comm.barrier()
        self.append_log = append_log
        self.every, self.update_fields = every, update_fields
        self.fields = fields or []
        self.xdmf = None
        self._unwritten: tuple[float, list[np.ndarray]] | None = None  # the last converged step's fields, if not written
        if write_xdmf and mesh is not None:
            self.xdmf = FieldSeries(self.folder / xdmf_name, mesh, fields or [], append=append_xdmf)
        self._csv = None
        self._writer: csv.DictWriter | None = None
        self._columns: list[str] | None = None
        self.record: dict[str, Any] = {}
        self.rows: list[dict[str, float]] = []

    @contextlib.contextmanager
    def log_file(self):
        """While the run lasts, the package's log messages also go to ``run.log`` (rank 0)."""
        handler = None
        if self.comm.rank == 0:
            handler = logging.FileHandler(self.folder / RUN_LOG, mode="a" if self.append_log else "w")
            handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
            logging.getLogger("vfurrow_fenicsx").addHandler(handler)
        try:
            yield
        finally:
            if handler is not None:
                logging.getLogger("vfurrow_fenicsx").removeHandler(handler)
                handler.close()

    def write_structure(self, structure: np.ndarray, name: str = SOLUTION_STRUCTURE) -> None:
        """``solution_structure.npy``: the node-line indices (``meshing.STRUCTURE``) of every
        node of solution.h5, in its order, so that figures build sections as the observables do
        (collective)."""
        table = self.xdmf.gather_nodes(structure)
        if self.comm.rank == 0:
            np.save(self.folder / name, table.astype(np.int32))

    # ------------------------------------------------------------------ one converged step
    def on_step(self, step) -> None:
        """A converged step (``runner.ConvergedStep``, its row computed): the row, the fields when
        due, the step in the record with the peak memory so far, run.json."""
        self.rows.append(step.row)
        self.write_row(step.row)
        if self.xdmf is not None:
            if self.update_fields is not None:
                self.update_fields()
            if step.index % self.every == 0 or step.last:
                self.write_fields(step.tau)
                self._unwritten = None
            else:
                self._unwritten = step.tau, [f.x.array.copy() for f in self.fields]
        rec = step.record
        self.record["steps"].append({"step": step.index, "tau": step.tau, "iterations": rec.iterations, "wall": rec.wall,
                                     "linear_solves": rec.linear_solves, "residuals": rec.residuals})
        self.record.update(peak_memory(self.comm))
        self.write_record()

    def write_fields(self, tau: float) -> None:
        if self.xdmf is not None:
            self.xdmf.write(tau)

    def write_unwritten(self) -> None:
        """The fields of the last converged step, if ``every`` left them unwritten (collective;
        the run ends: the fields are overwritten with them)."""
        if self._unwritten is None:
            return
        tau, values = self._unwritten
        for f, value in zip(self.fields, values):
            f.x.array[:] = value
        self.write_fields(tau)
        self._unwritten = None

    def rewrite_rows(self, rows: list[dict[str, float]]) -> None:
        """``observables.csv`` anew with these rows (a resumed run's, up to its checkpoint;
        rank 0 writes, atomically), kept open for the rows to come; they are the run's rows."""
        self.rows = [dict(r) for r in rows]
        if self.comm.rank == 0 and rows:
            self._write_all(list(rows[0]))

    def _write_all(self, columns: list[str]) -> None:
        """observables.csv anew with the run's rows under ``columns`` (a row without a column
        leaves it empty: NaN to the readers), atomically, kept open for the rows to come."""
        if self._csv is not None:
            self._csv.close()
        path = self.folder / OBSERVABLES_CSV
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=columns)
            writer.writeheader()
            writer.writerows(_formatted(r) for r in self.rows)
        tmp.replace(path)
        self._columns = columns
        self._csv = open(path, "a", newline="")
        self._writer = csv.DictWriter(self._csv, fieldnames=self._columns)

    def write_row(self, row: dict[str, float]) -> None:
        """The step's row (the last of the run's rows), at the file's end. A row with columns the
        file has not (a folder an older version wrote, resumed by this one: the observables it
        adds) writes the file anew under them all, the older rows empty there."""
        if self.comm.rank != 0:
            return
        if self._csv is None:
            self._columns = list(row)
            self._csv = open(self.folder / OBSERVABLES_CSV, "w", newline="")
            self._writer = csv.DictWriter(self._csv, fieldnames=self._columns)
            self._writer.writeheader()
        elif not set(row) <= set(self._columns):
            self._write_all(list(row) + [c for c in self._columns if c not in row])
            self._csv.flush()
            return
        self._writer.writerow(_formatted(row))
        self._csv.flush()

    def write_record(self) -> None:
        """run.json with the record as it is now (rank 0)."""
        if self.comm.rank == 0:
            write_record(self.folder, self.record)

    def close(self) -> None:
        if self.xdmf is not None:
            self.xdmf.close()
            self.xdmf = None
        if self._csv is not None:
            self._csv.close()
            self._csv = None


def _formatted(row: dict[str, float]) -> dict[str, object]:
    return {k: (f"{v:.12g}" if isinstance(v, float) else v) for k, v in row.items()}
