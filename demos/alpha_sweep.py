# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # An alpha sweep from Python
#
# The paper's central question is which combinations of apical constriction and apico-basal
# elongation close the ventral furrow. Here the library (`vfurrow_fenicsx`, the same calls the
# command line makes) builds a 2D cross-section scene in Python, runs it at several values of
# alpha = rate_ac / rate_el on a coarse ring, reads each run folder back and plots the furrow's
# depth over span, h/g, against alpha.
#
# Run it with `.venv/bin/python demos/alpha_sweep.py [OUTPUT_FOLDER]` (default
# `results/demo_alpha_sweep`); it takes some seconds. `mpirun -n 2` works too.

# %%
import math
import sys
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpi4py import MPI

import vfurrow_fenicsx as vf

rank0 = MPI.COMM_WORLD.rank == 0  # every rank runs; rank 0 speaks and draws

# the output folder: the script's argument; on the documentation site, executed as a notebook
# (whose sys.argv is the kernel's), results/ of the folder it runs in
args = [] if "ipykernel" in sys.modules else sys.argv[1:]
output = Path(args[0] if args else "results/demo_alpha_sweep")

# %% [markdown]
# ## The scene
# A plane-strain half ring (the embryo's cross-section), coarse (mesh size 15 um), with the
# exact yolk area and the vitelline circle, to tau = 1 in 5 load steps. `preset: paper` keeps the
# paper's discretisation (the schema's own keys, `docs/config.md`: the null-space membrane) under
# the coarse size.

# %%
base = {
    "preset": "paper",
    "geometry": {"dimension": 2, "symmetry": "half"},
    "mesh": {"size": 15},
    "yolk": {"enabled": True, "method": "lagrange"},
    "vitelline": {"enabled": True},
    "load": {"tau_end": 1.0, "steps": 5},
}

# %% [markdown]
# ## The sweep
# rate_ac stays at 0.6 (the reference's); alpha sets rate_el = rate_ac / alpha, and alpha =
# inf means no elongation. Each run writes its own folder; `vf.read_run` reads it back from
# its files alone.

# %%
alphas = [1.0, 2.0, 4.0, 8.0, math.inf]
h_over_g = []
for alpha in alphas:
    scene = vf.load_scene(base, [f"active.alpha={alpha}", f"name=alpha_{alpha:g}"])
    result = vf.run(scene, output / f"alpha_{alpha:g}")
    folder = vf.read_run(result.folder)
    h_over_g.append(float(folder.observables["h_over_g"][-1]))
    if rank0:
        print(f"alpha {alpha:>4g}: {result.status}, h/g = {h_over_g[-1]:.4f}, h = {folder.observables['h'][-1]:.2f} um")

# %% [markdown]
# ## h/g against alpha
# alpha = inf is drawn at the right end of the axis.

# %%
if not rank0:
    sys.exit(0)
finite = [a for a in alphas if math.isfinite(a)]
at = [a if math.isfinite(a) else 2 * max(finite) for a in alphas]
fig = Figure(figsize=(6, 4), layout="constrained")
ax = fig.subplots()
ax.plot(at, h_over_g, "o-")
ax.set_xticks(at, [f"{a:g}" if math.isfinite(a) else "inf" for a in alphas])
ax.set_xlabel("alpha = rate_ac / rate_el")
ax.set_ylabel("h/g at tau = 1 (-)")
ax.set_title("2D cross-section, coarse ring: furrow depth over span")
ax.grid(alpha=0.3)
FigureCanvasAgg(fig)
fig.savefig(output / "h_over_g.png", dpi=120)
print(f"wrote {output / 'h_over_g.png'}")
if "ipykernel" in sys.modules:  # the site's page shows it
    from IPython.display import Image, display

    display(Image(filename=str(output / "h_over_g.png")))
