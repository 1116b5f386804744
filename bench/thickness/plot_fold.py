"""Plot the deformed mesh near the mesoderm-ectoderm border from a diag run's fields.npz."""
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import PolyCollection


def outline(cells, deg):
    # basix quadrilateral node order: vertices (0,0) (1,0) (0,1) (1,1); Q2: edges then interior
    if deg == 1:
        return cells[:, [0, 1, 3, 2]]
    # Q2: edges e0 (0-1), e1 (0-2), e2 (1-3), e3 (2-3) -> nodes 4,5,6,7
    return cells[:, [0, 4, 1, 6, 3, 7, 2, 5]]


def main(paths, out, theta0=30, theta1=60, which=-1):
    fig, axes = plt.subplots(1, len(paths), figsize=(5 * len(paths), 5), squeeze=False)
    for ax, path in zip(axes[0], paths):
        d = np.load(path)
        X, cells, deg = d["X"], d["cells"], int(d["degree"])
        U = d["U"][which].reshape(-1, 2)
        x = X + U
        th = np.degrees(np.arctan2(X[:, 0], -X[:, 1]))
        sel = np.all((th[cells] > theta0) & (th[cells] < theta1), axis=1)
        poly = x[outline(cells[sel], deg)]
        ax.add_collection(PolyCollection(poly, facecolors="none", edgecolors="k", linewidths=0.4))
        basal = d["structure"][:, 2] == d["structure"][:, 2].max()
        b = basal & (th > theta0) & (th < theta1)
        order = np.argsort(d["structure"][b, 0])
        ax.plot(x[b][order, 0], x[b][order, 1], "r.-", ms=3, lw=0.8)
        ax.autoscale()
        ax.set_aspect("equal")
        ax.set_title(f"{path.split('/')[-2]}  tau {d['taus'][which]:.4f}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


if __name__ == "__main__":
    main(sys.argv[2:], sys.argv[1])
