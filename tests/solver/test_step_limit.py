"""A Newton solve that the energy terms' step limit stalls fails, and one it only slows does not."""

import numpy as np
import pytest

from conftest import solve_with_term
from vfurrow_fenicsx.solver.bordered import LIMITED_STALL
from vfurrow_fenicsx.solver.errors import LIMIT_STALLED, reason_text

OPTIONS = {"snes_type": "newtonls", "snes_linesearch_type": "basic", "snes_rtol": 1e-9, "snes_atol": 1e-14,
           "snes_max_it": 60, "ksp_type": "preonly", "pc_type": "lu"}


class Throttle:
    """An energy term of no energy whose step limit keeps the same share of every Newton step."""

    def __init__(self, share: float):
        self.share = share

    def add_residual(self, u, b):
        pass

    def add_jacobian(self, u, K):
        pass

    def step_fraction(self, start, trial):
        return self.share

    def hold(self, on):
        pass

    def admissible(self, u, start):
        return True

    def settled(self, before, after):
        return True  # no choices


def _solve(share: float):
    """A linear problem (|R| falls by 1 - share per shortened Newton step), solved with the throttle."""
    return solve_with_term(Throttle(share), OPTIONS)


@pytest.mark.mpi
def test_a_solve_the_step_limit_stalls_fails_after_its_shortened_steps():
    """Each step cut to 0.01: |R| falls by 5 % over LIMITED_STALL steps, less than half: the solve
    fails there with its own reason, and the stepper can cut the load step."""
    record = _solve(0.01)
    assert not record.converged and record.reason == LIMIT_STALLED
    assert len(record.residuals) == LIMITED_STALL + 1
    assert record.residuals[-1] == pytest.approx(0.99 ** LIMITED_STALL * record.residuals[0], rel=1e-6)
    assert "stalled against the self-contact's step limit" in reason_text(record.reason)


@pytest.mark.mpi
def test_a_solve_the_step_limit_only_slows_converges():
    """Each step cut to a half: |R| halves per step, and Newton goes on, past LIMITED_STALL
    shortened steps, to converge in the 30 halvings rtol 1e-9 takes."""
    record = _solve(0.5)
    assert record.converged and record.iterations == 30
    assert np.all(np.diff(record.residuals) <= 0)
