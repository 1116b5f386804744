"""Sensitivities (issue 25, part 1): the cost of every sensitivity of one observable at a load step
against that step's Newton solve, in 2D and 3D.

Each scene is stepped to its end ``--repeats`` times in this process; at the last converged step
(where the state is Newton's own, nothing restored) ``runs.sensitivity.sensitivities`` runs for
one observable with every key that enters the scene's forms, without the differentiability checks
(their cost is printed apart). The step's Newton solve is its ``StepRecord.wall`` (every SNES solve
of the step, the contact's sweeps included). Printed: the medians of each part, and the median
(min-max) of the per-repeat ratio sensitivities / Newton (the machine is shared: compare within
one run).

    .venv/bin/python bench/sensitivity.py                  # about 3 min on 1 core
    .venv/bin/python bench/sensitivity.py --repeats 1
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import CONFIGS, header, paired  # noqa: E402

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.model.simulation import Simulation  # noqa: E402
from vfurrow_fenicsx.runs import sensitivity as sens  # noqa: E402

SCENES = {
    "2D reference (default preset), tau 1.9": ("cross_section_2d.yaml", []),
    "3D reference (default preset), tau 1.9": ("alpha4.yaml", []),
}


def one(config: str, keys: list[str], observable: str) -> dict[str, float]:
    """Step the scene to its end; time the sensitivities of ``observable`` at the last step."""
    sim = Simulation(load_scene(CONFIGS / config, [*keys, "output.xdmf=false"]), MPI.COMM_SELF)
    last = {}

    def on_step(tau, rec):
        last["record"] = rec

    try:
        sim.stepper(on_step=on_step).run()
        rec = last["record"]
        t0 = time.perf_counter()
        rows, t = sens.sensitivities(sim, observables=[observable], check=False)
        total = time.perf_counter() - t0
        t0 = time.perf_counter()
        sens.sensitivities(sim, observables=[observable], check=True)
        checked = time.perf_counter() - t0
        return {"newton": rec.wall, "iterations": rec.iterations, "dofs": sim.dofs, "keys": len(rows),
                "linearise": t.linearise, "dF": t.residual_steps, "adjoint": t.adjoint[observable], "total": total,
                "checks": checked - total, "tau": sim.tau}
    finally:
        sim.destroy()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--observable", default="h_over_g", choices=list(sens.SENSITIVE))
    args = ap.parse_args()
    print(header("bench/sensitivity.py", "1 rank"))
    print(f"observable {args.observable}; every key that enters the scene's forms; times in ms (medians)")
    print("| scene | dofs | keys | Newton solve of the step (iterations) | linearise | dR/dp, all keys | adjoint "
          "(dJ/du + back-solve) | sensitivities, total | ratio to Newton | checks (apart) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, (config, keys) in SCENES.items():
        runs = [one(config, keys, args.observable) for _ in range(args.repeats)]

        def med(name, runs=runs):
            return 1e3 * statistics.median(r[name] for r in runs)

        r0 = runs[0]
        print(f"| {label} | {r0['dofs']} | {r0['keys']} | {med('newton'):.1f} ({r0['iterations']}) | {med('linearise'):.1f} "
              f"| {med('dF'):.1f} | {med('adjoint'):.1f} | {med('total'):.1f} "
              f"| {paired([r['total'] for r in runs], [r['newton'] for r in runs])} | {med('checks'):.1f} |")


if __name__ == "__main__":
    main()
