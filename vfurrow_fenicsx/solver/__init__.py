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

Importing it is the gate to dolfinx: it calls the package's ``check_dolfinx`` (``dolfinx_solver``
ahead of dolfinx, as the PyPI wheel requires; a dolfinx older than ``MIN_DOLFINX`` refused) and
keeps the version as ``DOLFINX_VERSION``. Every module of the package that imports dolfinx,
PETSc or gmsh outside this folder imports ``solver`` first (``tests/test_layers.py`` checks it);
the readers of a finished run (``results``, ``study``'s reading side, ``post``) never import it.

Imports: nothing of this package but ``config`` and the package's version check (today: no
``config``; dolfinx, PETSc and numpy besides). The model (``model``) builds on it; nothing here
knows the model, the run or the output.
"""

from .. import check_dolfinx

DOLFINX_VERSION = check_dolfinx()
