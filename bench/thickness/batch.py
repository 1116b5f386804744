"""Run a list of 2D cases one after the other (one process, one case at a time).

    python bench/thickness/batch.py OUT.jsonl "mesh.degree=2 mesh.layers=4 ..." "..." ...

Each case goes to /tmp/th/runs/<slug>; one JSON line per case is appended to OUT.jsonl.
"""
import json
import sys

import diag

out = sys.argv[1]
for case in sys.argv[2:]:
    sets = case.split()
    slug = "_".join(s.replace("geometry.", "").replace("mesh.", "").replace("active.", "").replace("material.", "")
                    .replace("load.", "").replace("=", "") for s in sets) or "base"
    eig = False
    if "EIG" in sets:
        sets.remove("EIG")
        eig = True
    s = diag.run_case(sets, f"/tmp/th/runs/{slug}", eig=eig)
    print(diag.short(s), flush=True)
    s.pop("basal_last", None)
    s.pop("basal_theta_ref", None)
    with open(out, "a") as f:
        f.write(json.dumps(s, default=float) + "\n")
