"""Fits: the scene parameters that give a target furrow, by least squares with adjoint gradients.

Owns, one module each:

- ``file``: the fit file (a scene as a study names it, the parameters with their bounds, a target
  of observable values at taus), validated, and the scene of one forward run;
- ``runner``: the forward runs with their sensitivities, the least-squares solve, ``fit.csv``,
  ``fit.json`` and :func:`~.runner.fit`.

Imports ``study.file`` (the scene a file names, a run's id), ``runs`` (a forward run is a run;
its sensitivities) and ``config``; ``file`` needs no
solver, ``runner`` imports it (and scipy).
"""
