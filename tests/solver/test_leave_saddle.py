"""Branch switching's bookkeeping (solver.branching.leave_saddle), apart from any model: which push
is kept, where the fields end, and that the record counts every solve the pushes made."""

import numpy as np
import pytest
from petsc4py import PETSc

from vfurrow_fenicsx.solver import branching
from vfurrow_fenicsx.solver.bordered import StepRecord


class Problem:
    """The few things leave_saddle asks of an EquilibriumProblem: a state vector and its fields."""

    n_extra = 0

    def __init__(self):
        self.x = PETSc.Vec().createSeq(2)
        self.fields = np.zeros(2)

    def join(self, u, extra, out):
        out.getArray()[:] = u

    def read_fields(self, x):
        x.getArray()[:] = self.fields

    def write_fields(self, x):
        self.fields = x.getArray(readonly=True).copy()


class Saddle:
    def restore(self, problem):
        problem.fields = np.zeros(2)


def solves(outcomes, problem):
    """A solve_step that records where each solve started (the pushed fields) and returns the
    outcomes in turn: (converged, negative directions, iterations)."""
    started, queue = [], list(outcomes)

    def solve_step():
        started.append(problem.fields[0])
        converged, negative, its = queue.pop(0)
        return StepRecord(converged, 2 if converged else -1, its, [1.0] * its, its, 0.1 * its, negative)

    return solve_step, started


@pytest.fixture
def mode(monkeypatch):
    def unstable_mode(problem):
        v = PETSc.Vec().createSeq(2)
        v.getArray()[:] = [1.0, 0.0]
        return -0.5, v

    monkeypatch.setattr(branching, "unstable_mode", unstable_mode)


SADDLE = StepRecord(True, 2, 6, [1.0] * 6, 6, 0.6, 1)


def test_the_first_push_to_fewer_negative_directions_is_kept_and_every_solve_counted(mode):
    problem = Problem()
    # +1 comes back to the saddle (1 negative), -1 fails, +3 lands on a stable state
    solve_step, started = solves([(True, 1, 4), (False, None, 7), (True, 0, 9)], problem)
    left = branching.leave_saddle(problem, solve_step, SADDLE, Saddle(), [1.0, 3.0], lambda rec: True)
    assert started == [1.0, -1.0, 3.0]
    assert left.switch.push == 3.0 and left.switch.curvature == -0.5 and left.switch.record.iterations == 9
    assert left.spent.converged and left.spent.negative_directions == 0
    assert left.spent.iterations == 4 + 7 + 9 and left.spent.linear_solves == 20
    assert problem.fields[0] == 3.0  # left where the kept solve started (the fake solve moves nothing)


def test_no_push_leaves_it_back_at_the_saddle_with_its_cost(mode):
    problem = Problem()
    solve_step, started = solves([(True, 1, 4), (True, 1, 5), (True, 1, 3)], problem)
    left = branching.leave_saddle(problem, solve_step, SADDLE, Saddle(), [2.0], lambda rec: True)
    assert started == [2.0, -2.0, 0.0]  # both ways, then solved again from the saddle
    assert left.switch is None and left.spent.converged and left.spent.negative_directions == 1
    assert left.spent.iterations == 4 + 5 + 3


def test_a_push_the_step_refuses_is_not_kept(mode):
    problem = Problem()
    solve_step, started = solves([(True, 0, 4), (True, 0, 5), (False, None, 8)], problem)
    left = branching.leave_saddle(problem, solve_step, SADDLE, Saddle(), [2.0], lambda rec: False)
    assert started == [2.0, -2.0, 0.0] and left.switch is None
    assert not left.spent.converged and left.spent.iterations == 17  # the saddle lost: the step fails


def test_without_a_mode_nothing_is_solved(monkeypatch):
    monkeypatch.setattr(branching, "unstable_mode", lambda problem: None)
    problem = Problem()
    solve_step, started = solves([], problem)
    assert branching.leave_saddle(problem, solve_step, SADDLE, Saddle(), [2.0], lambda rec: True) is None
    assert started == []
