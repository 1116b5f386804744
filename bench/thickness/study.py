"""Through-thickness convergence of the 2D cross-section (issue 13, part 2): the crease.

Runs the key cases of bench/thickness/README.md one after the other (one process, one case
at a time: never two runs at once) and prints the tables. Every case is the project's own run
(``Runner`` of ``configs/cross_section_2d.yaml`` with --set overrides) with a read-only step
observer (``diag.Probe``) that records where the least det F sits, the basal surface's
sharpest kink and curvature, and whether the basal surface crosses itself.

    .venv/bin/python bench/thickness/study.py              # every table (about 12 min on one core)
    .venv/bin/python bench/thickness/study.py --quick      # the border sweep and the key contrasts (about 2 min)
    .venv/bin/python bench/thickness/study.py --only border,onset --markdown /tmp/t.md
    .venv/bin/python bench/thickness/study.py --fresh      # rerun cases whose results are already there

Results go to --out (default /tmp/th/runs/<case>/: run.json, observables.csv, diag.json);
a case whose diag.json is there with the same overrides is read back, not rerun (--fresh reruns).
The mesh cache is VFURROW_MESH_CACHE (default /tmp/th/meshcache, set by diag).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import diag  # noqa: E402

from vfurrow_fenicsx.runs.statuses import COMPLETED, FAILED  # noqa: E402

EXP = "active.wedge=exponential"


def q(deg, layers, bw, *more, size=None):
    s = [f"mesh.degree={deg}", f"mesh.layers={layers}", f"geometry.border_width={bw}"]
    if size is not None:
        s.append(f"mesh.size={size}")
    return s + list(more)


# ------------------------------------------------------------------ the tables
def tables(quick: bool) -> dict[str, list[list[str]]]:
    t: dict[str, list[list[str]]] = {}
    widths = [4, 8, 16, 24, 32, 48, 64] if not quick else [8, 32, 64]
    t["border"] = [q(2, 4, w, EXP) for w in widths]  # Q2, 4 layers, size 6
    t["knobs"] = [q(2, 4, 8, "active.wedge=paper"), q(2, 4, 8, EXP, "material.nu=0.2"),
                  q(2, 4, 8, EXP, "material.nu=0.45"), q(2, 4, 8, EXP, "load.steps=76"),
                  q(2, 4, 8, EXP, "load.min_step=1e-6", "load.max_cuts=30"),
                  q(2, 4, 8, EXP, "active.ectoderm=false"), q(2, 4, 8, EXP, "active.alpha=inf"),
                  q(2, 4, 32, "active.wedge=paper"), q(2, 4, 32, EXP, "material.nu=0.2"),
                  q(2, 4, 32, EXP, "material.nu=0.45")]
    if quick:
        t["knobs"] = [t["knobs"][i] for i in (0, 1, 3, 5)]
    t["resolution"] = [q(2, 4, 8, EXP), q(2, 4, 8, EXP, size=3), q(2, 4, 8, EXP, size=1.5), q(2, 8, 8, EXP, size=3),
                       q(1, 4, 8, EXP, size=1.5), q(1, 8, 8, EXP, size=1.5), q(1, 8, 8, EXP, size=0.75)]
    if quick:
        t["resolution"] = [t["resolution"][i] for i in (0, 1, 3, 5)]
    t["layers"] = [q(d, L, w, EXP) for w in (8, 32) for d in (1, 2) for L in (1, 2, 4, 8)]
    if quick:
        t["layers"] = [q(d, L, 8, EXP) for d in (1, 2) for L in (1, 2)]
    # one layer (the paper's regularisation) at fine in-surface sizes: no crease, no crossing
    t["onelayer"] = [q(1, 1, 8, EXP, size=0.75), q(2, 1, 8, EXP, size=1.5), ["mesh.size=0.75"]]
    if quick:
        t["onelayer"] = [q(1, 1, 8, EXP, size=0.75)]
    # crease onset: the basal curvature at the hinge with 4 and with 8 Q2 layers (size 3, 38 steps)
    t["onset"] = [q(2, L, w, EXP, "load.steps=38", size=3) for w in (8, 16, 32, 64) for L in (4, 8)]
    if quick:
        t["onset"] = [q(2, L, w, EXP, "load.steps=38", size=3) for w in (8, 64) for L in (4, 8)]
    # convergence through the thickness before the crease: bw 8 at tau 0.6, bw 32 at tau 0.75
    pre8 = [EXP, "load.tau_end=0.6", "load.steps=6"]
    pre32 = [EXP, "load.tau_end=0.75", "load.steps=15"]
    t["pre8"] = ([q(2, L, 8, *pre8, size=1.5) for L in (1, 2, 4, 8)] + [q(1, L, 8, *pre8, size=0.75) for L in (1, 2, 4, 8)]
                 + [q(2, 4, 8, *pre8, size=s) for s in (3, 0.75)] + [q(2, 2, 8, *pre8, size=s) for s in (6, 3, 0.75)])
    t["pre32"] = ([q(2, L, 32, *pre32, size=1.5) for L in (1, 2, 4, 8)] + [q(1, L, 32, *pre32, size=0.75) for L in (1, 8)]
                  + [q(2, 4, 32, *pre32, size=s) for s in (3, 0.75)] + [q(2, 2, 32, *pre32, size=s) for s in (6, 3)])
    if quick:
        t["pre8"] = [q(2, L, 8, *pre8, size=1.5) for L in (2, 4, 8)]
        t["pre32"] = []
    # 3D (only with --only 3d: about 7 min on one core)
    t["3d"] = [["preset=default", EXP, "geometry.border_width=8", "mesh.layers=4"]]
    return t


def slug(sets) -> str:
    out = []
    for s in sets:
        for p in ("geometry.", "mesh.", "active.", "material.", "load."):
            s = s.replace(p, "")
        out.append(s.replace("=", ""))
    return "_".join(out)


_INDEX: dict[frozenset, Path] = {}


def _index(root: Path) -> dict[frozenset, Path]:
    """Every diag.json under root, by its set of overrides (so a case run under another folder name is reused)."""
    if not _INDEX:
        for f in root.glob("*/diag.json"):
            try:
                _INDEX[frozenset(json.loads(f.read_text())["overrides"])] = f
            except (ValueError, KeyError):
                continue
    return _INDEX


def case(sets, root: Path, fresh: bool, scene=diag.SCENE_2D) -> dict:
    folder = root / slug(sets)
    f = _index(root).get(frozenset(sets)) if not fresh else None
    if f is not None and f.exists():
        s = json.loads(f.read_text())
        if "basal_loop_area" in s or s.get("status") != COMPLETED:
            return s
    s = diag.run_case(sets, folder, scene=scene)
    print("   ", diag.short(s), flush=True)
    return s


# ------------------------------------------------------------------ printing
def fmt(v, spec):
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def label(s):
    skip = ("active.wedge=exponential",)
    return " ".join(o.split("=")[0].split(".")[-1] + "=" + o.split("=", 1)[1] for o in s["overrides"]
                    if o not in skip and not o.startswith(("load.tau_end", "load.steps=6", "load.steps=15")))


def valid(s) -> str:
    """completed on a physical branch (no basal self-crossing at the last step)?"""
    if s["status"] != COMPLETED:
        return "failed"
    return "VALID" if s.get("basal_crossings", 0) == 0 else "self-crossing"


def row_main(s):
    reason = s["reason"]
    if s["status"] == FAILED:
        reason = reason.split(" at tau")[0].replace("Newton failed ", "Newton ")
    return [label(s), valid(s), fmt(s["tau"], ".4g"), reason[:28], fmt(s["min_det_F"], ".3f"),
            fmt(s.get("det_Fe_there"), ".3f"), f"{s.get('theta_minF', math.nan):.1f}/{s.get('xi_minF', math.nan):+.2f}",
            fmt(s.get("basal_kink_deg"), ".0f"), fmt(s.get("basal_kappa_max"), ".2f"),
            f"{s.get('basal_crossings', '?')}/{fmt(s.get('basal_loop_area'), '.1f') or '?'}",
            fmt(s["h"], ".3f") if s["status"] == COMPLETED else "", fmt(s["g"], ".2f") if s["status"] == COMPLETED else "",
            fmt(s["h_over_g"], ".4f") if s["status"] == COMPLETED else "", str(s["dofs"]), fmt(s["wall_time"], ".1f")]


HEAD_MAIN = ["case", "status", "tau reached", "reason", "min det F", "det Fe there", "theta/xi of min det F",
             "basal kink deg", "basal kappa 1/um", "crossings/loop um^2", "h", "g", "h/g", "dofs", "wall s"]


def md(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def onset_table(res):
    """Basal curvature at the hinge, 4 against 8 Q2 layers, per border width; onset = first tau
    where the 8-layer curvature exceeds the 4-layer one by 25 %."""
    by_w: dict[str, dict[int, dict]] = {}
    for s in res:
        w = next(o.split("=")[1] for o in s["overrides"] if "border_width" in o)
        L = int(next(o.split("=")[1] for o in s["overrides"] if "layers" in o))
        by_w.setdefault(w, {})[L] = s
    head, rows = ["border um", "tau: kappa L4/L8 (1/um)", "onset tau (L8/L4 > 1.25)", "L4 end", "L8 end"], []
    for w, d in by_w.items():
        if 4 not in d or 8 not in d:
            continue
        pa = {round(r["tau"], 4): r["basal_kappa_max"] for r in d[4]["probe"]}
        pb = {round(r["tau"], 4): r["basal_kappa_max"] for r in d[8]["probe"]}
        common = sorted(t for t in set(pa) & set(pb) if abs(t * 10 - round(t * 10)) < 1e-6 and t >= 0.3)
        onset = next((t for t in sorted(set(pa) & set(pb)) if t >= 0.2 and pb[t] > 1.25 * pa[t]), math.nan)
        rows.append([w, " ".join(f"{t:.1f}:{pa[t]:.2f}/{pb[t]:.2f}" for t in common), fmt(onset, ".3g"),
                     f"{valid(d[4])} {d[4]['tau']:.3g}", f"{valid(d[8])} {d[8]['tau']:.3g}"])
    return md(head, rows)


def richardson(f1, f2, f3, r=2.0):
    """Extrapolation from three levels refined by r: (f_inf, p), or (nan, nan) if not monotone."""
    d1, d2 = f2 - f1, f3 - f2
    if d1 == 0 or d2 == 0 or d1 * d2 < 0:
        return math.nan, math.nan
    p = math.log(abs(d1 / d2)) / math.log(r)
    return f3 + d2 / (r ** p - 1), p


def convergence_table(res, title):
    q2 = {}
    for s in res:
        o = dict(x.split("=") for x in s["overrides"])
        if o["mesh.degree"] == "2" and o.get("mesh.size") == "1.5":
            q2[int(o["mesh.layers"])] = s
    lines = []
    ref = {}
    if all(L in q2 for L in (2, 4, 8)):
        for k in ("h", "g", "h_over_g"):
            f, p = richardson(q2[2][k], q2[4][k], q2[8][k])
            ref[k] = f
            err = abs(f - q2[8][k]) / abs(f) * 100 if not math.isnan(f) else math.nan
            lines.append(f"- {k}: Richardson in layers (Q2 size 1.5, layers 2, 4, 8) = {f:.5g}, observed order p = {p:.2f}; "
                         f"8 layers within {err:.2f} %")
    head = ["case", "status", "h", "g", "h/g", "err h %", "err g %", "err h/g %", "basal kappa", "dofs", "wall s"]
    rows = []
    for s in res:
        e = [(s[k] / ref[k] - 1) * 100 if ref.get(k) else math.nan for k in ("h", "g", "h_over_g")]
        rows.append([label(s), valid(s), fmt(s["h"], ".4f"), fmt(s["g"], ".3f"), fmt(s["h_over_g"], ".5f"),
                     fmt(e[0], "+.2f"), fmt(e[1], "+.2f"), fmt(e[2], "+.2f"), fmt(s.get("basal_kappa_max"), ".3f"),
                     str(s["dofs"]), fmt(s["wall_time"], ".1f")])
    return f"{title}\n" + "\n".join(lines) + "\n\n" + md(head, rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="a subset (about 2 min)")
    ap.add_argument("--only", default="", help="comma list of tables: border,knobs,resolution,layers,onelayer,onset,"
                    "pre8,pre32,3d (3d only when named)")
    ap.add_argument("--out", default="/tmp/th/runs", help="root folder of the case runs")
    ap.add_argument("--fresh", action="store_true", help="rerun cases whose diag.json is already there")
    ap.add_argument("--markdown", default="", help="also write the tables to this file")
    a = ap.parse_args(argv)
    root = Path(a.out)
    todo = tables(a.quick)
    if a.only:
        todo = {k: v for k, v in todo.items() if k in a.only.split(",")}
    else:
        todo.pop("3d")
    text = []
    for name, cases in todo.items():
        if not cases:
            continue
        print(f"[{name}] {len(cases)} cases", flush=True)
        scene = diag.ROOT / "configs" / "alpha4.yaml" if name == "3d" else diag.SCENE_2D
        res = [case(c, root, a.fresh, scene) for c in cases]
        if name == "onset":
            body = onset_table(res)
        elif name == "pre8":
            body = convergence_table(res, "Border 8 um, tau 0.6 (before the crease):")
        elif name == "pre32":
            body = convergence_table(res, "Border 32 um, tau 0.75 (before the crease):")
        else:
            body = md(HEAD_MAIN, [row_main(s) for s in res])
        block = f"#### {name}\n\n{body}\n"
        print(block, flush=True)
        text.append(block)
    if a.markdown:
        Path(a.markdown).write_text("\n".join(text))


if __name__ == "__main__":
    main()
