# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # A furrow driven by forces
#
# The paper imposes the cells' shape changes; `forces` drives the model with contractile
# tensions instead (`docs/model.md` section 12). Here the force-driven 2D reference
# (`configs/force_2d.yaml`: every active strain 0, a uniform apical tension in the mesoderm
# ramped to its magnitude over tau 0 to 1) runs on a coarse ring beside the same tension read
# from a table of myosin intensities against the distance from the ventral midline, as a
# measured profile would be given; each run says whether, where and when its furrow closes, and
# their sections are drawn side by side.
#
# Run it with `.venv/bin/python demos/force_2d.py [OUTPUT_FOLDER]` (default
# `results/demo_force_2d`); it takes some seconds. `mpirun -n 2` works too.

# %%
import sys
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from mpi4py import MPI

import vfurrow_fenicsx as vf
from vfurrow_fenicsx.post.report import load_cases
from vfurrow_fenicsx.post.report.figures import figure_sections

rank0 = MPI.COMM_WORLD.rank == 0  # every rank runs; rank 0 speaks and draws
REPO = Path(vf.__file__).resolve().parents[1]  # the checkout's scenes, configs/

# the output folder: the script's argument; on the documentation site, executed as a notebook
# (whose sys.argv is the kernel's), results/ of the folder it runs in
args = [] if "ipykernel" in sys.modules else sys.argv[1:]
output = Path(args[0] if args else "results/demo_force_2d")

# %% [markdown]
# ## The scenes
# The shipped scene, coarse (the paper's discretisation at mesh size 6 um, 5 load steps). The
# table's factors multiply the magnitude: 1 on the midline, falling to 0.2 at 50 um, as a
# myosin intensity normalised by its midline value might; beyond the table's last distance the
# factor keeps its last value, and the region (the mesoderm) bounds it. The tension is given
# in Pa um and enters divided by E: T / (E t) = 0.94 here, and only that ratio shapes the furrow.

# %%
coarse = ["preset=paper", "mesh.size=6", "load.steps=5"]
measured = [[0, 1.0], [15, 0.95], [30, 0.7], [40, 0.45], [50, 0.2]]  # (um from the midline, factor)
scenes = {
    "uniform": [],
    "table": ["forces.apical_tension.profile=table", f"forces.apical_tension.table={measured}"],
}
folders = []
for name, keys in scenes.items():
    scene = vf.load_scene(REPO / "configs" / "force_2d.yaml", [*coarse, *keys, f"name=force_{name}"])
    result = vf.run(scene, output / name, overwrite=True)
    folders.append(result.folder)
    last = result.rows[-1]
    if rank0:
        closed = f"closed at tau {last['closure_tau']:.3f}" if last["furrow_closed"] == 1.0 else "open"
        print(f"{name:8s} {result.status}: tau {last['tau']:.2f}, apical tension {last['apical_tension']:.0f} Pa um, "
              f"h = {last['h']:.1f} um, g = {last['g']:.1f} um, {closed}")

# %% [markdown]
# ## The sections
# `report`'s section figure of the two run folders (read from their files, no solver needed).
# The uniform tension constricts the mesoderm's apices into a wedge without folding the sheet
# (`docs/results.md` section 11: no uniform apical tension closes this furrow); the graded one
# constricts the midline's cells most.

# %%
if not rank0:
    sys.exit(0)
fig, caption = figure_sections(load_cases(folders))
FigureCanvasAgg(fig)
fig.savefig(output / "sections.png", dpi=90)
print(f"wrote {output / 'sections.png'}")
if "ipykernel" in sys.modules:  # the site's page shows it
    from IPython.display import Image, display

    display(Image(filename=str(output / "sections.png")))
