"""Which active strains a run's cells realise: the paper's omega_ac and omega_el read off the deformed cells.

    .venv/bin/python -P scripts/force_strains.py results/force_2d results/cross_section_2d [--png F]

The paper imposes, in the mesoderm, a wedge whose apical face shrinks against its basal one by
1 - omega_ac (its wedge 1 + omega_ac xi, apical det Fa = 1 - omega_ac) and an apico-basal
elongation 1 + omega_el. A force-driven run (``forces``, no active strain) imposes neither, and a
strain-driven one realises only part of what it imposes (the elastic strain takes the rest). This
reads each run folder's written sections (apical and basal, paired by their circumferential
index: one cell between two neighbouring radial edges) and gives, per cell, the paper's two
strains as the deformation has them:

    omega_ac = 1 - (current apical length / reference) / (current basal length / reference)
    omega_el = (current height / reference height) - 1,  the height the mean of the cell's two
                                                          radial edges (apical to basal node)

For each folder: the midline cell and the mesoderm's mean at every written step, beside the
imposed omega_ac, omega_el and h; and, with ``--png``, the last step's profiles round the body.
2D rings and 3D bodies (at ``output.cross_section_z``) alike; numpy and the results reader, no
dolfinx. Results: docs/results.md section 12.4.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from vfurrow_fenicsx.results import read_run


def cell_strains(folder: Path, i: int | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta of each cell's centre in deg from the ventral midline, omega_ac, omega_el) at written step i
    (None: the reference state)."""
    run = read_run(folder)
    ap, ba = run.section("apical", i), run.section("basal", i)
    common = np.intersect1d(ap.circ, ba.circ)
    a = {c: k for k, c in enumerate(ap.circ)}
    b = {c: k for k, c in enumerate(ba.circ)}
    ia, ib = np.array([a[c] for c in common]), np.array([b[c] for c in common])
    xa, Xa, xb, Xb = ap.x[ia], ap.X[ia], ba.x[ib], ba.X[ib]

    def stretch(x, X):
        return np.linalg.norm(np.diff(x, axis=0), axis=1) / np.linalg.norm(np.diff(X, axis=0), axis=1)

    edge = np.linalg.norm(xa - xb, axis=1) / np.linalg.norm(Xa - Xb, axis=1)
    omega_ac = 1 - stretch(xa, Xa) / stretch(xb, Xb)
    omega_el = 0.5 * (edge[1:] + edge[:-1]) - 1
    mid = 0.5 * (Xa[1:] + Xa[:-1])
    theta = np.degrees(np.arctan2(np.abs(mid[:, 0]), -mid[:, 1]))
    return theta, omega_ac, omega_el


def summary(folder: Path) -> list[tuple[float, ...]]:
    """Per written step: tau, h, imposed omega_ac and omega_el, the midline cell's and the mesoderm's mean."""
    run = read_run(folder)
    obs, half = run.observables, float(run.scene["geometry"]["mesoderm_half_angle"])
    rows = []
    for i, tau in enumerate(run.solution.times()):
        if tau <= 0:
            continue
        k = int(np.argmin(np.abs(obs["tau"] - tau)))
        theta, w_ac, w_el = cell_strains(folder, i)
        meso = theta <= half
        m = int(np.argmin(theta))
        rows.append((tau, float(obs["h"][k]), float(obs["omega_ac"][k]), float(obs["omega_el"][k]),
                     w_ac[m], w_el[m], float(np.mean(w_ac[meso])), float(np.mean(w_el[meso]))))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--png", type=Path, help="draw the last step's profiles round the body here")
    args = ap.parse_args()
    for folder in args.folders:
        print(f"{folder}  (imposed: the scene's; realised: the cells')")
        print(f"  {'tau':>6s} {'h um':>7s} | {'imposed':>15s} | {'midline cell':>15s} | {'mesoderm mean':>15s}")
        print(f"  {'':6s} {'':7s} | {'w_ac':>7s} {'w_el':>7s} | {'w_ac':>7s} {'w_el':>7s} | {'w_ac':>7s} {'w_el':>7s}")
        for row in summary(folder):
            print("  {:6.3f} {:7.2f} | {:7.3f} {:7.3f} | {:7.3f} {:7.3f} | {:7.3f} {:7.3f}".format(*row))
    if args.png:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 4.2), layout="constrained")
        ax_ac, ax_el = fig.subplots(1, 2, sharex=True)
        for k, folder in enumerate(args.folders):
            run = read_run(folder)
            theta, w_ac, w_el = cell_strains(folder, len(run.solution.times()) - 1)
            tau = run.solution.times()[-1]
            label = f"{folder.name} (tau {tau:.2f}, h {run.observables['h'][-1]:.1f} um)"
            ax_ac.plot(theta, w_ac, color=f"C{k}", label=label)
            ax_el.plot(theta, w_el, color=f"C{k}", label=label)
            imposed = run.observables["omega_ac"][-1], run.observables["omega_el"][-1]
            if imposed[0] or imposed[1]:
                half = float(run.scene["geometry"]["mesoderm_half_angle"])
                ax_ac.hlines(imposed[0], 0, half, color=f"C{k}", ls="--", lw=1, label=f"{folder.name}: imposed")
                ax_el.hlines(imposed[1], 0, half, color=f"C{k}", ls="--", lw=1)
        for ax, name in ((ax_ac, "omega_ac = 1 - apical/basal stretch (-)"), (ax_el, "omega_el = height stretch - 1 (-)")):
            ax.set_xlabel("theta from the ventral midline (deg)")
            ax.set_ylabel(name)
            ax.grid(alpha=0.3)
            ax.axhline(0, color="0.5", lw=0.6)
        ax_ac.legend(fontsize="small")
        fig.suptitle("The paper's active strains as the cells realise them (last written step)")
        fig.savefig(args.png, dpi=150)
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
