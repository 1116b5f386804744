"""Diagnostics for the through-thickness study (issue 13, part 2).

``run_case(overrides, out, ...)`` runs one scene through the project's own Runner (so the
result is exactly what ``python -m vfurrow_fenicsx run`` gives) and adds a step observer
that records, at every converged step:

- where the least det F sits: reference angle from the ventral midline (deg), xi, chi_meso;
- the basal surface's sharpest kink: the largest turning angle between neighbouring basal
  node segments (deg) and its reference angle (a crease shows as a kink that grows in one
  place);
- optionally (``eig=True``) the eigenvalues nearest zero of the bordered Newton matrix
  [K' B; B^T D] at the converged state (contact-reduced K', yolk border): a zero crossing
  is a bifurcation or limit point of the discrete equilibrium path, and the eigenvector's
  location says where the mode lives.

Nothing of the package is changed; the observer only reads the model.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("VFURROW_MESH_CACHE", "/tmp/th/meshcache")

import dolfinx_solver  # noqa: F401,E402  (the wheel wants it before dolfinx)
import ufl  # noqa: E402
from dolfinx import fem  # noqa: E402

import vfurrow_fenicsx as vf  # noqa: E402
from vfurrow_fenicsx.runs.runner import Runner  # noqa: E402
from vfurrow_fenicsx.runs.statuses import COMPLETED  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SCENE_2D = ROOT / "configs" / "cross_section_2d.yaml"


def self_intersections(x: np.ndarray) -> tuple[int, float]:
    """Crossings between non-adjacent segments of the polyline x (n, 2), and the largest
    area (um^2) of a loop the crossings cut off (the overlap of the surface with itself)."""
    a, b = x[:-1], x[1:]
    n = len(a)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    count, area = 0, 0.0
    for i in range(n - 2):
        j = np.arange(i + 2, n)
        box = np.all(lo[j] <= hi[i], axis=1) & np.all(hi[j] >= lo[i], axis=1)
        for k in j[box]:
            p, r = a[i], b[i] - a[i]
            q, s = a[k], b[k] - a[k]
            den = r[0] * s[1] - r[1] * s[0]
            if abs(den) < 1e-14:
                continue
            t = ((q - p)[0] * s[1] - (q - p)[1] * s[0]) / den
            u = ((q - p)[0] * r[1] - (q - p)[1] * r[0]) / den
            if 0 < t < 1 and 0 < u < 1:
                count += 1
                c = p + t * r
                loop = np.vstack([c, x[i + 1:k + 1], c])
                area = max(area, 0.5 * abs(np.dot(loop[:-1, 0], loop[1:, 1]) - np.dot(loop[1:, 0], loop[:-1, 1])))
    return count, area


class Probe:
    """Step observer: location of min det F, basal kink, optional tangent eigenvalues."""

    def __init__(self, sim, eig: bool = False, k: int = 6):
        self.sim, self.eig, self.k = sim, eig, k
        mesh = sim.mesh
        X = ufl.SpatialCoordinate(mesh)
        body = sim.body
        exprs = ufl.as_vector([sim.det_F, sim.det_Fe, sim.det_Fa, X[0], X[1], body.xi, body.chi_meso])
        self.expr = fem.Expression(exprs, sim.quadrature_points)
        self.ncell = mesh.topology.index_map(mesh.topology.dim).size_local
        self.rows: list[dict] = []
        self.snapshots: dict[float, np.ndarray] = {}
        # basal nodes ordered by angle (half ring: circumferential index 0 .. n/2)
        b = sim.basal
        if mesh.geometry.dim == 3:
            # the basal node line (one axial index) nearest the observed cross-section
            z_obs = sim.scene.output.cross_section_z - 0.5 * sim.scene.geometry.length
            trunk = b.structure[:, 1] >= 0
            lines = np.unique(b.structure[trunk, 1])
            zline = np.array([np.mean(b.X[trunk & (b.structure[:, 1] == k), 2]) for k in lines])
            k = lines[int(np.argmin(np.abs(zline - z_obs)))]
            sel = np.flatnonzero(trunk & (b.structure[:, 1] == k))
            order = sel[np.argsort(b.structure[sel, 0])]
        else:
            order = np.argsort(b.structure[:, 0])
        self.basal_order = order
        self.basal_theta = np.degrees(np.arctan2(b.X[order, 0], -b.X[order, 1]))

    def on_step(self, step) -> None:
        sim = self.sim
        vals = self.expr.eval(sim.mesh, np.arange(self.ncell, dtype=np.int32)).reshape(-1, 7)
        i = int(np.argmin(vals[:, 0]))
        detF, detFe, detFa, x0, x1, xi, chim = vals[i]
        row = {"tau": step.tau, "min_det_F": float(detF), "det_Fe_there": float(detFe), "det_Fa_there": float(detFa),
               "theta_minF": float(np.degrees(np.arctan2(x0, -x1))), "xi_minF": float(xi), "chi_m_minF": float(chim),
               "min_det_Fe": float(vals[:, 1].min())}
        # basal kink
        b = sim.basal
        x = (b.X + b.displacement())[self.basal_order, :2]
        seg = np.diff(x, axis=0)
        ang = np.arctan2(seg[:, 1], seg[:, 0])
        turn = np.degrees(np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi))
        j = int(np.argmax(turn))
        row["basal_kink_deg"] = float(turn[j])
        row["theta_kink"] = float(self.basal_theta[j + 1])
        L = np.linalg.norm(seg, axis=1)
        kappa = np.radians(turn) / (0.5 * (L[:-1] + L[1:]))
        jk = int(np.argmax(kappa))
        row["basal_kappa_max"] = float(kappa[jk])  # 1/um, turning per length
        row["theta_kappa"] = float(self.basal_theta[jk + 1])
        row["basal_min_seg_ratio"] = float(np.min(L / np.linalg.norm(np.diff(b.X[self.basal_order, :2], axis=0), axis=1)))
        self.last_basal = x
        row["basal_crossings"], row["basal_loop_area"] = self_intersections(x)
        self.snapshots[round(step.tau, 6)] = sim.u.x.array.copy()
        if self.eig:
            row.update(self.eigen())
        self.rows.append(row)

    def eigen(self) -> dict:
        """Eigenvalues nearest 0 of the bordered Newton matrix at the converged state."""
        import scipy.sparse as sp
        import scipy.sparse.linalg as sla
        p = self.sim.problem
        p.snes_jacobian(p.snes, p.x, p.J, p.J)
        ai, aj, av = p.Kr.getValuesCSR()
        n = p.Kr.getSize()[0]
        K = sp.csr_matrix((av, aj, ai), shape=(n, n))
        cols = [b.getArray(readonly=True).copy() for b in p.borders_r]
        m = len(cols)
        if m:
            B = sp.csr_matrix(np.array(cols).T)
            D = sp.diags(p.diagonals)
            A = sp.bmat([[K, B], [B.T, D]], format="csc")
        else:
            A = K.tocsc()
        A = 0.5 * (A + A.T)
        sigma = -1e-6
        w, V = sla.eigsh(A, k=self.k, sigma=sigma, which="LM")
        o = np.argsort(w)
        w, V = w[o], V[:, o]
        # the eigenvalue nearest zero and where its mode lives (displacement block, nodes)
        j = int(np.argmin(np.abs(w)))
        bs = p.u.function_space.dofmap.index_map_bs
        amp = np.linalg.norm(V[: p.n_owned, j].reshape(-1, bs), axis=1)
        node = int(np.argmax(amp))
        Xn = p.u.function_space.tabulate_dof_coordinates()[node]
        struct = self.sim.body.node_structure(p.u.function_space)[node]
        # localisation: share of the mode's norm in the 5 % largest nodes
        s = np.sort(amp ** 2)[::-1]
        share = float(s[: max(1, len(s) // 20)].sum() / s.sum())
        return {"eig": [float(v) for v in w], "eig_min_abs": float(w[j]),
                "mode_theta": float(np.degrees(np.arctan2(Xn[0], -Xn[1]))),
                "mode_level": int(struct[2]), "mode_share5": share}


def run_case(overrides, out, eig: bool = False, scene=SCENE_2D, quiet=True) -> dict:
    """Run one scene (overrides as --set strings) into ``out``; a summary dict."""
    import logging
    logging.getLogger("vfurrow_fenicsx").setLevel(logging.ERROR if quiet else logging.INFO)
    sc = vf.load_scene(str(scene), list(overrides))
    t0 = time.perf_counter()
    runner = Runner(sc, out)
    probe = Probe(runner.sim, eig=eig)
    # before the writer: a step that fails a check is not written, and not probed
    runner.observers.insert(3, probe)
    res = runner.run()
    wall = time.perf_counter() - t0
    rows = res.rows
    last = rows[-1] if rows else {}
    rec = res.record
    s = {"overrides": list(overrides), "status": res.status, "reason": res.reason,
         "tau": float(last.get("tau", 0.0)), "dofs": rec.get("dofs"), "wall_time": rec.get("wall_time"),
         "wall_total": wall, "newton": int(sum(r.get("newton_iterations", 0) for r in rows)),
         "failed_attempts": len(rec.get("failed_attempts", [])),
         "min_det_F": float(last.get("min_det_F", math.nan)), "min_det_Fe": float(last.get("min_det_Fe", math.nan)),
         "h": float(last.get("h", math.nan)), "g": float(last.get("g", math.nan)),
         "h_over_g": float(last.get("h_over_g", math.nan)),
         "closure_tau": float(last.get("closure_tau", math.nan)) if last.get("closure_tau") not in (None, "") else math.nan}
    # h, g at the nominal grid points (for comparisons at a common tau)
    s["series"] = {f"{r['tau']:.6g}": [r.get("h"), r.get("g"), r.get("min_det_F")] for r in rows}
    if probe.rows:
        p = probe.rows[-1]
        s.update({k: p[k] for k in ("theta_minF", "xi_minF", "chi_m_minF", "det_Fe_there", "det_Fa_there",
                                    "basal_kink_deg", "theta_kink", "basal_kappa_max", "theta_kappa",
                                    "basal_crossings", "basal_loop_area", "basal_min_seg_ratio")})
        if eig:
            s["eig_track"] = [(r["tau"], r["eig_min_abs"], r["mode_theta"], r["mode_level"], r["mode_share5"])
                              for r in probe.rows]
    s["probe"] = probe.rows
    if probe.rows:
        s["basal_last"] = probe.last_basal.tolist()
        s["basal_theta_ref"] = probe.basal_theta.tolist()
    Path(out).mkdir(parents=True, exist_ok=True)
    V = runner.sim.V
    keep = sorted(probe.snapshots)[-3:]
    np.savez_compressed(Path(out) / "fields.npz", X=V.tabulate_dof_coordinates()[:, :2],
                        cells=V.dofmap.list, structure=runner.sim.body.node_structure(V),
                        taus=np.array(keep), U=np.array([probe.snapshots[t] for t in keep]),
                        degree=V.element.basix_element.degree)
    with open(Path(out) / "diag.json", "w") as f:
        json.dump(s, f, indent=1, default=float)
    return s


def short(s: dict) -> str:
    keys = " ".join(o.split(".")[-1] for o in s["overrides"])
    fin = f"h {s['h']:.3f} g {s['g']:.3f} h/g {s['h_over_g']:.4f}" if s["status"] == COMPLETED else s["reason"][:60]
    loc = ""
    if "theta_minF" in s:
        loc = (f" minF@({s['theta_minF']:.1f}deg, xi {s['xi_minF']:+.2f}, chi_m {s['chi_m_minF']:.2f}) "
               f"kink {s['basal_kink_deg']:.1f}deg@{s['theta_kink']:.1f} kappa {s['basal_kappa_max']:.3f} "
               f"X {s['basal_crossings']}/{s['basal_loop_area']:.2f}")
    return (f"{keys}: {s['status']} tau {s['tau']:.4g} detF {s['min_det_F']:.3f} wall {s['wall_time']:.1f}s "
            f"dofs {s['dofs']} | {fin}{loc}")


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--eig", action="store_true")
    ap.add_argument("--scene", default=str(SCENE_2D))
    ap.add_argument("sets", nargs="*")
    a = ap.parse_intermixed_args()
    s = run_case(a.sets, a.out, eig=a.eig, scene=a.scene)
    print(short(s))
    for r in s["probe"]:
        extra = ""
        if "eig" in r:
            extra = (f" eig {' '.join(f'{v:+.2e}' for v in r['eig'])} mode@{r['mode_theta']:.1f}deg "
                     f"lvl {r['mode_level']} share {r['mode_share5']:.2f}")
        print(f"  tau {r['tau']:.4f} detF {r['min_det_F']:.3f} @({r['theta_minF']:.1f}, {r['xi_minF']:+.2f}, "
              f"{r['chi_m_minF']:.2f}) Fe {r['det_Fe_there']:.3f} Fa {r['det_Fa_there']:.3f} "
              f"kink {r['basal_kink_deg']:.1f}@{r['theta_kink']:.1f} kappa {r['basal_kappa_max']:.3f}@{r['theta_kappa']:.1f} "
              f"seg {r['basal_min_seg_ratio']:.3f} X {r['basal_crossings']}/{r['basal_loop_area']:.2f}{extra}")
    sys.stdout.flush()
