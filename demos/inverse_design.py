# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Inverse design: the activation that gives the furrow you ask for
#
# The forward question is "what furrow does this activation make?". The inverse one is "which
# activation makes this furrow?": here two, each answered by `vf.fit` (the adjoint fit of
# `docs/guide/fitting.md`, one forward run per iterate) and checked against the forward answer
# a sweep of runs gives, on a coarse 2D ring (the paper's discretisation at mesh size 8 um):
#
# 1. **Which mix of constriction and elongation closes the furrow at the paper's activation
#    magnitude?** Along a ray of the (omega_ac, omega_el) plane (`active.rate_norm: 1`, so tau
#    is the distance from the origin, as on the closure map of `docs/results.md` section 0) the
#    flanks meet at a distance that depends on the ray's angle atan(alpha). The paper's alpha = 4
#    point at tau 1.9, (1.14, 0.285), is at distance 1.175: the fit finds the alpha whose ray
#    closes exactly there.
# 2. **How wide must a graded constriction be for a furrow of a given shape?** A sigmoid of the
#    distance from the ventral midline (`activation.constriction`, in cells of 6.5 um) with
#    its half width fitted to h/g = 0.28 at tau 1.5, for a sharp and a smooth edge: which needs
#    less constriction in all? And, by a fit that minimises (`minimise: omega_ac_total`), the
#    half width and steepness of the least constriction in all that gives that furrow.
#
# Run it with `.venv/bin/python demos/inverse_design.py [OUTPUT_FOLDER]` (default
# `results/demo_inverse_design`); it takes about a minute. `mpirun -n 2` works too.

# %%
import math
import sys
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpi4py import MPI

import vfurrow_fenicsx as vf

rank0 = MPI.COMM_WORLD.rank == 0  # every rank runs; rank 0 speaks and draws
REPO = Path(vf.__file__).resolve().parents[1]  # the checkout's scenes, configs/

# the output folder: the script's argument; on the documentation site, executed as a notebook
# (whose sys.argv is the kernel's), results/ of the folder it runs in
args = [] if "ipykernel" in sys.modules else sys.argv[1:]
output = Path(args[0] if args else "results/demo_inverse_design")
coarse = ["preset=paper", "mesh.size=8", "output.xdmf=false"]

# %% [markdown]
# ## 1. The ray that closes at the paper's magnitude
# A fit is a file or a mapping: the scene (`base`, with its overrides in `set`), the keys to fit
# within bounds, and the target. The closure tau is located to 1e-4 here (the default 0.01
# is too coarse to fit to); the fit takes it where the flanks' gap, linearised at the open end
# of the closure bracket, meets 0.

# %%
ray = [*coarse, "active.rate_norm=1", "load.tau_end=2.5", "load.steps=25", "load.closure_tolerance=1e-4"]
paper_distance = math.hypot(1.14, 0.285)
fitted = vf.fit({"name": "closing_ray", "base": str(REPO / "configs" / "cross_section_2d.yaml"), "set": ray,
                 "parameters": {"active.alpha": [1.0, 12.0]}, "target": [{"closure_tau": paper_distance}]},
                output / "closing_ray")
alpha_fit = fitted.fitted["active.alpha"]
if rank0:
    print(f"fit: alpha = {alpha_fit:.4f} closes at distance {paper_distance:.4f} "
          f"({fitted.forward_runs} forward runs, misfit {fitted.misfit:.1e})")

# %% [markdown]
# What the closure map says: the same rays run forward (each to where its flanks meet,
# `load.stop_at_closure`), their closure distances against alpha, and where the curve between
# them crosses 1.175.

# %%
sweep = [3.0, 4.0, 5.0, 6.0]
closing = []
for alpha in sweep:
    scene = vf.load_scene(REPO / "configs" / "cross_section_2d.yaml",
                          [*ray, f"active.alpha={alpha}", "load.stop_at_closure=true", f"name=ray_{alpha:g}"])
    result = vf.run(scene, output / f"ray_{alpha:g}", overwrite=True)
    closing.append(result.rows[-1]["closure_tau"])
closing = np.array(closing)
k = int(np.flatnonzero(np.diff(np.sign(closing - paper_distance)) != 0)[0])
alpha_map = sweep[k] + (paper_distance - closing[k]) * (sweep[k + 1] - sweep[k]) / (closing[k + 1] - closing[k])
if rank0:
    for alpha, tau in zip(sweep, closing):
        print(f"  alpha {alpha:g}: closes at distance {tau:.4f}")
    print(f"map: alpha = {alpha_map:.4f} by linear interpolation between {sweep[k]:g} and {sweep[k + 1]:g} "
          f"({len(sweep)} runs); the fit's {alpha_fit:.4f}")

# %% [markdown]
# ## 2. The narrowest graded constriction for a furrow of a given shape
# The constriction's factor is 1 / (1 + exp(k (d - w))) of the distance d from the midline (in
# cells), w its half width and k its steepness; elongation and the ectoderm's shortening stay
# uniform. For a sharp edge (k = 1 per cell) and a smooth one (k = 0.25), the fit finds the w
# that gives h/g = 0.28 at tau 1.5 (before the paper's wedge folds the cells' corners, near tau
# 1.85 at this size). The constriction in all is the factor's integral over the mesoderm's
# half width (40 deg, 9.7 cells: the region's own border left out), in cells.

# %%
profile = ["activation.constriction.profile=sigmoid", "activation.constriction.unit=cells",
           "activation.constriction.cell_width=6.5"]
target_ratio, mesoderm_cells = 0.28, 9.7
designs = {}
for steepness in (1.0, 0.25):
    fitted = vf.fit({"name": f"profile_k{steepness:g}", "base": str(REPO / "configs" / "cross_section_2d.yaml"),
                     "set": [*coarse, *profile, f"activation.constriction.steepness={steepness}"],
                     "parameters": {"activation.constriction.half_width": {"bounds": [3.0, 14.0], "start": 8.0}},
                     "target": [{"tau": 1.5, "h_over_g": target_ratio}]},
                    output / f"profile_k{steepness:g}")
    w = fitted.fitted["activation.constriction.half_width"]
    d = np.linspace(0.0, mesoderm_cells, 2001)
    factor = 1.0 / (1.0 + np.exp(steepness * (d - w)))
    total = float(np.sum(0.5 * (factor[1:] + factor[:-1]) * np.diff(d)))
    designs[steepness] = (w, total, d, factor, fitted.forward_runs)
    if rank0:
        print(f"k = {steepness:g} per cell: half width {w:.3f} cells, constriction in all {total:.3f} cells "
              f"({fitted.forward_runs} forward runs, misfit {fitted.misfit:.1e})")

# %% [markdown]
# The same question asked of the fit directly: the half width and the steepness both free (k
# between the smooth and the sharp edge), h/g = 0.28 at tau 1.5 the constraint, and the least
# `omega_ac_total` (the constriction's omega integrated over the apical surface, um) the
# objective: scipy's SLSQP with the adjoint's gradients, one forward run an iterate
# (`docs/guide/fitting.md`, "The least activation").

# %%
least = vf.fit({"name": "least_constriction", "base": str(REPO / "configs" / "cross_section_2d.yaml"),
                "set": [*coarse, *profile],
                "parameters": {"activation.constriction.half_width": {"bounds": [3.0, 14.0], "start": 8.0},
                               "activation.constriction.steepness": {"bounds": [0.25, 1.0], "start": 0.5}},
                "target": [{"tau": 1.5, "h_over_g": target_ratio}], "minimise": "omega_ac_total"},
               output / "least_constriction")
w_least = least.fitted["activation.constriction.half_width"]
k_least = least.fitted["activation.constriction.steepness"]
d = np.linspace(0.0, mesoderm_cells, 2001)
factor = 1.0 / (1.0 + np.exp(k_least * (d - w_least)))
total_least = float(np.sum(0.5 * (factor[1:] + factor[:-1]) * np.diff(d)))
if rank0:
    print(f"least: half width {w_least:.3f} cells, k {k_least:.3f} per cell, constriction in all {total_least:.3f} "
          f"cells, omega_ac_total {least.objective:.4f} um ({least.status}, {least.forward_runs} forward runs, "
          f"h/g {least.evaluations[-1].observed[(1.5, 'h_over_g')]:.6f})")

# %% [markdown]
# ## The answers, drawn
# Each fit takes a handful of forward runs to a misfit at round-off; the sweep's answer is as
# good as its interpolation between rays (the curve bends), and a finer one costs a run a ray.
# The closure map (`docs/results.md` section 0) is the same sweep over every angle, at the
# paper's discretisation; the fit asks only about the ray it needs.

# %%
if not rank0:
    sys.exit(0)
fig = Figure(figsize=(10, 4))
FigureCanvasAgg(fig)
left, right = fig.subplots(1, 2)
left.plot(sweep, closing, "o-", label="forward runs (the closure map's rays)")
left.axhline(paper_distance, color="grey", lw=0.8, ls="--", label="the paper's magnitude, 1.175")
left.plot([alpha_fit], [paper_distance], "r*", ms=12, label=f"fit: alpha = {alpha_fit:.3f}")
left.set(xlabel="alpha = omega_ac / omega_el", ylabel="closure distance |(omega_ac, omega_el)|",
         title="the ray that closes at the paper's magnitude")
left.legend(fontsize=8)
for steepness, (w, total, d, factor, _) in designs.items():
    right.plot(d, factor, label=f"k = {steepness:g}/cell: w = {w:.2f}, in all {total:.2f} cells")
right.plot(d, 1.0 / (1.0 + np.exp(k_least * (d - w_least))), "k:",
           label=f"least (k = {k_least:.2f}/cell): w = {w_least:.2f}, in all {total_least:.2f} cells")
right.set(xlabel="distance from the ventral midline (cells)", ylabel="constriction factor",
          title=f"half widths for h/g = {target_ratio} at tau 1.5")
right.legend(fontsize=8)
fig.tight_layout()
fig.savefig(output / "inverse_design.png", dpi=90)
print(f"wrote {output / 'inverse_design.png'}")
if "ipykernel" in sys.modules:  # the site's page shows it
    from IPython.display import Image, display

    display(Image(filename=str(output / "inverse_design.png")))
