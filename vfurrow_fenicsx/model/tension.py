"""Surface tensions: energies on the current area of a face of the epithelium.

Owns the form of a surface tension: an energy gamma x the current area of a surface (its length
per unit depth in 2D), as the basal cortex (``material.basal_tension``, gamma in Pa um) and the
active apical and basal tensions (``model.forces``) use it. A tension is the energy's
derivative with respect to the area, so the term is a UFL energy and its residual and Newton
matrix come from ``ufl.derivative``: the matrix stays a Hessian. The current area element is
Nanson's, da = J |F^-T N| dA, with the total deformation gradient F (the cortex lies on the
tissue's surface, not in its intermediate configuration). On a curved surface the tension
pulls it towards its centre of curvature with the Laplace pressure gamma / R. On the basal
surface it gives the surface a length scale, gamma / E, that a crease has not: from about
0.03 E x thickness the layered 2D ring follows a smooth branch past its former crease
(bench/thickness/README.md).
"""

from __future__ import annotations

import ufl


def current_area_ratio(F: ufl.core.expr.Expr, N: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
    """da / dA on a surface of reference unit normal N: J |F^-T N| (Nanson)."""
    FinvT_N = ufl.inv(F).T * N
    return ufl.det(F) * ufl.sqrt(ufl.inner(FinvT_N, FinvT_N))


def surface_energy(tension: ufl.core.expr.Expr, F: ufl.core.expr.Expr, ds: ufl.Measure) -> ufl.Form:
    """tension x the current area of the surface ``ds`` (in the energy's units: tension / E)."""
    N = ufl.FacetNormal(ds.ufl_domain())
    return tension * current_area_ratio(F, N) * ds
