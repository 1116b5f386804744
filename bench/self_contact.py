"""Self-contact's cost (model/self_contact.py): its share of the Newton iterations of the scenes
that use it, and how its search grows with the surface's nodes (issue 22, speed).

Part 1 runs each scene with the self-contact's residual and Jacobian timed inside the run and
prints that time against the whole solve (assembly, factorisation, contact, line search): the
layered 2D reference (Q2, 4 layers, size 1.5 um, 8 um border, exponential wedge) with basal
self-contact, without a tension (no pair before the crease: the search alone) and with 0.02 E T
of basal tension (a crease held by the contact), and the full ring at the default preset,
alpha 2, whose flanks close by apical self-contact. Part 2 times ``find_pairs`` alone on a
synthetic closed curve of N nodes (a basal surface with a closed crease: two flanks 100 um long,
0.008 um apart), N = 1e3 to 3e5, with the depth four node spacings, and prints the time per node.
Part 3 times the step limit (``step_fraction``) of a far Newton iterate's move on two triangulated
sheets of 2 x 40 x 40 nodes 2 um apart (the depth 1 um: every node near many facets), the upper
one moved 40 and 160 um down through the lower, and both 1e5 um along together (64 sub-moves,
the most, and no pair meets), against ``crossing_candidates``, every sub-move's search and their
union, which the limit made whole before it stopped at the sub-move where a pair meets and
tested each sub-move's pairs alone (2026-12-25).

    .venv/bin/python bench/self_contact.py                 # about 3 min on 1 core
    .venv/bin/python bench/self_contact.py --only search
    .venv/bin/python bench/self_contact.py --only far
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import header  # noqa: E402

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.model import self_contact  # noqa: E402
from vfurrow_fenicsx.runs.runner import run  # noqa: E402
from vfurrow_fenicsx.solver.bordered import EquilibriumProblem  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "cross_section_2d.yaml"
LAYERED = ["preset=paper", "mesh.size=1.5", "mesh.degree=2", "mesh.layers=4", "geometry.border_width=8",
           "active.wedge=exponential", "self_contact.surfaces=basal"]
SCENES = {
    "layered, no tension (search only)": LAYERED,
    "layered, 0.02 E T tension (a held crease)": [*LAYERED, "material.basal_tension=640"],
    "full ring, default preset, alpha 2 (closing flanks)": ["geometry.symmetry=full", "active.alpha=2"],
}


class Timed:
    """Adds up the wall time of some methods while a run is on (replaced on the class, put back after)."""

    def __init__(self, cls, names):
        self.cls, self.names = cls, names
        self.seconds = 0.0
        self._saved = {}

    def __enter__(self):
        for name in self.names:
            original = getattr(self.cls, name)
            self._saved[name] = original

            def timed(obj, *args, _original=original):
                t = time.perf_counter()
                try:
                    return _original(obj, *args)
                finally:
                    self.seconds += time.perf_counter() - t
            setattr(self.cls, name, timed)
        return self

    def __exit__(self, *exc):
        for name, original in self._saved.items():
            setattr(self.cls, name, original)


def share(label: str, overrides: list[str]) -> str:
    """The self-contact's time against every Newton solve of the run (the closure's and fold's
    bisections and the failed attempts included)."""
    sc = load_scene(CONFIG, overrides)
    with (tempfile.TemporaryDirectory() as folder, Timed(EquilibriumProblem, ["solve"]) as solves,
          Timed(self_contact.SelfContact, ["add_residual", "add_jacobian", "step_fraction"]) as contact):
        res = run(sc, folder, MPI.COMM_SELF)
    its = sum(r["newton_iterations"] for r in res.rows)
    pairs = max(r["self_contact_pairs"] for r in res.rows)
    return (f"| {label} | {res.rows[-1]['tau']:.3f} | {its} | {pairs} | {solves.seconds:.2f} | {contact.seconds:.3f} | "
            f"{contact.seconds / solves.seconds:.1%} |")


def hairpin(n: int, gap: float = 0.008) -> tuple[np.ndarray, float]:
    """A closed curve of n nodes evenly spaced along it, counterclockwise: two straight flanks
    100 um long and ``gap`` apart (inside the 0.01 um clearance), joined at the bottom by a
    half circle and at the top by an arc of radius 90 um. With the tissue outside the curve
    (the basal surface's orientation, outward sign -1) the flanks are a closed crease 100 um
    deep. Returns the nodes and their spacing."""
    w, depth, R = gap / 2, 100.0, 90.0
    top = np.arcsin(w / R)  # the big arc runs from the right flank's top round to the left's
    lengths = np.array([depth, np.pi * w, depth, R * (2 * np.pi - 2 * top)])
    s = np.linspace(0.0, lengths.sum(), n, endpoint=False)
    x = np.empty((n, 2))
    ends = np.cumsum(lengths)
    k = np.searchsorted(ends, s, side="right")
    u = s - np.r_[0.0, ends[:-1]][k]
    left, tip, right, arc = (k == i for i in range(4))
    x[left] = np.stack([np.full(left.sum(), -w), -u[left]], axis=1)  # down the left flank
    a = np.pi + u[tip] / w  # round the tip, from the left flank to the right
    x[tip] = np.stack([w * np.cos(a), -depth + w * np.sin(a)], axis=1)
    x[right] = np.stack([np.full(right.sum(), w), -depth + u[right]], axis=1)  # up the right flank
    b = -np.pi / 2 + top + u[arc] / R  # the big arc, centred R cos(top) above the flanks' tops
    x[arc] = np.stack([R * np.cos(b), R * np.cos(top) + R * np.sin(b)], axis=1)
    return x, lengths.sum() / n


def search(sizes: list[int], repeats: int) -> list[str]:
    rows = []
    for n in sizes:
        x, spacing = hairpin(n)
        seg = np.arange(n)
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            # the depth as a fixed number of node spacings, as the default (half a layer) is when
            # a mesh is refined through the thickness with it
            found = self_contact.find_pairs(x, np.stack([seg, (seg + 1) % n], axis=1), -1.0, 4 * spacing, 0.01)
            times.append(time.perf_counter() - t)
        med = statistics.median(times)
        rows.append(f"| {n:,} | {spacing:.4f} | {len(found.slave):,} | {med * 1e3:.1f} | {med / n * 1e6:.2f} |")
    return rows


def sheets(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Two flat sheets of n x n nodes (spacing 1 um) 2 um apart, the lower facing up and the upper
    down, triangulated: nodes (2 n^2, 3) and facets."""
    X, Y = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float), indexing="ij")
    sheet = np.stack([X.ravel(), Y.ravel(), np.zeros(n * n)], axis=-1)
    ids = np.arange(n * n).reshape(n, n)
    quads = np.stack([ids[:-1, :-1].ravel(), ids[1:, :-1].ravel(), ids[1:, 1:].ravel(), ids[:-1, 1:].ravel()], axis=1)
    tri = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return np.vstack([sheet, sheet + [0.0, 0.0, 2.0]]), np.vstack([tri, tri[:, ::-1] + n * n])


def far(repeats: int, n: int = 40) -> list[str]:
    x0, facets = sheets(n)
    facing = self_contact.unit_normals(x0, facets, 1.0)
    moves = {}
    for drop in (40.0, 160.0):  # the upper sheet down through the lower one
        dx = np.zeros_like(x0)
        dx[n * n:, 2] = -drop
        moves[f"upper sheet {drop:g} um through the lower"] = dx
    dx = np.zeros_like(x0)
    dx[:, 0] = 1e5
    moves["both 1e5 um along together (no pair meets)"] = dx
    rows = []
    for label, dx in moves.items():
        times = {"limit": [], "search": []}
        for _ in range(repeats):
            t = time.perf_counter()
            share = self_contact.step_fraction(x0, x0 + dx, facets, 1.0, 1.0, 0.01)
            times["limit"].append(time.perf_counter() - t)
            t = time.perf_counter()
            # every sub-move's search and their union, as the limit made them before it stopped early
            cap = min(1.0, self_contact.SUB_MOVES_AT_MOST * reach_of(x0, facets) / float(np.abs(dx).max()))
            self_contact.crossing_candidates(x0, cap * dx, facets, 1.0, facing)
            times["search"].append(time.perf_counter() - t)
        limit, every = (statistics.median(times[k]) for k in ("limit", "search"))
        rows.append(f"| {label} | {share:.4g} | {limit:.2f} | {every:.2f} | {limit / every:.3f} |")
    return rows


def reach_of(x0: np.ndarray, facets: np.ndarray, depth: float = 1.0) -> float:
    """um: one sub-move's reach, half the largest facet's radius plus the depth."""
    corners = x0[facets]
    return (float(np.linalg.norm(corners - corners.mean(axis=1, keepdims=True), axis=2).max()) + depth) / 2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["share", "search", "far"], default=None)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(header("bench/self_contact.py", "1 rank"))
    if args.only in (None, "share"):
        print("| scene | ends at tau | Newton its (kept steps) | most pairs | Newton solves (s) | self-contact (s) | share |")
        print("|---|---|---|---|---|---|---|")
        for label, overrides in SCENES.items():
            print(share(label, overrides), flush=True)
    if args.only in (None, "search"):
        print("| surface nodes | spacing (um) | pairs | find_pairs (ms, median) | per node (us) |")
        print("|---|---|---|---|---|")
        print("\n".join(search([1_000, 3_000, 10_000, 30_000, 100_000, 300_000], args.repeats)), flush=True)
    if args.only in (None, "far"):
        print("| move | step share | step limit (s, median) | every sub-move's search and union (s) | ratio |")
        print("|---|---|---|---|---|")
        print("\n".join(far(args.repeats)), flush=True)


if __name__ == "__main__":
    main()
