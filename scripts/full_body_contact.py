"""A full body whose flanks close by self-contact against the half body whose flanks close on the mirror plane.

    .venv/bin/python -P scripts/full_body_contact.py --output results/full_body_contact     # 3D, about 2 min
    .venv/bin/python -P scripts/full_body_contact.py --config configs/cross_section_2d.yaml \\
        --set active.alpha=2 --output results/full_ring_contact                             # 2D, about 40 s

Runs the scene (by default the coarse 3D body of docs/model.md section 9: `configs/alpha4.yaml`,
mesh.size 20, 5 load steps, alpha 1, the exponential wedge) three times on one rank: the full
body with apical self-contact (`geometry.symmetry=full`; `self_contact.surfaces: auto` gives it),
the half body on the full body's mesh as far as it goes, and the half body again to the tau where the full one ended, so
that the two are compared at the same tau at the end (h and g change fast once the flanks have
closed: interpolating between the half body's steps would measure the steps, not the contact).
Prints how each run ended (tau, status, Newton iterations, wall time) and h, g and h/g of the
two at every tau both reached, with the full body's relative difference.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.runs.runner import run
from vfurrow_fenicsx.runs.statuses import COMPLETED

ROOT = Path(__file__).resolve().parents[1]
COARSE_3D = ["mesh.size=20", "load.steps=5", "active.alpha=1", "active.wedge=exponential"]


def _run(config: Path, overrides: list[str], folder: Path):
    t = time.perf_counter()
    res = run(load_scene(config, overrides), folder, MPI.COMM_SELF)
    return res, time.perf_counter() - t


def _ended(label: str, res, seconds: float) -> str:
    its = sum(int(r["newton_iterations"]) for r in res.rows)
    last = res.rows[-1]
    return (f"| {label} | {last['tau']:.5f} | {res.status} | {its} | {seconds:.1f} | "
            f"{last['closure_tau']:.4f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "alpha4.yaml")
    parser.add_argument("--set", dest="overrides", action="append", default=None,
                        help="a scene key for both bodies (default: the coarse 3D body's)")
    parser.add_argument("--output", type=Path, default=None, help="keep the three runs here")
    args = parser.parse_args()
    overrides = COARSE_3D if args.overrides is None else args.overrides
    with tempfile.TemporaryDirectory() as scratch:
        out = args.output or Path(scratch)
        full_keys = [*overrides, "geometry.symmetry=full"]  # its apical self-contact: auto
        full, t_full = _run(args.config, full_keys, out / "full")
        end = float(full.rows[-1]["tau"])
        # the half body on the full body's mesh, which its preset may size otherwise (presets.FULL_BODY_3D)
        half_keys = [*overrides, *load_scene(args.config, full_keys).mesh_keys(), "geometry.symmetry=half"]
        half, t_half = _run(args.config, half_keys, out / "half")
        same, t_same = _run(args.config, [*half_keys, f"load.tau_end={end!r}"], out / "half_to_full_end")
    print("| run | ends at tau | status | Newton its (kept steps) | wall (s) | closure_tau |")
    print("|---|---|---|---|---|---|")
    print(_ended("full body, self-contact", full, t_full))
    print(_ended("half body, mirror plane", half, t_half))
    print(_ended("half body, to the full one's end", same, t_same))
    if full.status != COMPLETED and full.reason:
        print(f"\nfull body: {full.reason}")
    halves = {round(float(r["tau"]), 9): r for r in [*half.rows, *same.rows]}
    print("\n| tau | h full | h half | dh | g full | g half | dg | h/g full | h/g half | pairs |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in full.rows:
        h = halves.get(round(float(r["tau"]), 9))
        if h is None:
            continue
        rel = {k: (float(r[k]) - float(h[k])) / float(h[k]) for k in ("h", "g")}
        print(f"| {r['tau']:.5f} | {r['h']:.4f} | {h['h']:.4f} | {rel['h']:+.3%} | {r['g']:.4f} | {h['g']:.4f} | "
              f"{rel['g']:+.3%} | {r['h_over_g']:.4f} | {h['h_over_g']:.4f} | {int(r['self_contact_pairs'])} |")


if __name__ == "__main__":
    main()
