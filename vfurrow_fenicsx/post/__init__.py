"""Post-processing: the figures of a run and the paper's report of studies and runs.

Owns ``plots`` (the figures of one run folder: observables, residuals, the deformed
section, the yolk sections), ``section_drawing`` (how a section is drawn, by region around
the yolk, in both) and ``report`` (the paper's figures 5 to 10, the closed-alpha
window and report.md, from study and run folders).

Imports: ``results`` (the only reader of a run folder), ``runs`` (the names it declares) and
the numpy-only parts of ``model`` (sections, geometry). Never dolfinx: figures are drawn
from the files alone, on any machine.
"""
