"""Closure: the furrow's closure point located inside a load step, by bisection.

Owns :class:`ClosureLocator`, the step observer that, at the first converged step whose
flanks meet (``furrow_closed`` = 1), bisects that step: from the state of the step before it
(kept after every converged step) it solves the model at the middle tau, asks whether the
flanks meet there, and halves the bracket until it is at most twice ``load.closure_tolerance``
wide (a step already that short, cut by failed attempts, is its own bracket: no solve). The
step's ``closure_tau`` (and the run state the observables keep, so every later row
and a resumed run have it too) becomes the bracket's middle, within +- the tolerance of where
the flanks first meet; the model is then put back exactly into the step's own state, so the
run goes on as if nothing had been solved. The bisection's solves are in run.json
(``closure_bisection``). A bisection solve that fails leaves the bracket as it is. The converged
state at the bracket's open end is kept (``open_side``) for a closure sensitivity in the run.
"""

from __future__ import annotations

import logging

from ..solver.errors import reason_text
from ..solver.stepping import SolverState
from .observables import CLOSURE_TAU, furrow_at_section

logger = logging.getLogger(__name__)


class ClosureLocator:
    """The step observer that locates closure_tau inside the step where the flanks first meet.

    Runs right after the observables (it corrects the step's row) and before anything is written.
    """

    def __init__(self, sim, observables, record: dict, tau0: float = 0.0):
        self.sim, self.observables, self.record = sim, observables, record
        self.tolerance = sim.scene.load.closure_tolerance
        self.before = SolverState.save(sim.problem, tau0)  # the last converged state before this step
        self.done = CLOSURE_TAU in observables.state  # a resumed run that had closed already
        # the converged state at the open end of the closure bracket, once located in this process
        # (the closure tau's sensitivity is taken there, ``sensitivity.closure_sensitivities``)
        self.open_side: SolverState | None = None

    def on_step(self, step) -> None:
        closed = step.row.get("furrow_closed") == 1.0
        if not self.done and closed:
            self.open_side = self.before
            if self.tolerance > 0:
                if step.tau - self.before.tau > 2 * self.tolerance:
                    located, self.open_side = self._bisect(step.tau)
                else:  # a step as short as the bracket already (cut by failed attempts): its middle
                    located = self._bracketed(self.before.tau, step.tau, 0, 0, "")
                self.observables.state[CLOSURE_TAU] = located
                step.row[CLOSURE_TAU] = located
        self.done = self.done or closed
        if not self.done:
            self.before = SolverState.save(self.sim.problem, step.tau)

    def _bisect(self, tau: float) -> tuple[float, SolverState]:
        """The located closure tau, and the converged state at the bracket's open end."""
        sim = self.sim
        after = SolverState.save(sim.problem, tau)
        lo, hi, base = self.before.tau, tau, self.before
        solves, iterations, ended_early = 0, 0, ""
        try:
            while hi - lo > 2 * self.tolerance:
                mid = 0.5 * (lo + hi)
                base.restore(sim.problem)
                sim.apply_tau(mid)
                record = sim.solve_step()
                solves, iterations = solves + 1, iterations + record.iterations
                if not record.converged:
                    ended_early = f"the solve at tau = {mid:.6g} failed ({reason_text(record.reason)})"
                    break
                if furrow_at_section(sim)["furrow_closed"] == 1.0:
                    hi = mid
                else:
                    lo, base = mid, SolverState.save(sim.problem, mid)
        finally:  # the step's own state, exactly
            after.restore(sim.problem)
            sim.apply_tau(tau)
        return self._bracketed(lo, hi, solves, iterations, ended_early), base

    def _bracketed(self, lo: float, hi: float, solves: int, iterations: int, ended_early: str) -> float:
        """The bracket's middle, within half its width of the flanks' meeting, recorded in run.json."""
        located = 0.5 * (lo + hi)
        self.record["closure_bisection"] = {"bracket": [lo, hi], "closure_tau": located, "solves": solves,
                                            "iterations": iterations, "ended_early": ended_early or None}
        logger.info("  closure located at tau %.4f (between %.4f and %.4f, %d solves%s)", located, lo, hi, solves,
                    f"; {ended_early}" if ended_early else "")
        return located
