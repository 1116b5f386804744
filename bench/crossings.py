"""Benchmark: what the 3D crossings checks cost in a run (model.crossings: the whole surface's
edges through its triangles, each step, apical and basal).

    .venv/bin/python bench/crossings.py                       # the 3D reference (configs/alpha4.yaml), half body
    .venv/bin/python bench/crossings.py --set geometry.symmetry=full

Runs the scene on one rank (``vf.run`` into a temporary folder) with the two crossings observables
timed where the run calls them, so that their share of the run is measured in the same process,
step for step (the machine's load moves both alike); prints the surfaces' sizes, each call's time
(median, min-max), the run's wall and the share. Results are recorded in bench/README.md (section
13a, sixth addendum).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from common import CONFIGS, header

import vfurrow_fenicsx as vf
from vfurrow_fenicsx.runs import observables


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(CONFIGS / "alpha4.yaml"))
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    print(header("crossings", "one rank"))
    calls: dict[str, list[float]] = {"apical_crossings": [], "basal_crossings": []}
    sizes: dict[str, tuple[int, int]] = {}
    for name in calls:
        plain = observables.OBSERVABLES[name]

        def timed(step, plain=plain, name=name):
            t0 = time.perf_counter()
            value = plain(step)
            calls[name].append(time.perf_counter() - t0)
            probe = step.sim.probe(name.split("_")[0])
            sizes[name] = (len(probe.X), len(probe.triangles))
            return value

        observables.OBSERVABLES[name] = timed
    scene = vf.load_scene(args.config, ["output.xdmf=false", *args.overrides])
    print(f"scene {args.config} {' '.join(args.overrides)}")
    with tempfile.TemporaryDirectory() as folder:
        t0 = time.perf_counter()
        result = vf.run(scene, folder)
        wall = time.perf_counter() - t0
    print(f"run: {result.status}, {len(result.rows)} steps, wall {wall:.2f} s")
    spent = 0.0
    for name, times in calls.items():
        nodes, triangles = sizes.get(name, (0, 0))
        spent += sum(times)
        print(f"{name}: {nodes} nodes, {triangles} triangles; {len(times)} calls, "
              f"median {1e3 * statistics.median(times):.1f} ms ({1e3 * min(times):.1f}-{1e3 * max(times):.1f})")
    print(f"both checks: {spent:.2f} s, {spent / wall:.3f} of the run's wall")


if __name__ == "__main__":
    main()
