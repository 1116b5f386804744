"""Fits (issue 25, part 2): the forward runs of a 2D fit of three parameters to a synthetic target,
with the adjoint Jacobian against scipy's forward differences of full runs (``jac="2-point"``).

The target is h and g at tau 1.2 and 1.9 of the 2D reference (``configs/cross_section_2d.yaml``,
the default preset) at its own alpha = 4, rate_ac = 0.6 and nu = 0.3, from a plain run (a load step
ending at 1.2: ``load.stops``). Both fits start 30 % away from each (alpha 5.2, rate_ac 0.42, nu
0.21) within the same bounds, with the same trust-region reflective solver and tolerances; each
counts its forward runs (every distinct parameter vector run once) and its wall time. Printed: both
fits' runs, time, fitted values and their relative error, and the ratio of runs.

    .venv/bin/python bench/fit.py                 # about 2 min on 1 core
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
from common import header  # noqa: E402

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.fitting.runner import fit  # noqa: E402
from vfurrow_fenicsx.runs.runner import run  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "cross_section_2d.yaml"
TRUE = {"active.alpha": 4.0, "active.rate_ac": 0.6, "material.nu": 0.3}
BOUNDS = {"active.alpha": [1.0, 12.0], "active.rate_ac": [0.2, 1.2], "material.nu": [0.05, 0.45]}
TAUS = (1.2, 1.9)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--away", type=float, default=0.3, help="the start's relative distance from the truth")
    args = ap.parse_args()
    print(header("bench/fit.py", "1 rank"))
    start = {k: v * (1 + args.away) if k == "active.alpha" else v * (1 - args.away) for k, v in TRUE.items()}
    with tempfile.TemporaryDirectory() as scratch:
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
        print("| Jacobian | forward runs | wall time (s) | status | " + " | ".join(TRUE) + " | max relative error |")
        print("|---|---|---|---|" + "---|" * len(TRUE) + "---|")
        found, walls = {}, {}
        for jacobian in ("adjoint", "2-point"):
            t0 = time.perf_counter()
            result = fit(path, root / jacobian, MPI.COMM_SELF, jacobian=jacobian)
            wall = time.perf_counter() - t0
            error = max(abs(result.fitted[k] / v - 1) for k, v in TRUE.items())
            found[jacobian], walls[jacobian] = result.forward_runs, wall
            print(f"| {jacobian} | {result.forward_runs} | {wall:.1f} | {result.status} | "
                  + " | ".join(f"{result.fitted[k]:.8g}" for k in TRUE) + f" | {error:.1e} |")
        print(f"forward runs, adjoint / 2-point: {found['adjoint']} / {found['2-point']} = "
              f"{found['adjoint'] / found['2-point']:.2f}; wall time {walls['adjoint'] / walls['2-point']:.2f}")


if __name__ == "__main__":
    main()
