"""The magnitudes that give graded apical tensions the same total force as a uniform one.

    .venv/bin/python -P scripts/equal_force.py 30000        # the magnitudes of configs/studies/force_profiles_2d*.yaml

The total apical force of a tension field T(s) = T0 f(s) over the mesoderm (sharp borders) is its
integral over the mesoderm's reference apical length, int_{-L}^{L} T0 f(s) ds, with L = R_a x the
mesoderm's half angle (90 um x 40 deg = 62.83 um in the default 2D ring); a uniform tension T
gives 2 L T. A graded profile has the same total when T0 = T L / int_0^L f(s) ds. The integral is
the trapezoidal rule on 20001 points of the profile the model evaluates (model.activation.profile).
The mean tension over the mesoderm's apical length is then T for every profile.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from vfurrow_fenicsx.config import ActivationField, Geometry
from vfurrow_fenicsx.model.activation import profile

# the graded profiles of the study, in um (sigmoid: half width, steepness; gaussian: width)
PROFILES = {
    "uniform": {"profile": "uniform"},
    "sigmoid 45 um": {"profile": "sigmoid", "half_width": 45.0, "steepness": 0.15},
    "sigmoid 30 um": {"profile": "sigmoid", "half_width": 30.0, "steepness": 0.15},
    "gaussian 45 um": {"profile": "gaussian", "width": 45.0},
    "gaussian 30 um": {"profile": "gaussian", "width": 30.0},
    "gaussian 20 um": {"profile": "gaussian", "width": 20.0},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mean", type=float, help="the uniform tension (Pa um) whose total force they share")
    args = parser.parse_args()
    geo = Geometry(dimension=2)
    half_length = geo.diameter / 2 * math.radians(geo.mesoderm_half_angle)
    s = np.linspace(0.0, half_length, 20001)
    print(f"mesoderm apical half-length L = {half_length:.2f} um; total force 2 L T = "
          f"{2 * half_length * args.mean:.4g} Pa um^2 per unit depth")
    print("| profile | int_0^L f ds / L | f at the border | magnitude T0 (Pa um) |")
    print("|---|---|---|---|")
    for name, spec in PROFILES.items():
        f = profile(ActivationField(**spec), s)
        share = np.trapezoid(f, s) / half_length
        print(f"| {name} | {share:.4f} | {f[-1]:.4f} | {args.mean / share:.0f} |")


if __name__ == "__main__":
    main()
