"""Benchmark: the vitelline contact, its variants, its cost per Newton iteration, its wall time.

One process, one mesh, one machine state: (1) the reference scene with the B-spline and the
faceted membrane (null-space) and with the penalty method; (2) one Newton iteration with the
membrane against the same mesh without it; (3) the reference run's wall time (aim: < 2 min on
2 ranks). See bench/README.md, section 2.

    .venv/bin/python bench/contact.py [--config C] [--set KEY=VALUE ...] [--quick] [--parts 1,2,3]
    .venv/bin/mpirun -n 2 .venv/bin/python bench/contact.py --parts 2,3
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): run as a script from bench/,
# the package __init__ does not run and dolfinx then fails to find libmpi (see section 1).
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import argparse
import datetime
import logging
import os
import platform
import shutil
import statistics
import tempfile
import time
from collections import defaultdict

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run
from vfurrow_fenicsx.runs.statuses import COMPLETED

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--config", default="configs/alpha4.yaml")
ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
ap.add_argument("--quick", action="store_true", help="tau_end 0.6 in 6 steps: a smoke check")
ap.add_argument("--parts", default="1,2,3", help="comma-separated subset of 1 (variants), 2 (iteration), 3 (wall)")
ap.add_argument("--penalties", default="100,1000", help="vitelline.penalty factors of the penalty rows")
ap.add_argument("--repeats", type=int, default=7, help="part 2: timed repeats after one warm-up")
ap.add_argument("--tau", type=float, default=0.5, help="part 2: the load step solved before timing")
args = ap.parse_args()
parts = {int(p) for p in args.parts.split(",")}

comm = MPI.COMM_WORLD
say = print if comm.rank == 0 else (lambda *a, **k: None)
# the runs' own step log would drown the tables: nothing below warnings from the package
logging.getLogger("vfurrow_fenicsx").setLevel(logging.WARNING)
base = args.overrides + (["load.tau_end=0.6", "load.steps=6"] if args.quick else [])
gmax = lambda v: comm.allreduce(v, op=MPI.MAX)  # noqa: E731 - a run is as slow as its slowest rank
if 2 in parts:
    PETSc.Log.begin()  # to read PCSetUp and MatPtAPNumeric: the LU and the PtAP hide inside _jacobian

cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
say(f"contact  {datetime.datetime.now().isoformat(timespec='seconds')}  {platform.node()}")
say(f"machine: nproc {os.cpu_count()}, CPU {cpu}, MPI size {comm.size}, load {open('/proc/loadavg').read().split()[:3]}")
pkg = os.path.dirname(load_scene.__code__.co_filename)  # the code measured: the tree may change between runs
newest = max(os.path.getmtime(os.path.join(pkg, f)) for f in os.listdir(pkg) if f.endswith(".py"))
say(f"package {pkg}, newest module {datetime.datetime.fromtimestamp(newest).isoformat(timespec='seconds')}")
say(f"scene {args.config} {' '.join(base)}; parts {sorted(parts)}")
tmp = comm.bcast(tempfile.mkdtemp(prefix="bench_contact_") if comm.rank == 0 else None)


def scene_run(label, extra):
    """One full run; the figures of one table row (identical on all ranks but the timings)."""
    res = run(load_scene(args.config, base + extra), os.path.join(tmp, label), comm)
    rows, rec = res.rows, res.record
    its = [s["iterations"] for s in rec["steps"]] or [0]
    return dict(label=label, status=res.status, reason=res.reason, steps=len(rows),
                tau=rows[-1]["tau"] if rows else 0.0, its=sum(its), med=statistics.median(its), max=max(its),
                # each SNES solve logs its+1 norms: the surplus counts the active-set sweeps
                solves=sum(len(s["residuals"]) - s["iterations"] for s in rec["steps"]),
                cuts=len(rec["failed_attempts"]), failed=rec["failed_attempts"],
                changes=int(sum(r["active_set_changes"] for r in rows)),
                pen=max((r["max_penetration"] for r in rows), default=float("nan")),
                h=rows[-1]["h"] if rows else float("nan"), g=rows[-1]["g"] if rows else float("nan"),
                wall=gmax(rec["wall_time"]), setup=gmax(rec["setup_time"]),
                newton=gmax(sum(s["wall"] for s in rec["steps"])), dofs=rec["dofs"], cells=rec["cells"])


runs = {}
if 1 in parts:
    variants = [("bspline", ["vitelline.surface=bspline", "vitelline.method=nullspace"]),
                ("faceted", ["vitelline.surface=faceted", "vitelline.method=nullspace"])]
    variants += [(f"penalty {k}", ["vitelline.surface=bspline", "vitelline.method=penalty", f"vitelline.penalty={k}"])
                 for k in args.penalties.split(",")]
    for label, extra in variants:
        runs[label] = scene_run(label, extra)
    r0 = runs["bspline"]
    say(f"\n1. variants: {r0['cells']} cells, {r0['dofs']} dofs. Converged steps only: solves = SNES solves "
        "(active-set sweeps), its = Newton iterations (med, max per step);\n   cuts = failed attempts, changes = "
        "active-set changes summed over the steps, pen = max penetration after a step")
    say(f"  {'variant':12s}{'status':>10s}{'steps':>6s}{'solves':>7s}{'its':>5s}{'med':>5s}{'max':>5s}{'cuts':>5s}"
        f"{'changes':>8s}{'pen um':>10s}{'h um':>7s}{'g um':>7s}{'wall s':>8s}")
    for r in runs.values():
        say(f"  {r['label']:12s}{r['status']:>10s}{r['steps']:6d}{r['solves']:7d}{r['its']:5d}{r['med']:5.0f}"
            f"{r['max']:5d}{r['cuts']:5d}{r['changes']:8d}{r['pen']:10.2e}{r['h']:7.2f}{r['g']:7.2f}{r['wall']:8.1f}")
    for r in runs.values():
        if r["status"] != COMPLETED:
            say(f"  {r['label']}: stopped after tau = {r['tau']:.4g}: {r['reason']}")
        for a in r["failed"]:  # a plateau (last norms equal) is a stall; an oscillation would be chatter
            res = np.array(a["residuals"][-10:])
            say(f"    failed attempt at tau {a['tau']:.5f}: {len(a['residuals']) - 1} its, |R| {a['residuals'][0]:.1e} -> "
                f"{res[-1]:.2e}, last {len(res)} within {res.max() / res.min() - 1:.1e} (relative)")

if 2 in parts:
    times = defaultdict(list)
    pc_setup = PETSc.Log.Event("PCSetUp")  # KSPSetUp ends its event before PCSetUp runs
    ptap = PETSc.Log.Event("MatPtAPNumeric")  # the PtAP inside reduce_matrix (pattern reused)
    # the reduction's pieces, timed where the problem calls them (bench-only instance wrappers);
    # _frame_data (the obstacle projections) runs inside to_u and rebase, so it is an "of which"
    WRAPPED = ("_frame_data", "to_u", "rebase", "reduce_residual", "reduce_matrix", "_assemble_residual")

    def prepared(tag, extra):
        sim = Simulation(load_scene(args.config, base + extra), comm)
        p, acc = sim.problem, defaultdict(float)
        for name in WRAPPED:
            owner = p if name == "_assemble_residual" else sim.contact

            original = getattr(owner, name)

            def timed(*a, _fn=original, _k=name):
                t0 = time.perf_counter()
                out = _fn(*a)
                acc[_k] += time.perf_counter() - t0
                acc[_k + " n"] += 1
                return out
            setattr(owner, name, timed)
        sim.apply_tau(args.tau)
        rec = sim.solve_step()
        calls = {k: acc[k + " n"] for k in ("_frame_data", "_assemble_residual")}  # in the real SNES order
        p.read_fields(p.x)  # x as the increment from the final u (after the last sweep's catches)
        p.snes.getKSP().setOperators(p.J, p.J)  # snes.solve() does this; we bypass it
        return dict(tag=tag, sim=sim, p=p, rec=rec, acc=acc, calls=calls, dx=p.x.duplicate())

    def clock(c, piece, fn):
        c["acc"].clear()
        comm.Barrier()
        t0 = time.perf_counter()
        fn()
        times[f"{c['tag']} {piece}"].append(time.perf_counter() - t0)
        for k in WRAPPED:
            times[f"{c['tag']} {piece} {k}"].append(c["acc"][k])
            times[f"{c['tag']} {piece} {k} n"].append(c["acc"][k + " n"])

    def iteration(c):
        """One Newton iteration's pieces in SNES newtonls order: the residual (the line search's,
        at the new iterate), the update (rebase), the Jacobian (+PtAP, LU), the solve. In this
        order _jacobian re-assembles R if the rebase moved u by round-off, as in a real step."""
        p = c["p"]
        # a real iteration's residual is at a new iterate: forget the cached fields so that the
        # reduction projects and builds frames as it would there (x itself is unchanged)
        p.forget_point()
        clock(c, "residual", lambda: p.snes_residual(None, p.x, p.F))
        clock(c, "update", lambda: p.snes_update(p.snes, 1))  # step 0 is skipped: solve() rebases there
        s0, m0 = pc_setup.getPerfInfo()["time"], ptap.getPerfInfo()["time"]
        clock(c, "jacobian", lambda: p.snes_jacobian(None, p.x, p.J, p.J))
        times[f"{c['tag']} factor"].append(pc_setup.getPerfInfo()["time"] - s0)
        times[f"{c['tag']} ptap"].append(ptap.getPerfInfo()["time"] - m0)
        clock(c, "solve", lambda: p.snes.getKSP().solve(p.F, c["dx"]))

    cases = [prepared("on", ["vitelline.enabled=true"]), prepared("off", ["vitelline.enabled=false"])]
    for r in range(args.repeats + 1):  # round 0 warms up (first touch, MUMPS analysis of Kp)
        for c in (cases if r % 2 == 0 else cases[::-1]):  # alternate who goes first
            iteration(c)
        if r == 0:
            times.clear()
    T = {k: np.array(v) for k, v in times.items()}
    for a in T.values():
        comm.Allreduce(MPI.IN_PLACE, a, op=MPI.MAX)
    PIECES = ("residual", "update", "jacobian", "solve")
    for tag in ("on", "off"):
        T[f"{tag} total"] = sum(T[f"{tag} {k}"] for k in PIECES)
        # the rest of each piece, once the timed reduction calls (and the LU) are taken out
        for piece in PIECES:
            T[f"{tag} {piece} rest"] = T[f"{tag} {piece}"] - sum(
                T[f"{tag} {piece} {k}"] for k in WRAPPED[1:]) - (T[f"{tag} factor"] if piece == "jacobian" else 0)
        T[f"{tag} frames"] = sum(T[f"{tag} {p} _frame_data"] for p in PIECES)
    med = lambda a: 1e3 * statistics.median(a)  # noqa: E731 - ms
    on, off = cases
    held_on, held_off = on["sim"].contact.counts()[0], off["sim"].contact.counts()[0]
    off_active = comm.allreduce(bool(off["sim"].contact.active), op=MPI.LOR)
    say(f"\n2. one Newton iteration at tau {args.tau:g}, after one step from 0 (contact / none: "
        f"{on['rec'].iterations} / {off['rec'].iterations} its, converged {on['rec'].converged} / {off['rec'].converged})")
    say(f"   held nodes: contact {held_on}, none {held_off} (mirror-plane closure only; reduction active: "
        f"{off_active}, so {'NOT ' if off_active else ''}the identity)")
    for c in cases:
        n = max(c["rec"].iterations, 1)
        say(f"   in that real step ({c['tag']}): {c['calls']['_assemble_residual'] / n:.2f} residual assemblies and "
            f"{c['calls']['_frame_data'] / n:.2f} frame evaluations per Newton iteration")
    say(f"   medians of {args.repeats} interleaved repeats (max over ranks), ms\n")
    say(f"  {'':40s}{'contact':>9s}{'none':>9s}{'ratio':>7s}")
    for name, key in (("residual", "residual"), ("update (rebase of the frames)", "update"),
                      ("Jacobian (+PtAP, LU inside setUp)", "jacobian"), ("solve (2 back-solves + Schur)", "solve"),
                      ("total", "total")):
        a, b = med(T[f"on {key}"]), med(T[f"off {key}"])
        say(f"  {name:40s}{a:9.2f}{b:9.2f}{a / b:7.2f}")
    paired = T["on total"] / T["off total"]
    say(f"\n  total ratio, per repeat: median {np.median(paired):.2f} (min {paired.min():.2f}, "
        f"max {paired.max():.2f}); target <= 1.25")
    say("\n  inside the pieces (ms; the rest: dolfinx assembly, PETSc glue):")
    for piece in PIECES:
        for k in WRAPPED[1:] + ("rest",) + (("ptap", "factor") if piece == "jacobian" else ()):
            a, b = (T[f"{tag} {k}"] if k in ("ptap", "factor") else T[f"{tag} {piece} {k}"] for tag in ("on", "off"))
            if max(med(a), med(b)) > 0.005:
                label = {"factor": "LU factorisation (PCSetUp)", "_assemble_residual": "R assembly",
                         "ptap": "PtAP numeric (in reduce_matrix)"}.get(k, k)
                say(f"  {piece + ': ' + label:40s}{med(a):9.2f}{med(b):9.2f}")
    say(f"  {'_frame_data, all pieces (of which)':40s}{med(T['on frames']):9.2f}{med(T['off frames']):9.2f}"
        f"   calls: {sum(np.median(T[f'on {p} _frame_data n']) for p in PIECES):.0f} / "
        f"{sum(np.median(T[f'off {p} _frame_data n']) for p in PIECES):.0f}")
    for c in cases:
        c["dx"].destroy()
        c["p"].destroy()
        c["sim"].contact.destroy()

if 3 in parts:
    r = runs.get("bspline") or scene_run("bspline", [])
    n_its = max(r["its"], 1)
    say(f"\n3. reference scene ({'quick, ' if args.quick else ''}{r['dofs']} dofs) on {comm.size} rank(s): "
        f"{r['status']}, {r['steps']} steps, {r['its']} Newton its")
    say(f"   wall {r['wall']:.1f} s (aim < 120 s): set-up {r['setup']:.1f} s, Newton {r['newton']:.1f} s "
        f"({1e3 * r['newton'] / n_its:.0f} ms/it incl. sweeps), rest (observables, output, sweeps) "
        f"{r['wall'] - r['setup'] - r['newton']:.1f} s")

comm.Barrier()
if comm.rank == 0:
    shutil.rmtree(tmp, ignore_errors=True)
