"""Columns: the names of observables.csv's columns that readers of a run look for, and the
rule of closure_tau.

Owns ``CLOSURE_TAU`` (the column's name), :func:`first_closure` (the rule: the tau of the
first converged step with furrow_closed = 1, NaN if none), ``NEGATIVE_DIRECTIONS`` and
:func:`first_unstable` (the first step whose equilibrium is a saddle), sensitivities.csv's columns
(``SENSITIVITY_COLUMNS``), the methods its rows name with their steps and the observables it has
(``SENSITIVE_OBSERVABLES``), the names of the per-section
columns (``yolk_area_<s>``, ``section_z_<s>``, ``h_<s>``: s in um from the posterior pole)
and :func:`yolk_section_labels`, which finds the sections among a row's columns. The
observables (``observables``) write these columns during a run; ``results`` reads them back.

Standard library only (no dolfinx, MPI or numpy), so reading a run needs no solver.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

CLOSURE_TAU = "closure_tau"

NEGATIVE_DIRECTIONS = "negative_directions"
"""The column of the directions of negative energy curvature at a step's last Newton matrix, within the
constraints (``solver.bordered.EquilibriumProblem.negative_directions``; NaN where the linear solver does
not count them): 0 at a stable equilibrium, more at a saddle the load path has gone on past (a
bifurcation), the rule of :func:`first_unstable`."""

SENSITIVITY_COLUMNS = ("step", "tau", "observable", "key", "value", "dJ_dp", "normalised", "method", "differentiable",
                       "observable_value", "note")
"""sensitivities.csv's columns (``sensitivity``): the step and its tau, the observable J, the key p and its
value, dJ/dp, (p/J) dJ/dp, how it was computed, whether it is differentiable there (else ``note`` says why),
J itself."""


DIRECT_STEP = 1e-6
"""The relative step (absolute at 0) along a key's tangent (dx/dp, 1) of a direct observable
(``sensitivity``), which ``DIRECT_METHOD`` says."""

DIRECT_METHOD = (f"direct: dx/dp by one back-solve per key, J along (dx/dp, 1) by a central difference "
                 f"(p (1 +- {DIRECT_STEP:g})); dR/dp: central difference of the residual at fixed u")
"""sensitivities.csv's ``method`` of an observable without an assembled gradient in the state (the
contact reaction)."""

FULL_RUN_STEP = 1e-4
"""The relative step (absolute at 0) of a geometric key's central difference of full runs
(``sensitivity``): far above the runs' Newton tolerance, within the range where the mesh keeps its
topology; ``FULL_RUN_METHOD`` says it."""

FULL_RUN_METHOD = (f"central difference of full runs, p (1 +- {FULL_RUN_STEP:g}): the key moves the reference body "
                   "(no shape derivative here)")
"""sensitivities.csv's ``method`` of a key that moves the reference body."""


ACTIVATION_TOTALS = ("omega_ac_total", "omega_el_total", "omega_sh_total")
"""The active strains' totals at a step: the mesoderm's constriction and elongation and the ectoderm's
shortening magnitude, each integrated over the modelled body's reference apical surface (um per unit
depth in 2D, um^2 in 3D; ``ActiveStrain.totals``). They depend on the parameters, not on the state:
what a fit's ``minimise`` asks the least of (the least activation that meets the targets)."""

SENSITIVE_OBSERVABLES = ("h", "g", "h_over_g", "yolk_pressure", *ACTIVATION_TOTALS, "contact_reaction_total")
"""The observables a sensitivity can be taken of (``sensitivity.SENSITIVE``), and so a fit's targets
and its objective; a run's sensitivities without named observables take those before the totals
(the totals and the contact reaction are asked for by name; a 3D body's section depths ``h_<s>``
too, which are the scene's)."""


def first_closure(taus: Iterable[float], closed: Iterable[float]) -> float:
    """The rule of closure_tau: the tau of the first step with furrow_closed = 1, NaN if none."""
    return next((float(t) for t, c in zip(taus, closed) if c == 1.0), math.nan)


def first_unstable(taus: Iterable[float], counts: Iterable[float]) -> tuple[float, int]:
    """The tau of the first step whose state is unstable (negative_directions > 0) and its count;
    (NaN, 0) if none (NaN counts, not known, are not unstable)."""
    return next(((float(t), int(n)) for t, n in zip(taus, counts) if n > 0), (math.nan, 0))


def yolk_area_column(s: float) -> str:
    """The column of the yolk area at the material section s um from the posterior pole."""
    return f"yolk_area_{s:g}"


def section_z_column(s: float) -> str:
    """The column of the axial position of the material section s (um from the posterior pole)."""
    return f"section_z_{s:g}"


def furrow_depth_column(s: float) -> str:
    """The column of the furrow depth h at the material section s (um from the posterior pole): the
    depth along the body, which a furrow that spreads from mid-trunk (an activation onset) makes
    vary."""
    return f"h_{s:g}"


def yolk_section_labels(columns: Iterable[str]) -> list[str]:
    """The labels s of the yolk_area_<s> / section_z_<s> column pairs among ``columns``, by increasing s."""
    columns = list(columns)
    found = [m.group(1) for c in columns if (m := re.fullmatch(r"yolk_area_(.+)", c)) and f"section_z_{m.group(1)}" in columns]
    return sorted(found, key=float)
