"""Benchmark: cost growth of issue 8, section 1: time per Newton iteration and peak memory against dofs.

Runs a ladder of meshes of the reference scene ``configs/alpha4.yaml`` (Q1 by default,
``mesh.size`` from 9 down to 1.6 um: about 12k to 360k dofs) with a short load (``load.tau_end``
0.1 in one step, no XDMF: 15 to 37 Newton iterations over the contact sweeps), for each linear
solver (``lu``: the default MUMPS options of ``vfurrow_fenicsx/config/schema.py``; ``gamg``: CG + GAMG
with the rigid body modes, ``ksp_rtol`` 1e-10, since with 1e-8 Newton stalls once contact holds)
and rank count. Every point is its own one-case study (written to ``OUT/studies/``) run by the
study runner as its own process, ``[mpirun -n R] python -m vfurrow_fenicsx study FILE --case 0
--output OUT/<solver>_r<R>/q<degree>_s<size> -q --resume`` (a completed point is skipped when
the script runs again; ``--force`` runs it again). From each ``run.json``: dofs, setup_time,
the time per Newton iteration (sum of steps[].wall / sum of steps[].iterations), the peak
resident memory (peak_memory_mb: the largest rank's; peak_memory_total_mb: the sum over the
ranks), and beside them the script's own sample (once a second) of the summed resident memory
of the point's whole process tree (mpirun included).

Exponents: least squares of log(time per iteration) and log(memory) on log(dofs), per solver
and rank count, over all points and over the points with at least ``--fit-from`` dofs (the
asymptotic range: a small mesh's memory is mostly the Python process). The 2-rank speed-up is
the 1-rank time per iteration over the 2-rank one at the same size. Then the largest scene within
``--memory-limit`` and what a 10x finer mesh needs, from the fitted exponents.

Guards (the machine has 24 GiB and two cores): a point is skipped when its memory, extrapolated
from the smaller points of the same solver and ranks, would exceed ``--memory-limit`` GiB, or
its wall time ``--max-case-time`` s or the time left of ``--budget``; a running point is stopped
(its process group, SIGTERM) when the machine's available memory falls below ``--min-available``
GiB or it runs past ``--timeout``. OMP_NUM_THREADS and OPENBLAS_NUM_THREADS are 1 (``--threads``):
one core per rank, so that 1 and 2 ranks compare.

    .venv/bin/python bench/cost_growth.py --quick                 # sizes 12 and 9, to check the script
    .venv/bin/python bench/cost_growth.py                         # the ladder: lu and gamg on 1 and 2 ranks
    .venv/bin/python bench/cost_growth.py --solver gamg --ranks 2 --sizes 1.4 1.2
    .venv/bin/python bench/cost_growth.py --table-only            # table, fits and plot of the folders as they are
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from vfurrow_fenicsx.runs.statuses import COMPLETED, MISSING  # the standard library only

# The script itself imports neither dolfinx nor mpi4py (no MPI in the process that starts
# mpirun); a point's mesh is built and counted in a subprocess (MESH).
ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "configs" / "alpha4.yaml"
LADDER = [9.0, 6.0, 4.5, 3.2, 2.5, 2.0, 1.6]  # Q1: about 12k, 27k, 48k, 97k, 147k, 229k, 361k dofs
QUICK = [12.0, 9.0]
SOLVERS = {
    "lu": ["solver.petsc_options.pc_type=lu"],  # preonly + MUMPS LU, as section 6 measured it
    "ldlt": [],  # the defaults since 2026-12-18: preonly + MUMPS LDL^T (bench/README.md section 12)
    "gamg": ["solver.petsc_options.ksp_type=cg", "solver.petsc_options.pc_type=gamg",
             "solver.petsc_options.ksp_max_it=1000",  # + ksp_rtol (--gamg-rtol)
             "solver.petsc_options.ksp_converged_reason=true"],  # the CG iterations of every solve, in the log
}
LABELS = {"lu": "LU (MUMPS)", "ldlt": "LDL^T (MUMPS)", "gamg": "CG + GAMG"}
COLUMNS = ("solver", "ranks", "Q", "size", "dofs", "status", "newton", "cuts", "CG its", "setup s", "wall s", "s/it",
           "peak MiB", "sum MiB", "tree MiB", "speed-up", "cpu share", "load")


# --------------------------------------------------------------------------- the points
def point_name(solver: str, ranks: int, degree: int, size: float) -> str:
    return f"{solver}_r{ranks}_q{degree}_s{size:g}"


def point_folder(out: Path, solver: str, ranks: int, degree: int, size: float) -> Path:
    return out / f"{solver}_r{ranks}" / f"q{degree}_s{size:g}"


def common_set(args) -> list[str]:
    return [f"load.tau_end={args.tau_end:g}", f"load.steps={args.steps}", "output.xdmf=false", *args.set]


def solver_set(args, solver: str) -> list[str]:
    return SOLVERS[solver] + ([f"solver.petsc_options.ksp_rtol={args.gamg_rtol:g}"] if solver == "gamg" else [])


def write_study(out: Path, args, solver: str, ranks: int, degree: int, size: float) -> Path:
    """The one-case study of a point (OUT/studies/<name>.yaml); rewritten only when it changes."""
    name = point_name(solver, ranks, degree, size)
    source = {"name": f"cost_growth_{name}", "base": str(SCENE), "ranks": ranks,
              "set": [*common_set(args), *solver_set(args, solver)],
              "sweep": {"cases": [{"mesh.degree": degree, "mesh.size": size}]}}
    path = out / "studies" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# written by bench/cost_growth.py: one point of the cost-growth ladder\n" + yaml.safe_dump(
        source, sort_keys=False, default_flow_style=None)
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return path


MESH = """
import json, sys, time
import numpy as np
from mpi4py import MPI
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.meshing import cached_msh
scene = load_scene(sys.argv[1], sys.argv[2:])
t0 = time.perf_counter()
path = cached_msh(scene.geometry, scene.mesh, MPI.COMM_SELF)
nodes = np.load(path.with_suffix(".structure.npy"), mmap_mode="r").shape[0]
print(json.dumps({"nodes": int(nodes), "seconds": time.perf_counter() - t0, "path": str(path)}))
"""


def mesh_dofs(args, degree: int, size: float) -> tuple[int, float]:
    """The point's displacement dofs (3 per node) and the time to build its mesh into the cache
    (about 0 when cached): meshes are made here, so that no run's memory or setup time has them."""
    cmd = [sys.executable, "-c", MESH, str(SCENE), *common_set(args), f"mesh.degree={degree}", f"mesh.size={size:g}"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if done.returncode != 0:
        raise SystemExit(f"error: the mesh of size {size:g} (Q{degree}): {done.stderr.strip().splitlines()[-1:]}")
    info = json.loads(done.stdout.strip().splitlines()[-1])
    return 3 * info["nodes"], info["seconds"]


def read_point(out: Path, solver: str, ranks: int, degree: int, size: float) -> dict | None:
    """The measured figures of a point from its run.json (None when it has none)."""
    folder = point_folder(out, solver, ranks, degree, size)
    records = sorted((folder / "cases").glob("*/run.json"))
    if not records:
        return None
    record = json.loads(records[0].read_text())
    steps = record.get("steps", [])
    its = sum(int(s.get("iterations", 0)) for s in steps)
    wall = sum(float(s.get("wall", 0.0)) for s in steps)
    krylov = [int(m.group(1)) for m in re.finditer(r"Linear \S+ solve \S+ due to \S+ iterations (\d+)",
                                                  _text(folder / "cost_growth.log"))]
    extra = {}
    side = folder / "cost_growth.json"
    if side.is_file():
        extra = json.loads(side.read_text())
    return {
        "solver": solver, "ranks": ranks, "degree": degree, "size": size,
        "status": record.get("status", "unknown"), "reason": " ".join(str(record.get("reason") or "").split()),
        "dofs": int(record.get("dofs") or extra.get("dofs") or 0), "steps": len(steps),
        "iterations": its, "per_step": [int(s.get("iterations", 0)) for s in steps],
        "linear_solves": sum(int(s.get("linear_solves", 0)) for s in steps),
        "cuts": len(record.get("failed_attempts", [])), "setup": float(record.get("setup_time") or math.nan),
        "wall": float(record.get("wall_time") or math.nan), "step_wall": wall,
        "per_it": wall / its if its else math.nan,
        "peak_mb": float(record.get("peak_memory_mb") or math.nan),
        "total_mb": float(record.get("peak_memory_total_mb") or math.nan),
        "tree_mb": float(extra.get("tree_peak_mb", math.nan)), "load": extra.get("load_before", ""),
        "threads": extra.get("threads"), "krylov": krylov,
        # the CPU the ranks got: the tree's CPU seconds over (the point's wall seconds x ranks)
        "cpu_share": extra.get("tree_cpu_s", math.nan) / (extra.get("seconds", math.nan) * ranks) if extra else math.nan,
    }


def _text(path: Path) -> str:
    try:
        return path.read_text(errors="replace")
    except OSError:
        return ""


# --------------------------------------------------------------------------- running a point
def _tree(root: int) -> dict[int, tuple[int, float]]:
    """A process and all its descendants: pid -> (resident pages, CPU seconds so far), from /proc
    (mpirun's proxies put the ranks in process groups of their own)."""
    parent, usage = {}, {}
    tick = os.sysconf("SC_CLK_TCK")
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        # the fields after the name: ppid is the 2nd, utime and stime the 12th and 13th, rss the 22nd
        parent[int(entry)] = int(fields[1])
        usage[int(entry)] = (int(fields[21]), (int(fields[11]) + int(fields[12])) / tick)
    tree, grown = {root}, True
    while grown:
        more = {pid for pid, ppid in parent.items() if ppid in tree} - tree
        tree |= more
        grown = bool(more)
    return {pid: usage[pid] for pid in tree if pid in usage}


def _available_gib() -> float:
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) / 2**20
    return math.inf


def _mtimes(folder: Path) -> dict[str, float]:
    return {str(p): p.stat().st_mtime for p in (folder / "cases").glob("*/run.json")}


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def run_point(study: Path, folder: Path, ranks: int, args, dofs: int) -> tuple[int, str, float, float, float]:
    """Run a point's one-case study as its own process group; (exit status, why it was stopped
    or '', wall s, sampled peak MiB of the process tree, its CPU seconds, sampled once a second)."""
    cmd = [sys.executable, "-m", "vfurrow_fenicsx", "study", str(study), "--case", "0", "--output", str(folder), "-q"]
    if not args.force:
        cmd.append("--resume")  # skips a completed point (same scene)
    if ranks > 1:
        mpirun = Path(sys.executable).parent / "mpirun"
        cmd = [str(mpirun) if mpirun.is_file() else shutil.which("mpirun") or "mpirun", "-n", str(ranks), *cmd]
    env = dict(os.environ, OMP_NUM_THREADS=str(args.threads), OPENBLAS_NUM_THREADS=str(args.threads))
    folder.mkdir(parents=True, exist_ok=True)
    log = (folder / "cost_growth.log.new").open("w")  # kept as cost_growth.log when the point ran (main)
    log.write(" ".join(cmd) + "\n")
    log.flush()
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    peak, stopped, cpu = 0.0, "", {}
    page = os.sysconf("SC_PAGE_SIZE") / 2**20
    try:
        while proc.poll() is None:
            tree = _tree(proc.pid)
            peak = max(peak, sum(rss for rss, _ in tree.values()) * page)
            cpu.update({pid: seconds for pid, (_, seconds) in tree.items()})
            if not stopped and _available_gib() < args.min_available:
                stopped = f"stopped: available memory below {args.min_available:g} GiB at {peak / 1024:.1f} GiB"
            if not stopped and time.perf_counter() - t0 > args.timeout:
                stopped = f"stopped: past --timeout {args.timeout:g} s"
            if stopped:
                _stop(proc)
                break
            time.sleep(1.0)
    except BaseException:
        _stop(proc)
        raise
    finally:
        proc.wait()
        log.close()
    return proc.returncode, stopped, time.perf_counter() - t0, peak, sum(cpu.values())


def _stop(proc: subprocess.Popen) -> None:
    """SIGTERM to the point's own process group (it was started in a new session), then SIGKILL."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=15)
            return
        except subprocess.TimeoutExpired:
            continue


# --------------------------------------------------------------------------- fits
def fit(x: list[float], y: list[float]) -> tuple[float, float]:
    """Least squares of log y = log c + p log x: (p, c); nan with fewer than two points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 2:
        return math.nan, math.nan
    p, logc = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)
    return float(p), float(math.exp(logc))


def extrapolate(points: list[dict], key: str, dofs: float, top: int = 3) -> float:
    """``key`` at ``dofs`` from the power law through the largest ``top`` completed points."""
    done = [p for p in points if p["status"] == COMPLETED and math.isfinite(p[key])]
    done = sorted(done, key=lambda p: p["dofs"])[-top:]
    if len(done) < 2:
        return math.nan
    p, c = fit([q["dofs"] for q in done], [q[key] for q in done])
    return c * dofs**p


# --------------------------------------------------------------------------- output
def _fmt(value, spec: str) -> str:
    return "" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


def table_rows(points: list[dict]) -> list[dict[str, str]]:
    serial = {(p["solver"], p["degree"], p["size"]): p for p in points if p["ranks"] == 1}
    rows = []
    for p in points:
        one = serial.get((p["solver"], p["degree"], p["size"]))
        speed = one["per_it"] / p["per_it"] if p["ranks"] > 1 and one and p["status"] == one["status"] == COMPLETED \
            else math.nan
        its = "+".join(map(str, p["per_step"])) + (f"={p['iterations']}" if len(p["per_step"]) > 1 else "")
        rows.append({"solver": p["solver"], "ranks": str(p["ranks"]), "Q": str(p["degree"]), "size": f"{p['size']:g}",
                     "dofs": str(p["dofs"]), "status": p["status"], "newton": its, "cuts": str(p["cuts"]),
                     "CG its": f"{np.mean(p['krylov']):.0f} ({max(p['krylov'])})" if p["krylov"] else "",
                     "setup s": _fmt(p["setup"], ".1f"), "wall s": _fmt(p["wall"], ".1f"), "s/it": _fmt(p["per_it"], ".3f"),
                     "peak MiB": _fmt(p["peak_mb"], ".0f"), "sum MiB": _fmt(p["total_mb"], ".0f"),
                     "tree MiB": _fmt(p["tree_mb"], ".0f"), "speed-up": _fmt(speed, ".2f"),
                     "cpu share": _fmt(p["cpu_share"], ".2f"), "load": p["load"]})
    return rows


def text_table(rows: list[dict[str, str]]) -> str:
    widths = {c: max(len(c), *(len(r[c]) for r in rows)) for c in COLUMNS}
    lines = ["  ".join(c.rjust(widths[c]) for c in COLUMNS)]
    lines += ["  ".join(r[c].rjust(widths[c]) for c in COLUMNS) for r in rows]
    return "\n".join(lines)


def series(points: list[dict]) -> dict[tuple[str, int, int], list[dict]]:
    out: dict[tuple[str, int, int], list[dict]] = {}
    for p in points:
        if p["status"] == COMPLETED:
            out.setdefault((p["solver"], p["ranks"], p["degree"]), []).append(p)
    return {k: sorted(v, key=lambda p: p["dofs"]) for k, v in out.items()}


def fits(points: list[dict], fit_from: int) -> list[dict]:
    """Exponents per solver, ranks and degree: time per iteration, peak (largest rank) and summed memory."""
    rows = []
    for (solver, ranks, degree), pts in series(points).items():
        for label, sel in (("all", pts), (f">= {fit_from}", [p for p in pts if p["dofs"] >= fit_from])):
            if len(sel) < 2:
                continue
            d = [p["dofs"] for p in sel]
            a, ca = fit(d, [p["per_it"] for p in sel])
            b, cb = fit(d, [p["total_mb"] for p in sel])
            bp, _ = fit(d, [p["peak_mb"] for p in sel])
            rows.append({"solver": solver, "ranks": ranks, "degree": degree, "range": label, "n": len(sel),
                         "dofs": f"{min(d)}-{max(d)}", "a": a, "ca": ca, "b": b, "cb": cb, "b_peak": bp})
    return rows


def print_fits(rows: list[dict]) -> None:
    print("\nfitted exponents (least squares on log-log): s/it ~ dofs^a, memory ~ dofs^b "
          "(b: summed over ranks; b peak: the largest rank)")
    print(f"  {'solver':6s} {'ranks':>5s} {'Q':>2s} {'points':>12s} {'n':>2s} {'dofs':>15s} {'a':>6s} {'b':>6s} {'b peak':>6s}")
    for r in rows:
        print(f"  {r['solver']:6s} {r['ranks']:5d} {r['degree']:2d} {r['range']:>12s} {r['n']:2d} {r['dofs']:>15s} "
              f"{r['a']:6.2f} {r['b']:6.2f} {r['b_peak']:6.2f}")


def print_outlook(points: list[dict], args) -> None:
    """Largest scene within --memory-limit, and a 10x finer mesh, from the largest points' power laws."""
    groups = series(points)
    if not groups:
        return
    sizes = sorted({(p["size"], p["dofs"]) for p in points if p["dofs"] and p["degree"] == 1})
    k, kc = fit([s for s, _ in sizes], [d for _, d in sizes])  # dofs ~ kc size^k (Q1)
    print(f"\noutlook (power laws through the 3 largest completed points of each series; Q1 dofs ~ {kc:.3g} "
          f"size^{k:.2f})")
    limit = args.memory_limit * 1024
    for (solver, ranks, degree), pts in groups.items():
        if len(pts) < 2:
            continue
        top = pts[-3:]
        b, cb = fit([p["dofs"] for p in top], [p["total_mb"] for p in top])
        a, ca = fit([p["dofs"] for p in top], [p["per_it"] for p in top])
        last = pts[-1]
        n_max = (limit / cb) ** (1 / b) if b > 0 else math.inf
        size_max = (n_max / kc) ** (1 / k) if degree == 1 and math.isfinite(n_max) else math.nan
        print(f"  {solver} {ranks} rank(s) Q{degree}: local a {a:.2f}, b {b:.2f}; largest measured {last['dofs']} dofs "
              f"({last['per_it']:.2f} s/it, {last['total_mb'] / 1024:.2f} GiB); {args.memory_limit:g} GiB at about "
              f"{n_max:.3g} dofs (size {size_max:.2f} um, {ca * n_max**a:.1f} s/it)")
        for what, factor in (("10x the dofs", 10.0), ("10x smaller size (100x dofs)", 100.0)):
            n = last["dofs"] * factor
            print(f"      {what}: {n:.3g} dofs -> {last['total_mb'] / 1024 * factor**b:.0f} GiB, "
                  f"{last['per_it'] * factor**a:.0f} s/it on {ranks} rank(s)")


def plot(points: list[dict], fit_from: int, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(12, 5))
    styles = {("lu", 1): ("C0", "o", "-"), ("lu", 2): ("C0", "s", "--"), ("gamg", 1): ("C1", "o", "-"),
              ("gamg", 2): ("C1", "s", "--")}
    for (solver, ranks, degree), pts in series(points).items():
        colour, marker, line = styles.get((solver, ranks), ("C2", "^", ":"))
        if degree != 1:
            colour = "C2" if solver == "lu" else "C3"
        d = np.array([p["dofs"] for p in pts], float)
        for ax, key, scale in ((ax_t, "per_it", 1.0), (ax_m, "total_mb", 1 / 1024)):
            y = np.array([p[key] for p in pts]) * scale
            sel = d >= fit_from if (d >= fit_from).sum() >= 2 else np.ones_like(d, bool)
            e, c = fit(d[sel], y[sel])
            label = f"{LABELS[solver]}, {ranks} rank{'s' if ranks > 1 else ''}, Q{degree}"
            label += f": exponent {e:.2f}" if math.isfinite(e) else ""
            ax.loglog(d, y, marker=marker, color=colour, linestyle="none", label=label)
            if math.isfinite(e):
                xs = np.geomspace(d[sel].min(), d.max(), 20)
                ax.loglog(xs, c * xs**e, color=colour, linestyle=line, linewidth=1)
    ax_t.set(xlabel="dofs", ylabel="wall time per Newton iteration (s)", title="time per Newton iteration")
    ax_m.set(xlabel="dofs", ylabel="peak resident memory, summed over ranks (GiB)", title="peak memory")
    ax_m.axhline(24, color="grey", linestyle=":", linewidth=1)
    ax_m.text(ax_m.get_xlim()[0] * 1.05, 24 * 1.05, "24 GiB (this machine)", color="grey", fontsize=8)
    for ax in (ax_t, ax_m):
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------- main
def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2], help="MPI ranks per run (default 1 2)")
    ap.add_argument("--solver", nargs="+", choices=sorted(SOLVERS), default=["lu", "gamg"], help="default lu gamg")
    ap.add_argument("--sizes", type=float, nargs="+", help=f"mesh.size ladder, um (default {' '.join(map(str, LADDER))})")
    ap.add_argument("--degree", type=int, choices=(1, 2), default=1, help="mesh.degree (default 1)")
    ap.add_argument("--quick", action="store_true", help=f"sizes {' '.join(map(str, QUICK))} into OUT_quick, to check the script")
    ap.add_argument("--output", default="results/cost_growth", help="folder of the points (default results/cost_growth)")
    ap.add_argument("--plot", help="PNG (default docs/figures/cost_growth.png; OUT/cost_growth.png with --quick)")
    ap.add_argument("--tau-end", type=float, default=0.1, help="load.tau_end (default 0.1)")
    ap.add_argument("--steps", type=int, default=1, help="load.steps (default 1)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="another scene override, repeatable")
    ap.add_argument("--gamg-rtol", type=float, default=1e-10,
                    help="ksp_rtol of CG + GAMG (default 1e-10: with 1e-8 Newton stalls at |R| ~ 1e-7 once contact holds)")
    ap.add_argument("--threads", type=int, default=1, help="OMP/OpenBLAS threads per rank (default 1)")
    ap.add_argument("--memory-limit", type=float, default=20.0, help="GiB a point may be predicted to need (default 20)")
    ap.add_argument("--min-available", type=float, default=1.5, help="stop a point below this available GiB (default 1.5)")
    ap.add_argument("--max-case-time", type=float, default=900.0, help="skip a point predicted to take longer, s (900)")
    ap.add_argument("--timeout", type=float, default=1500.0, help="stop a point running longer, s (default 1500)")
    ap.add_argument("--budget", type=float, default=math.inf, help="skip points predicted to end past this many s")
    ap.add_argument("--fit-from", type=int, default=40000, help="the asymptotic fits use points with this many dofs")
    ap.add_argument("--force", action="store_true", help="run completed points again")
    ap.add_argument("--table-only", action="store_true", help="do not run: the table, fits and plot of the folders")
    args = ap.parse_args()

    sizes = sorted(args.sizes or (QUICK if args.quick else LADDER), reverse=True)  # small meshes first
    out = Path(args.output + ("_quick" if args.quick else ""))
    if not out.is_absolute():
        out = ROOT / out
    plot_path = Path(args.plot) if args.plot else (out / "cost_growth.png" if args.quick else
                                                   ROOT / "docs" / "figures" / "cost_growth.png")
    started = datetime.datetime.now(datetime.UTC)
    t_start = time.perf_counter()
    mem_total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    print(f"# cost growth: {' '.join(sys.argv)}")
    print(f"# {started:%Y-%m-%d %H:%M} UTC, {platform.node()}, {os.cpu_count()} cores, {mem_total:.1f} GiB, "
          f"Python {platform.python_version()}; load {_load()}; {args.threads} thread(s) per rank")
    print(f"# scene {SCENE.relative_to(ROOT)}, Q{args.degree}, {' '.join(common_set(args))}; out {out}")
    for solver in args.solver:
        print(f"# {solver}: {' '.join(solver_set(args, solver)) or 'the default solver options (MUMPS LU)'}")

    configs = [(s, r) for s in args.solver for r in sorted(args.ranks)]
    points: list[dict] = []
    skipped: set[tuple[str, int]] = set()
    for size in sizes:
        if not args.table_only:
            dofs, built = mesh_dofs(args, args.degree, size)
            if built > 0.5:
                print(f"  mesh size {size:g}: {dofs} dofs, built in {built:.1f} s")
        for solver, ranks in configs:
            folder = point_folder(out, solver, ranks, args.degree, size)
            if not args.table_only:
                mine = [p for p in points if (p["solver"], p["ranks"]) == (solver, ranks)]
                mem = extrapolate(mine, "total_mb", dofs) / 1024
                wall = extrapolate(mine, "wall", dofs)
                left = args.budget - (time.perf_counter() - t_start)
                why = ("a smaller point was skipped or stopped" if (solver, ranks) in skipped else
                       f"predicted {mem:.1f} GiB > --memory-limit {args.memory_limit:g}" if mem > args.memory_limit else
                       f"predicted {wall:.0f} s > --max-case-time {args.max_case_time:g}" if wall > args.max_case_time else
                       f"predicted {wall:.0f} s > {left:.0f} s left of --budget" if wall > left else "")
                if why:
                    skipped.add((solver, ranks))
                    print(f"  skip {point_name(solver, ranks, args.degree, size)} ({dofs} dofs): {why}")
                    continue
                study = write_study(out, args, solver, ranks, args.degree, size)
                load, before = _load(), _mtimes(folder)
                rc, stopped, seconds, tree, cpu = run_point(study, folder, ranks, args, dofs)
                side = {"dofs": dofs, "tree_peak_mb": tree, "tree_cpu_s": cpu, "load_before": load, "load_after": _load(),
                        "seconds": seconds, "exit_status": rc, "stopped": stopped, "threads": args.threads,
                        "when": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")}
                if _mtimes(folder) != before:  # it ran (a point completed before keeps its own sample and log)
                    (folder / "cost_growth.json").write_text(json.dumps(side, indent=2))
                    (folder / "cost_growth.log.new").replace(folder / "cost_growth.log")
                else:
                    (folder / "cost_growth.log.new").unlink(missing_ok=True)
                p = read_point(out, solver, ranks, args.degree, size)
                state = p["status"] if p else MISSING
                print(f"  {point_name(solver, ranks, args.degree, size)}: {dofs} dofs, {state} in {seconds:.0f} s"
                      + (f", {p['iterations']} Newton its, {p['per_it']:.3f} s/it, {p['total_mb']:.0f} MiB" if p else "")
                      + (f"; {stopped}" if stopped else "") + (f" (exit {rc})" if rc not in (0,) else ""), flush=True)
                if stopped or state != COMPLETED:
                    skipped.add((solver, ranks))
            p = read_point(out, solver, ranks, args.degree, size)
            if p is not None:
                points.append(p)

    if not points:
        print("no points")
        return 1
    print(f"\n# {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC; load {_load()}; "
          f"{time.perf_counter() - t_start:.0f} s\n")
    print("s/it: sum of steps[].wall / sum of Newton iterations; peak MiB: the largest rank's peak RSS; sum MiB: "
          "summed over ranks; tree MiB: sampled RSS of the whole process tree; speed-up: 1-rank s/it / this s/it; "
          "CG its: mean (max) Krylov iterations per linear solve; cpu share: the process tree's CPU seconds over "
          "(wall x ranks), 1 = a core per rank all the time (MPI ranks busy-wait, so it overstates work)\n")
    print(text_table(table_rows(points)))
    failed = [p for p in points if p["status"] != COMPLETED]
    for p in failed:
        print(f"  not completed: {point_name(p['solver'], p['ranks'], p['degree'], p['size'])}: {p['reason']}")
    print_fits(fits(points, args.fit_from))
    print_outlook(points, args)
    title = (f"{SCENE.name}, Q{args.degree}, tau to {args.tau_end:g} in {args.steps} step(s); "
             f"{os.cpu_count()} cores, {mem_total:.0f} GiB; lines: fits over dofs >= {args.fit_from}")
    plot(points, args.fit_from, plot_path, title)
    print(f"\nwrote {plot_path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
