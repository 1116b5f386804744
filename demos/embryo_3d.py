# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # A 3D run: its section and the embryo
#
# The reference scene (`configs/alpha4.yaml`: the paper's alpha = 4 with the exact yolk, the
# vitelline membrane and ectodermal pushing) run on a coarse mesh (mesh size 20 um, 3 load steps
# to tau = 1.9; `make run` gives the real one), then opened from its folder and drawn as the
# paper's figures 5, 7 and 10: the deformed cross-section, the embryo seen from its ventral
# side and cut away, and the yolk along the body.
#
# Run it with `python demos/embryo_3d.py [OUTPUT_FOLDER]` (default `results/demo_embryo_3d`); the
# run takes about 10 s on one core. `mpirun -n 2` works too.

# %%
import sys
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpi4py import MPI

import vfurrow_fenicsx as vf
from vfurrow_fenicsx.post.report import load_cases
from vfurrow_fenicsx.post.report.embryo import figure_embryo
from vfurrow_fenicsx.post.report.figures import figure_sections, figure_yolk

rank0 = MPI.COMM_WORLD.rank == 0  # every rank runs; rank 0 speaks and draws
REPO = Path(vf.__file__).resolve().parents[1]  # the checkout's scenes, configs/

# the output folder: the script's argument; on the documentation site, executed as a notebook
# (whose sys.argv is the kernel's), results/ of the folder it runs in
args = [] if "ipykernel" in sys.modules else sys.argv[1:]
output = Path(args[0] if args else "results/demo_embryo_3d")


def show(fig: Figure, name: str) -> None:
    """Save the figure as OUTPUT/name.png; on the site's page, show it too."""
    FigureCanvasAgg(fig)
    fig.savefig(output / f"{name}.png", dpi=90)
    print(f"wrote {output / f'{name}.png'}")
    if "ipykernel" in sys.modules:
        from IPython.display import Image, display

        display(Image(filename=str(output / f"{name}.png")))


# %% [markdown]
# ## The run
# `geometry.symmetry: auto` (the default) runs the quarter body the scene's symmetries allow;
# the figures mirror it back into the whole embryo.

# %%
scene = vf.load_scene(REPO / "configs" / "alpha4.yaml", ["mesh.size=20", "load.steps=3"])
result = vf.run(scene, output / "alpha4_coarse", overwrite=True)
if rank0:
    print(f"{result.status}: tau {result.rows[-1]['tau']:.2f}, h = {result.rows[-1]['h']:.1f} um, "
          f"g = {result.rows[-1]['g']:.1f} um, on the {result.record['body']['symmetry']} body")

# %% [markdown]
# ## The folder, opened
# `vf.read_run` reads what the run wrote (no solver needed from here on): the observables
# at each converged step and the written fields.

# %%
if not rank0:
    sys.exit(0)
folder = vf.read_run(output / "alpha4_coarse")
obs = folder.observables
for tau, h, g, pressure in zip(obs["tau"], obs["h"], obs["g"], obs["yolk_pressure"]):
    print(f"tau {tau:4.2f}: h {h:5.1f} um, g {g:6.1f} um, yolk pressure {pressure:5.1f} Pa")
print("written times:", folder.solution.times())

# %% [markdown]
# ## The cross-section (paper figure 7)

# %%
cases = load_cases([folder.folder])
fig, caption = figure_sections(cases)
show(fig, "section")

# %% [markdown]
# ## The embryo (paper figure 5)
# A ventral view and a cut-away at the observed section, at tau = 0, about 1.2 and the last
# written time, coloured by region.

# %%
fig, caption = figure_embryo(cases.cases[0])
show(fig, "embryo")

# %% [markdown]
# ## The yolk along the body (paper figure 10)

# %%
fig, caption = figure_yolk(cases.cases[0])
show(fig, "yolk_sections")
