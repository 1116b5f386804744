"""Benchmark: the stability matrix of issue 8, section 2 (docs/stability.md).

Runs the studies ``configs/studies/stability_*.yaml`` through the study runner (each as
``python -m vfurrow_fenicsx study FILE --output DIR -q``; 3D studies with ``--jobs``, 2D ones
in one process), then prints one table per study, one row per case: the setting, status,
the reason's first words, tau reached, converged steps, step cuts (failed attempts), Newton
iterations, final h, and over the converged steps the smallest det F, the largest |yolk volume
error| and the largest penetration. A failed case is expected in this matrix: what the script
checks is that every case either completed or ended cleanly (status stopped at the model's
limit or failed, with a one-line reason, every converged step readable), and it exits 1 when
one did not.

    .venv/bin/python bench/stability.py                          # all of them -> results/stability/<study>/
    .venv/bin/python bench/stability.py --only 2d,locking_2d     # stability_2d.yaml and stability_locking_2d.yaml
    .venv/bin/python bench/stability.py --table-only --markdown /tmp/t.md   # the tables of folders already run
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): run as a script from bench/,
# the package __init__ does not run and dolfinx then fails to find libmpi (bench/README.md).
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import argparse
import csv
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

from vfurrow_fenicsx.runs.statuses import COMPLETED, FAILED, MISSING, STOPPED
from vfurrow_fenicsx.study.file import load_study

ROOT = Path(__file__).resolve().parent.parent
COLUMNS = ("setting", "status", "reason", "tau", "steps", "cuts", "newton", "h", "min det F", "max abs dV/V", "max pen",
           "wall s")


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def reason_head(reason: str) -> str:
    """The reason's first words: up to " at tau" or a colon, at most seven words."""
    text = " ".join(reason.split())
    for stop in (" at tau", ": "):
        if stop in text:
            text = text.split(stop, 1)[0]
    words = text.split()
    return " ".join(words[:7]) + (" ..." if len(words) > 7 else "")


def setting(case: dict[str, str], keys: list[str]) -> str:
    """The case's own overrides, ``key=value`` (the method key is implied by a penalty factor)."""
    shown = {k: case[k] for k in keys if case.get(k)}
    for section in ("yolk", "vitelline"):
        if f"{section}.penalty" in shown and shown.get(f"{section}.method") == "penalty":
            shown.pop(f"{section}.method")
    return " ".join(f"{k}={v}" for k, v in shown.items()) or "(base)"


def clean_stop(folder: Path, record: dict, observed: list[dict[str, str]]) -> list[str]:
    """What is wrong with a case's folder as a clean stop (or a clean finish); [] when nothing."""
    problems = []
    status, reason = record.get("status"), str(record.get("reason") or "")
    if status not in (COMPLETED, STOPPED, FAILED):
        problems.append(f"status {status!r}")
    if status in (STOPPED, FAILED) and (not reason or "\n" in reason):
        problems.append("the reason is not one line")
    if status == FAILED and reason.startswith("internal error"):
        problems.append("an internal error, not a clean stop")
    if len(observed) != int(record.get("converged_steps", -1)) or len(observed) != len(record.get("steps", [])):
        problems.append(f"{len(observed)} rows in observables.csv against {record.get('converged_steps')} converged steps")
    if observed and abs(_float(observed[-1]["tau"]) - _float(record.get("tau_reached"))) > 1e-9:
        problems.append("the last row is not tau_reached")
    if status == COMPLETED and abs(_float(record.get("tau_reached")) - record["scene"]["load"]["tau_end"]) > 1e-9:
        problems.append("completed short of tau_end")
    return problems


def table(study_file: Path, out: Path) -> tuple[list[dict[str, str]], list[str]]:
    """The matrix rows of one study folder and the problems found (cases that did not stop cleanly)."""
    study = load_study(study_file)
    summary = {r["case"]: r for r in _rows(out / "summary.csv")}
    rows, problems = [], []
    for case in study.cases:
        s = summary.get(case.id, {"case": case.id})
        folder = out / "cases" / case.id
        record = json.loads((folder / "run.json").read_text()) if (folder / "run.json").is_file() else {}
        observed = _rows(folder / "observables.csv")
        bad = clean_stop(folder, record, observed) if record else ["no run.json"]
        problems += [f"{study.name}/{case.id}: {p}" for p in bad]
        worst = {
            "min det F": min((_float(r["min_det_F"]) for r in observed), default=math.nan),
            "max abs dV/V": max((abs(_float(r["yolk_volume_error"])) for r in observed), default=math.nan),
            "max pen": max((_float(r["max_penetration"]) for r in observed), default=math.nan),
        }
        rows.append({
            "setting": setting(s, study.keys),
            "status": record.get("status", MISSING),
            "reason": reason_head(str(record.get("reason") or "")),
            "tau": f"{_float(record.get('tau_reached')):.4g}",
            "steps": str(record.get("converged_steps", "")),
            "cuts": str(len(record.get("failed_attempts", []))),
            "newton": str(sum(int(x.get("iterations", 0)) for x in record.get("steps", []))),
            "h": f"{_float(observed[-1]['h']):.2f}" if observed else "",
            "min det F": f"{worst['min det F']:.3g}" if observed else "",
            "max abs dV/V": f"{worst['max abs dV/V']:.1e}" if observed else "",
            "max pen": f"{worst['max pen']:.1e}" if observed else "",
            "wall s": f"{_float(record.get('wall_time')):.1f}",
        })
    return rows, problems


def text_table(rows: list[dict[str, str]]) -> str:
    widths = {c: max(len(c), *(len(r[c]) for r in rows)) for c in COLUMNS}
    lines = ["  ".join(c.ljust(widths[c]) for c in COLUMNS)]
    lines += ["  ".join(r[c].ljust(widths[c]) for c in COLUMNS) for r in rows]
    return "\n".join(lines)


def markdown_table(rows: list[dict[str, str]]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(r[c].replace("|", "\\|") for c in COLUMNS) + " |" for r in rows]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="comma-separated study suffixes (2d, 3d, locking_2d); default all")
    ap.add_argument("--jobs", type=int, default=2, help="cases side by side for the 3D studies (default 2)")
    ap.add_argument("--output", default="results/stability", help="folder of the study folders")
    ap.add_argument("--table-only", action="store_true", help="do not run: the tables of the folders as they are")
    ap.add_argument("--markdown", metavar="FILE", help="also write the tables as Markdown to FILE")
    args = ap.parse_args()

    files = sorted((ROOT / "configs" / "studies").glob("stability_*.yaml"))
    if args.only:
        wanted = {f"stability_{s.strip()}" for s in args.only.split(",")}
        files = [f for f in files if f.stem in wanted]
        if not files:
            print(f"error: --only {args.only}: no such study", file=sys.stderr)
            return 2
    out_root = Path(args.output)
    started = datetime.datetime.now().astimezone()
    print(f"# stability matrix: {' '.join(sys.argv)}")
    print(f"# {started:%Y-%m-%d %H:%M %Z}, {platform.node()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}")
    problems, markdown = [], []
    for f in files:
        study = load_study(f)
        out = out_root / study.name
        three_d = any(c.scene.geometry.dimension == 3 for c in study.cases)
        if not args.table_only:
            cmd = [sys.executable, "-m", "vfurrow_fenicsx", "study", str(f), "--output", str(out), "-q"]
            if three_d:
                cmd += ["--jobs", str(args.jobs)]
            out.mkdir(parents=True, exist_ok=True)
            t0 = time.perf_counter()
            with (out / "stability.log").open("w") as log:
                rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT).returncode
            print(f"\n## {study.name}: {len(study.cases)} cases in {time.perf_counter() - t0:.0f} s "
                  f"(study exit status {rc}; log {out / 'stability.log'})")
            if rc not in (0, 1, 3):  # 3: every case completed or stopped at the model's limit
                problems.append(f"{study.name}: the study exited with status {rc}")
        else:
            print(f"\n## {study.name}: {len(study.cases)} cases ({out})")
        rows, bad = table(f, out)
        problems += bad
        print(text_table(rows))
        markdown += [f"### {study.name} (`{f.relative_to(ROOT)}`)", "", markdown_table(rows), ""]
    if args.markdown:
        Path(args.markdown).write_text("\n".join(markdown))
    if problems:
        print("\nnot clean:\n  " + "\n  ".join(problems))
        return 1
    seconds = (datetime.datetime.now().astimezone() - started).total_seconds()
    print(f"\nevery case completed or stopped cleanly ({seconds:.0f} s in all)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
