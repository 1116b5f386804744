"""The solver: Newton on the bordered system of one load step, and the load stepping.

Owns, one module each:

- ``errors``: the solver's exceptions and the one-line reason of a bug;
- ``reduction``: the extension points, the ``Reduction`` and ``Constraint`` Protocols, and
  the identity reduction;
- ``nullspace``: the rigid body modes (GAMG's near null space);
- ``bordered``: ``EquilibriumProblem``, PETSc SNES on [K B; B^T D] with its public SNES
  callbacks, ``StepRecord``, what one solve reports, which of a scene's options PETSc reads
  (``unread_options``) and PETSc's refusal in one line;
- ``stepping``: ``LoadStepper`` with step cuts, ``SolverState``, the ``SteppedModel`` Protocol.

Imports: nothing of this package but ``config`` (today: nothing; dolfinx, PETSc and numpy besides). The model
(``model``) builds on it; nothing here knows the model, the run or the output.
"""
