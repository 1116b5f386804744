"""A load step of held solves (solver/bordered.py, ``EquilibriumProblem.solve``): a term whose
choice, made afresh at each solve's end, flips for ever ends the step as settled when the solves
move the state by less than the term resolves, and as unsettled (reason -500) when they do not."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import solve_with_term
from vfurrow_fenicsx.solver.bordered import HELD_SOLVES
from vfurrow_fenicsx.solver.errors import UNHELD

OPTIONS = {"snes_type": "newtonls", "snes_linesearch_type": "basic", "snes_rtol": 1e-10, "snes_atol": 1e-12,
           "snes_max_it": 20, "ksp_type": "preonly", "pc_type": "lu"}


class Flip:
    """The energy s a . u with a choice s = +-1 that flips whenever it is made afresh (each
    ``hold(True)``): each held solve moves u by 2 K^-1 a from the last one's end, so the choices
    never settle; settled when a solve moves no value by more than ``resolution``."""

    def __init__(self, strength: float, resolution: float):
        self.strength, self.resolution = strength, resolution
        self.sign, self.holds, self.moves = 1.0, 0, []

    def add_residual(self, u, b):
        b[: len(b)] += self.sign * self.strength

    def add_jacobian(self, u, K):
        K.assemble()

    def step_fraction(self, start, trial):
        return 1.0

    def hold(self, on):
        if on:
            self.sign, self.holds = -self.sign, self.holds + 1

    def admissible(self, u, start):
        return True

    def settled(self, before, after):
        move = MPI.COMM_WORLD.allreduce(float(np.abs(after - before).max(initial=0.0)), op=MPI.MAX)
        self.moves.append(move)
        return move < self.resolution


def _solve(term):
    return solve_with_term(term, OPTIONS)


@pytest.mark.mpi
def test_choices_that_flip_by_less_than_the_term_resolves_settle_at_the_second_solve():
    """a = 1e-6 per dof: the afresh residual (1.4e-5) is far above the tolerance at every end, the
    second solve moves u by 5.2e-5 against a resolution of 1e-4: settled, the step converged
    after two held solves."""
    term = Flip(1e-6, 1e-4)
    record = _solve(term)
    assert record.converged and term.holds == 3  # the first solve's, and two afresh checks
    assert len(term.moves) == 1 and 1e-5 < term.moves[0] < 1e-4
    assert record.residuals[-1] < 1e-12 < 1e-6 < record.residuals[-2]  # an afresh start, then held


@pytest.mark.mpi
def test_choices_that_flip_by_more_than_the_term_resolves_fail_unsettled():
    """The same flips against a resolution of 1e-5: every solve moves u by 5.2e-5, the step fails
    with reason -500 after HELD_SOLVES solves."""
    term = Flip(1e-6, 1e-5)
    record = _solve(term)
    assert not record.converged and record.reason == UNHELD
    assert len(term.moves) == HELD_SOLVES - 1 and min(term.moves) > 1e-5
