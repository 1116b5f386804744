# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Reading a study folder without the solver
#
# A study (many runs of one scene, each in its own folder, with one `summary.csv`) is run where
# the solver is, a cluster say; reading it back and drawing it needs only the package's own
# dependencies (numpy, h5py, matplotlib, pyyaml, pydantic): `pip install vfurrow_fenicsx` on a
# laptop. This page makes a tiny 2D study with the command line in another process, then reads
# it in this one, which never imports dolfinx, MPI or PETSc (the last cell checks it).
#
# Run it with `python demos/read_study.py [OUTPUT_FOLDER]` (default `results/demo_read_study`);
# it takes some seconds.

# %%
import csv
import subprocess
import sys
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import vfurrow_fenicsx as vf
from vfurrow_fenicsx.post.report import load_cases
from vfurrow_fenicsx.post.report.figures import figure_sections

# the output folder: the script's argument; on the documentation site, executed as a notebook
# (whose sys.argv is the kernel's), results/ of the folder it runs in
args = [] if "ipykernel" in sys.modules else sys.argv[1:]
output = Path(args[0] if args else "results/demo_read_study")
output.mkdir(parents=True, exist_ok=True)


def show(fig: Figure, name: str) -> None:
    """Save the figure as OUTPUT/name.png; on the site's page, show it too."""
    FigureCanvasAgg(fig)
    fig.savefig(output / f"{name}.png", dpi=100)
    print(f"wrote {output / f'{name}.png'}")
    if "ipykernel" in sys.modules:
        from IPython.display import Image, display

        display(Image(filename=str(output / f"{name}.png")))


# %% [markdown]
# ## A tiny study, made elsewhere
# Three values of alpha on a coarse plane-strain half ring (mesh size 15 um) with the exact yolk
# and the vitelline circle, to tau = 1.2 in 4 load steps. The study file says the scene inline;
# the command line runs it in a process of its own, as a cluster's job array would
# (the user guide's studies page).

# %%
study_file = output / "tiny_2d.yaml"
study_file.write_text("""\
name: tiny_2d
scene:
  preset: paper
  geometry: {dimension: 2, symmetry: half}
  mesh: {size: 15}
  load: {tau_end: 1.2, steps: 4}
sweep:
  active.alpha: [2, 4, inf]
""")
folder = output / "tiny_2d"
done = subprocess.run([sys.executable, "-m", "vfurrow_fenicsx", "study", str(study_file), "--output", str(folder)],
                      capture_output=True, text=True)
print(done.stdout.strip().splitlines()[-1])
assert done.returncode in (0, 3), done.stderr

# %% [markdown]
# ## The study and its summary
# `vf.load_study` reads and validates the study file (its cases and their ids); `summary.csv`
# holds a row per case: the swept keys, the status and the final step's observables.

# %%
study = vf.load_study(study_file)
print(f"{study.name}: {len(study.cases)} cases:", ", ".join(case.id for case in study.cases))
with open(folder / "summary.csv", newline="") as f:
    summary = list(csv.DictReader(f))
for row in summary:
    print(f"{row['case']:<24} {row['status']:<10} tau {float(row['tau_reached']):.2f}  "
          f"h {float(row['h']):6.2f} um  g {float(row['g']):6.2f} um  h/g {float(row['h_over_g']):.3f}")

# %% [markdown]
# ## Each case's run folder
# `vf.read_run` reads a run folder from its files alone: `observables.csv` as arrays, `run.json`
# (the record, the resolved scene, the status) and the written fields. Here h/g against tau,
# one curve a case.

# %%
fig = Figure(figsize=(6, 3.5), layout="constrained")
ax = fig.subplots()
for row in summary:
    run = vf.read_run(folder / row["folder"])
    ax.plot(run.observables["tau"], run.observables["h_over_g"], "o-", label=f"alpha {row['active.alpha']}")
ax.set_xlabel("tau (-)")
ax.set_ylabel("h/g (-)")
ax.set_title("tiny_2d: furrow depth over span")
ax.legend()
ax.grid(alpha=0.3)
show(fig, "h_over_g")

# %% [markdown]
# ## The final sections, as the report draws them
# `vfurrow report FOLDER` draws the paper's figures from the folder; the same figures are
# functions of `vfurrow_fenicsx.post.report`: here the final section of every case (the paper's
# figures 6 and 7).

# %%
fig, caption = figure_sections(load_cases([folder]))
show(fig, "sections")
print(caption)

# %% [markdown]
# ## No solver was needed
# Nothing of the solver's world was imported by this process.

# %%
solver = sorted(name for name in sys.modules if name.split(".")[0] in {"dolfinx", "petsc4py", "mpi4py", "ufl", "basix"})
print("solver modules imported:", solver or "none")
assert not solver
