"""What the benchmark scripts share: the lines they print first (the script, the time, the host,
its CPU, the ranks and the load), the arguments of a script that times one scene, the project's
root and its configs folder, and the source tree of a variant that a script times against
another (``source_tree``)."""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
from pathlib import Path


def cpu_model() -> str:
    return next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")


def load() -> str:
    return " ".join(open("/proc/loadavg").read().split()[:3])


def header(script: str, ranks: str) -> str:
    """Two lines: which script ran when and where, and the machine it shared (``ranks`` as worded)."""
    when = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    return (f"{script}  {when}  {platform.node()}\n"
            f"machine: nproc {os.cpu_count()}, CPU {cpu_model()}, {ranks}, load {load()}")


def scene_arguments(doc: str, config: str, repeats: int, tau: bool = True) -> argparse.Namespace:
    """--config, --set KEY=VALUE (repeated), --repeats and (``tau``) --tau, the load to linearise at."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--config", default=config)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--repeats", type=int, default=repeats)
    if tau:
        ap.add_argument("--tau", type=float, default=1.0, help="active strain load at which to linearise")
    return ap.parse_args()


def paired(a: list[float], b: list[float]) -> str:
    """The ratios a_i / b_i of runs timed side by side: their median (min-max)."""
    ratios = sorted(x / y for x, y in zip(a, b))
    return f"{statistics.median(ratios):.2f} ({ratios[0]:.2f}-{ratios[-1]:.2f})"


ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"  # the shipped scenes the scripts time


def source_tree(spec: str, scratch: Path, label: str) -> Path:
    """A folder whose ``vfurrow_fenicsx/`` is the variant's package."""
    if spec.startswith("git:"):
        dest = scratch / f"src_{label}"
        dest.mkdir()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", spec[4:], "vfurrow_fenicsx"],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
        return dest
    path = Path(spec).resolve()
    if not (path / "vfurrow_fenicsx" / "__init__.py").exists():
        sys.exit(f"{spec}: no vfurrow_fenicsx/ package there")
    return path
