"""The run: one scene stepped to its end, observed, checked, written and checkpointed.

Owns, one module each:

- ``files``: the run folder's file names and the one writer and reader of run.json
  (standard library only: the readers of a finished run use it without the solver);
- ``columns``: the names of the section columns and of closure_tau, and closure_tau's rule
  (standard library only, likewise);
- ``observables``: the registry of per-step observables (the ``Observable`` Protocol) and the
  step observer that owns tau, the per-step cache and the closure state;
- ``checks``: the per-step invariants and their step observer;
- ``output``: the writer of observables.csv, run.json, the fields and run.log (a step observer);
- ``series``: the layout of the XDMF series (every field on one grid per written step, the
  nodes and cells in the mesh file's order, gathered to rank 0), cutting it back for a resume;
- ``checkpoint``: the ``checkpoint.h5`` format and its step observer;
- ``closure``: the closure point located inside its step (a step observer);
- ``sensitivity``: dJ/dp of a converged step's observables by one adjoint solve each, and a run
  folder's ``sensitivities.csv``;
- ``collective``: a file read on rank 0 and its value or error given to every rank;
- ``memory``: the run's peak memory;
- ``interrupts``: SIGTERM, SIGINT and SIGHUP noted, and asked for collectively;
- ``lock``: one writer per output folder (a run's, or a study's);
- ``runner``: ``Runner`` (the step observers, the record from start to finish), ``run``,
  ``resume``, ``RunResult``, which errors are the input's (``INPUT_ERRORS``) and the checks
  before a run (PETSc options PETSc does not read, combinations known to fail).

Imports: ``model``, ``solver`` and ``config``. Nothing here reads a finished run back
(``results``) or knows studies, figures or the command line. ``files`` and ``columns`` import
nothing at all of this package: ``results`` takes them without the rest of the layer.
"""
