"""Statuses: the words a run ends with and the exit statuses they give.

Owns the four statuses of a run (:data:`STATUSES`: ``completed``, ``stopped`` at a located limit
of the model, ``failed``, ``interrupted``), the words of a run not ended (:data:`RUNNING`) or never
run (:data:`MISSING`), the command line's exit status of each
(:data:`EXIT_STATUS`, :data:`EXIT_INPUT`, :func:`exit_status`) and of a study from its cases'
(:func:`study_exit_status`), and how a study counts them (:func:`count_statuses`). The user
guide's table "Statuses and exit codes" (docs/guide/running.md) is checked against them.

Standard library only: the readers of a finished run or study (``api.StudyResult``, ``study``,
``post``) take the words from here on a machine without the solver.
"""

from __future__ import annotations


def signal_exit_status(signum: int) -> int:
    """The shell's convention for a command ended by a signal: 128 + its number."""
    return 128 + int(signum)


COMPLETED, STOPPED, FAILED, INTERRUPTED = "completed", "stopped", "failed", "interrupted"
STATUSES = {
    COMPLETED: "the run reached load.tau_end (or load.stop_at_closure ended it where the flanks closed)",
    STOPPED: "the run reached a located limit of the model (a node fold, det Fa <= 0, a crease of the basal "
             "surface); the reason says which, where, and whether after or before the flanks closed",
    FAILED: "the solver (Newton or the contact active set, after the step cuts), a broken invariant, or a bug "
            "in the code",
    INTERRUPTED: "a signal (SIGTERM, SIGINT, SIGHUP) ended the run at its last converged step",
}
"""The statuses a run ends with (run.json, summary.csv, :attr:`RunResult.status`), and what each means.
While it runs, run.json says :data:`RUNNING`; a study's summary says :data:`MISSING` for a case not run."""

RUNNING = "running"
"""run.json's status while the run runs (and of a run killed without a word: ``--resume`` goes on with it)."""
MISSING = "missing"
"""The status of a case with no run.json (summary.csv, the report), or of a run folder whose run.json has none."""

EXIT_INPUT = 2
"""The exit status of bad input (``runs.runner.INPUT_ERRORS``): nothing was run."""
EXIT_STATUS = {COMPLETED: 0, FAILED: 1, STOPPED: 3}
"""The command line's exit status of a run by its status; ``interrupted`` by signal N: 128 + N
(:func:`signal_exit_status`). A study's is :func:`study_exit_status` of its cases'."""


def exit_status(status: str, signum: int = 0) -> int:
    """The exit status of a run that ended with ``status`` (``signum``: the signal that interrupted it)."""
    if signum:
        return signal_exit_status(signum)
    return EXIT_STATUS.get(status, EXIT_STATUS[FAILED])


def count_statuses(statuses: list[str]) -> str:
    """'11 completed, 3 stopped at the model's limit': how many cases ended each way, in the order
    of :data:`STATUSES` and then any other (:data:`MISSING`, :data:`RUNNING`); none left out but zeros."""
    words = {STOPPED: "stopped at the model's limit"}
    order = [*STATUSES, *sorted(set(statuses) - set(STATUSES))]
    counts = [(s, statuses.count(s)) for s in order]
    return ", ".join(f"{n} {words.get(s, s)}" for s, n in counts if n) or "no cases"


def study_exit_status(statuses: list[str], signum: int = 0) -> int:
    """The exit status of a study (or of the cases of one job array task) from its cases' statuses:
    128 + N when signal N stopped it, 0 when every case completed, 3 when every case completed or
    stopped at the model's limit (none failed), else 1 (a case failed, was interrupted or is missing)."""
    if signum:
        return signal_exit_status(signum)
    if all(s == COMPLETED for s in statuses):
        return EXIT_STATUS[COMPLETED]
    if all(s in (COMPLETED, STOPPED) for s in statuses):
        return EXIT_STATUS[STOPPED]
    return EXIT_STATUS[FAILED]
