"""The experiment: analyzers' predictions against simulated trials, as the paper ran it on C1-C3.

suite (which scenes) -> predict (every analyzer's plan per block) -> jobs (one simulated run per
trial and PD sequence, in parallel) -> run (`evaluate`: all of it, into an `Evaluation`) ->
results (counts and the JSON of summary.json) -> report (report.md and its pictures). `paper`
holds the paper's own verdicts; `generate` draws random piles at rest.
"""

from .jobs import Job, RunSettings, pd_jobs, run_all, run_job, trial_jobs
from .predict import DEFAULT_PD_BUDGET, Predicted, PredictTask, predict, predict_task, time_calls
from .results import Config, Counts, Evaluation, PdRun, Trial, pd_counts
from .run import EVALUATION_FILES, Hooks, Request, default_workers, evaluate, run_evaluation
from .suite import SUITES, resolve_suite

__all__ = [
    "DEFAULT_PD_BUDGET",
    "EVALUATION_FILES",
    "SUITES",
    "Config",
    "Counts",
    "Evaluation",
    "Hooks",
    "Job",
    "PdRun",
    "PredictTask",
    "Predicted",
    "Request",
    "RunSettings",
    "Trial",
    "default_workers",
    "evaluate",
    "pd_counts",
    "pd_jobs",
    "predict",
    "predict_task",
    "resolve_suite",
    "run_all",
    "run_evaluation",
    "run_job",
    "time_calls",
    "trial_jobs",
]
