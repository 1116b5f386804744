"""Post-processing: the figures of a run and the paper's report of studies and runs.

Owns ``plots`` (the figures of one run folder: observables, residuals, the deformed
section, the yolk sections), ``section_drawing`` (how a section is drawn, by region around
the yolk, in both) and ``report`` (the paper's figures 5 to 10, the closed-alpha
window and report.md, from study and run folders).

Imports: ``results`` (the only reader of a run folder), ``runs.files`` (the names it
declares), the numpy-only parts of ``model`` (sections, geometry) and ``logs`` (which rank
draws: rank 0 of COMM_WORLD, or the one process where mpi4py is not installed). Never
dolfinx, PETSc, gmsh or scipy, and mpi4py only where it is installed: figures are drawn from
the files alone, on any machine with numpy, h5py, matplotlib, pyyaml and pydantic
(``tests/test_layers.py`` draws them with everything else blocked).
"""
