"""Fits (issue 25, part 2): the forward runs of a 2D fit of three parameters to a synthetic target,
with the adjoint Jacobian against scipy's forward differences of full runs (``jac="2-point"``).

The target is h and g at tau 1.2 and 1.9 of the 2D reference (``configs/cross_section_2d.yaml``,
the default preset) at its own alpha = 4, rate_ac = 0.6 and nu = 0.3, from a plain run (a load step
ending at 1.2: ``load.stops``). Both fits start 30 % away from each (alpha 5.2, rate_ac 0.42, nu
0.21) within the same bounds, with the same trust-region reflective solver and tolerances; each
counts its forward runs (every distinct parameter vector run once) and its wall time. Printed: both
fits' runs, time, fitted values and their relative error, and the ratio of runs.

``--case outline``: three field parameters, of a graded constriction and elongation (each a sigmoid
of the distance from the midline in cells, steepness 0.5 per cell: the constriction's half width and
steepness, the elongation's half width), fitted to a synthetic measured outline, the ventral half of
the apical section at tau 1.5 of the same scene at half widths 8 and 10 cells and the constriction's
steepness 0.5 per cell (every second point), from 15 % away (a misfit of distances is not
convex: docs/guide/fitting.md).

    .venv/bin/python bench/fit.py                 # about 2 min on 1 core
    .venv/bin/python bench/fit.py --case outline  # about 3 min
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import yaml
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from common import header  # noqa: E402

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.fitting.runner import fit  # noqa: E402
from vfurrow_fenicsx.model.simulation import Simulation  # noqa: E402
from vfurrow_fenicsx.runs.runner import run  # noqa: E402
from vfurrow_fenicsx.runs.sensitivity import outline_section  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "cross_section_2d.yaml"
TRUE = {"active.alpha": 4.0, "active.rate_ac": 0.6, "material.nu": 0.3}
BOUNDS = {"active.alpha": [1.0, 12.0], "active.rate_ac": [0.2, 1.2], "material.nu": [0.05, 0.45]}
TAUS = (1.2, 1.9)
PROFILE = ["output.xdmf=false", *(f"activation.{s}.{k}" for s in ("constriction", "elongation")
                                   for k in ("profile=sigmoid", "unit=cells", "cell_width=6.5", "steepness=0.5"))]
OUTLINE_TRUE = {"activation.constriction.half_width": 8.0, "activation.constriction.steepness": 0.5,
                "activation.elongation.half_width": 10.0}
OUTLINE_BOUNDS = {"activation.constriction.half_width": [3.0, 14.0], "activation.constriction.steepness": [0.1, 2.0],
                  "activation.elongation.half_width": [3.0, 16.0]}
OUTLINE_TAU = 1.5


def _compare(path: Path, root: Path, truth: dict[str, float]) -> None:
    """Both fits of the fit file at ``path``: their runs, times, answers and the ratio of runs."""
    print("| Jacobian | forward runs | wall time (s) | status | " + " | ".join(truth) + " | max relative error |")
    print("|---|---|---|---|" + "---|" * len(truth) + "---|")
    found, walls = {}, {}
    for jacobian in ("adjoint", "2-point"):
        t0 = time.perf_counter()
        result = fit(path, root / jacobian, MPI.COMM_SELF, jacobian=jacobian)
        wall = time.perf_counter() - t0
        error = max(abs(result.fitted[k] / v - 1) for k, v in truth.items())
        found[jacobian], walls[jacobian] = result.forward_runs, wall
        print(f"| {jacobian} | {result.forward_runs} | {wall:.1f} | {result.status} | "
              + " | ".join(f"{result.fitted[k]:.8g}" for k in truth) + f" | {error:.1e} |")
    print(f"forward runs, adjoint / 2-point: {found['adjoint']} / {found['2-point']} = "
          f"{found['adjoint'] / found['2-point']:.2f}; wall time {walls['adjoint'] / walls['2-point']:.2f}")


def outline_case(root: Path, away: float) -> None:
    keys = [*PROFILE, *(f"{k}={v}" for k, v in OUTLINE_TRUE.items()), f"load.tau_end={OUTLINE_TAU}", "load.steps=15"]
    sim = Simulation(load_scene(CONFIG, keys), MPI.COMM_SELF)
    for tau in np.linspace(0.1, OUTLINE_TAU, 15):
        sim.apply_tau(tau)
        assert sim.solve_step().converged
    section = outline_section(sim)
    sim.destroy()
    points = section[section[:, 1] < -20][::2]
    start = {k: v * (1 - away) for k, v in OUTLINE_TRUE.items()}
    path = root / "outline.yaml"
    path.write_text(yaml.safe_dump({
        "name": "bench_outline", "base": str(CONFIG), "set": PROFILE, "max_runs": 200,
        "parameters": {k: {"bounds": OUTLINE_BOUNDS[k], "start": start[k]} for k in OUTLINE_TRUE},
        "target": [{"tau": OUTLINE_TAU, "outline": points.tolist()}]}))
    print(f"target: the apical outline at tau {OUTLINE_TAU:g} of " + ", ".join(f"{k} {v:g}" for k, v in OUTLINE_TRUE.items())
          + f" ({len(points)} points of the ventral half)")
    print("start: " + ", ".join(f"{k} {v:.6g}" for k, v in start.items()))
    _compare(path, root, OUTLINE_TRUE)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("observables", "outline"), default="observables")
    ap.add_argument("--away", type=float, default=None,
                    help="the start's relative distance from the truth (0.3; 0.15 for the outline)")
    args = ap.parse_args()
    print(header("bench/fit.py", f"1 rank, case {args.case}"))
    with tempfile.TemporaryDirectory() as scratch:
        if args.case == "outline":
            outline_case(Path(scratch), 0.15 if args.away is None else args.away)
            return
        away = 0.3 if args.away is None else args.away
        start = {k: v * (1 + away) if k == "active.alpha" else v * (1 - away) for k, v in TRUE.items()}
        root = Path(scratch)
        truth = run(load_scene(CONFIG, ["output.xdmf=false", "load.stops=[1.2]"]), root / "truth", MPI.COMM_SELF,
                    overwrite=True)
        assert truth.ok, truth.reason
        rows = {round(r["tau"], 12): r for r in truth.rows}
        target = [{"tau": t, "h": float(rows[t]["h"]), "g": float(rows[t]["g"])} for t in TAUS]
        path = root / "fit.yaml"
        path.write_text(yaml.safe_dump({
            "name": "bench_fit", "base": str(CONFIG), "set": ["output.xdmf=false"], "max_runs": 200,
            "parameters": {k: {"bounds": BOUNDS[k], "start": start[k]} for k in TRUE}, "target": target}))
        print(f"target (alpha {TRUE['active.alpha']:g}, rate_ac {TRUE['active.rate_ac']:g}, nu {TRUE['material.nu']:g}): "
              + "; ".join(f"tau {t['tau']:g}: h {t['h']:.6g}, g {t['g']:.6g}" for t in target))
        print("start: " + ", ".join(f"{k} {v:.6g}" for k, v in start.items()))
        _compare(path, root, TRUE)


if __name__ == "__main__":
    main()
