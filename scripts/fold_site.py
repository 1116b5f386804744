"""Where each case of a 2D study is closest to folding: the element node of least det F at its last step.

    .venv/bin/python -P scripts/fold_site.py results/force_profiles_2d_ramp

A run stops at a node fold when det F <= 0 at an element node (check min_det_F_nodes) and at a
basal crease when the basal surface passes through itself; the observables say that and when,
not where. This reads the case's solution.h5 (one Q1 layer: quadrilaterals in dolfinx's
tensor-product node order) and prints, for its last written step, the least ratio of current to
reference corner Jacobian (the nodal det F, as min_det_F_nodes), the reference angle theta of
that node from the ventral midline (deg) and whether it lies on the apical (r = R) or basal
(r = R - t) surface; and two measures of how far the furrow went: the mesoderm's current apical
length over its reference one (the apical nodes within the half angle), and the least distance
of the ectoderm's apical flank (its apical nodes from the mesoderm's border to theta 90 deg)
from the mirror plane x = 0, where the flanks meet when the furrow closes. Q1 meshes of the half
ring only; h5py and numpy, no dolfinx.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import numpy as np


def corner_jacobian(P: np.ndarray, a: int, b: int) -> np.ndarray:
    """det of the parent map's gradient at corner (a, b) of each quadrilateral (node a + 2 b)."""
    def node(i, j):
        return P[:, i + 2 * j]
    d_xi = node(1, b) - node(0, b)
    d_eta = node(a, 1) - node(a, 0)
    return d_xi[:, 0] * d_eta[:, 1] - d_xi[:, 1] * d_eta[:, 0]


def fold_site(solution: Path, radius: float, thickness: float,
              half_angle: float) -> tuple[int, float, float, str, float, float]:
    with h5py.File(solution) as f:
        X = f["Mesh/geometry"][:, :2]
        cells = f["Mesh/topology"][:]
        if cells.shape[1] != 4:
            raise SystemExit(f"{solution}: not a Q1 mesh ({cells.shape[1]} nodes a cell)")
        last = max(int(k) for k in f["Step"])
        x = X + f[f"Step/{last}/displacement"][:, :2]
    corners = [(a, b) for b in (0, 1) for a in (0, 1)]
    ratios = np.stack([corner_jacobian(x[cells], a, b) / corner_jacobian(X[cells], a, b) for a, b in corners], 1)
    c, k = np.unravel_index(np.argmin(ratios), ratios.shape)
    a, b = corners[k]
    p = X[cells[c, a + 2 * b]]
    r = float(np.hypot(*p))
    R = np.hypot(*X.T)
    theta = np.degrees(np.arctan2(X[:, 0], -X[:, 1]))
    apical = np.where(np.abs(R - radius) < 1e-6 * radius)[0]
    apical = apical[np.argsort(theta[apical])]
    meso = apical[theta[apical] <= half_angle + 1e-9]

    def length(points):
        return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    constricted = length(x[meso]) / length(X[meso])
    flank = apical[(theta[apical] >= half_angle - 1e-9) & (theta[apical] <= 90)]
    approach = float(x[flank, 0].min())
    surface = "apical" if abs(r - radius) < 1e-6 * radius else "basal" if abs(r - radius + thickness) < 1e-6 * radius else "inner"
    # the ventral midline is -y; theta grows towards +x
    return last, float(ratios.min()), float(np.degrees(np.arctan2(p[0], -p[1]))), surface, constricted, approach


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path, help="a study's folder (results/<name>)")
    parser.add_argument("--radius", type=float, default=90.0, help="the apical radius R (um)")
    parser.add_argument("--thickness", type=float, default=32.0, help="the thickness t (um)")
    parser.add_argument("--half-angle", type=float, default=40.0, help="the mesoderm's half angle (deg)")
    args = parser.parse_args()
    print("| case | step | least nodal det F | at theta (deg) | surface | mesoderm apical length / reference | "
          "flank's least x (um) |")
    print("|---|---|---|---|---|---|---|")
    for case in sorted((args.study / "cases").iterdir()):
        step, det, theta, surface, constricted, approach = fold_site(case / "solution.h5", args.radius,
                                                                     args.thickness, args.half_angle)
        print(f"| {case.name} | {step} | {det:.4f} | {theta:.1f} | {surface} | {constricted:.3f} | {approach:.2f} |")


if __name__ == "__main__":
    main()
