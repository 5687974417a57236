"""What an evaluation found, and the one place it becomes JSON: trials (predicted against
observed falls), PD's executed sequences, their counts, and `summary.json`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..model.masses import SCENE
from ..model.scene import Scene
from ..provenance import SCHEMA_VERSION, versions
from .paper import Comparison, compare_all

if TYPE_CHECKING:  # the simulation loads only where runs happen
    pass


@dataclass(frozen=True, kw_only=True)
class Trial:
    """One block pulled out of the intact pile: predicted against observed falls."""

    config: str
    block: str
    predicted: tuple[str, ...]  # the analyzer's fall set, the pulled block excluded
    observed: tuple[str, ...]  # blocks the simulation moved beyond the thresholds
    displacement_cm: dict[str, float] = field(default_factory=dict)  # every other block
    arm_contacts: tuple[str, ...] = ()
    run_dir: str = ""  # relative to the evaluation's folder
    error: str | None = None  # the run could not be completed (block out of reach, ...)
    predicted_by: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # every analyzer's
    # per analyzer that predicted a collapse but fewer blocks than fell: were the others knocked?
    # (exact statics keeps them standing: a cascade, which statics cannot see)
    cascade_by: Mapping[str, bool] = field(default_factory=dict)
    cascade: bool = False  # the same, for the trial's own prediction (the first analyzer's)


@dataclass(frozen=True, kw_only=True)
class PdRun:
    """PD's sequence for a target that cannot be pulled at once, executed."""

    config: str
    target: str
    sequence: tuple[str, ...] | None  # None: PD found no safe sequence (nothing to execute)
    collapsed: bool | None
    moved_at_step: tuple[tuple[str, ...], ...] = ()  # per executed step; stops at a collapse
    paper_case: bool = False
    paper_sequence: bool = False  # the sequence is one the paper names for this case
    run_dir: str = ""
    error: str | None = None
    analyzer: str = ""  # whose plan this is
    exhausted: bool = False  # PD ran out of its call budget (then sequence is None)


@dataclass(frozen=True)
class Counts:
    trials: int
    safe_predicted: int
    safe_observed: int
    correct_safe: int  # predicted safe, nothing fell
    dangerous: int  # predicted safe, something fell
    over_cautious: int  # predicted a fall, nothing fell
    exact: int  # the predicted fall set is the observed one
    errors: int = 0  # trials that did not complete (left out of the other counts)
    fewer: int = 0  # a collapse predicted and seen, but fewer blocks predicted than fell ...
    cascades: int = 0  # ... of which every missed block stands by exact statics (knocked)

    @classmethod
    def of(cls, trials: Sequence[Trial], analyzer: str | None = None) -> Counts:
        """Counts of the trials' own predictions, or of `analyzer`'s."""
        done = [t for t in trials if t.error is None]
        predicted = [t.predicted_by[analyzer] if analyzer else t.predicted for t in done]
        p = [not x for x in predicted]
        o = [not t.observed for t in done]
        return cls(
            trials=len(done),
            safe_predicted=sum(p),
            safe_observed=sum(o),
            correct_safe=sum(a and b for a, b in zip(p, o, strict=True)),
            dangerous=sum(a and not b for a, b in zip(p, o, strict=True)),
            over_cautious=sum(b and not a for a, b in zip(p, o, strict=True)),
            exact=sum(set(x) == set(t.observed) for x, t in zip(predicted, done, strict=True)),
            errors=len(trials) - len(done),
            fewer=sum(
                bool(x) and bool(set(t.observed) - set(x))
                for x, t in zip(predicted, done, strict=True)
            ),
            cascades=sum(
                t.cascade_by.get(analyzer, False) if analyzer else t.cascade for t in done
            ),
        )

    def to_json(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class Config:
    scene: Scene
    trials: tuple[Trial, ...]
    relations_match: bool  # the relations the predictions used equal the geometric ones

    @property
    def counts(self) -> Counts:
        return Counts.of(self.trials)


@dataclass(frozen=True, kw_only=True)
class Evaluation:
    suite: str
    mode: str
    analyzer: str
    prediction: str  # "perceived" or "geometry"
    seed: int
    moved_cm: float
    configs: dict[str, Config]
    pd: tuple[PdRun, ...]  # the first analyzer's runs first, then each other's
    analyzers: tuple[str, ...] = ()  # all compared, the first is `analyzer`
    us_per_call: Mapping[str, float] = field(default_factory=dict)  # measured, not repeatable
    planner: str = "pd"
    masses: Mapping[str, Any] = field(default_factory=dict)  # what the analyzers were told

    @property
    def told(self) -> dict[str, Any]:
        """What the analyzers were told of the masses (`model.masses`), as JSON."""
        return dict(self.masses) or SCENE.to_json()

    def pd_of(self, analyzer: str) -> tuple[PdRun, ...]:
        return tuple(r for r in self.pd if r.analyzer == analyzer)

    def counts_of(self, analyzer: str) -> Counts:
        """One analyzer's counts over every trial of every configuration."""
        return Counts.of([t for c in self.configs.values() for t in c.trials], analyzer)

    def comparison(self, measured: bool = True) -> dict[str, dict[str, Any]]:
        """Per analyzer: trials, exact, dangerous, over_cautious, us_per_call (unless not
        `measured`) and PD."""
        out = {}
        for name in self.analyzers:
            c = self.counts_of(name)
            out[name] = {
                "trials": c.trials, "exact": c.exact, "dangerous": c.dangerous,
                "over_cautious": c.over_cautious, "correct_safe": c.correct_safe,
                "fewer_than_seen": c.fewer, "cascades": c.cascades,
                "us_per_call": round(self.us_per_call.get(name, 0.0), 1),
                "pd": pd_counts(self.pd_of(name)),
                "pd_collapses": [_collapse(r) for r in self.pd_of(name) if r.collapsed],
            }  # fmt: skip
            if not measured:
                del out[name]["us_per_call"]
        return out

    @property
    def paper(self) -> list[Comparison]:
        trials = {
            n: {t.block: t for t in c.trials if t.error is None} for n, c in self.configs.items()
        }
        source = " (perceived)" if self.prediction == "perceived" else ""
        return compare_all(trials, self.moved_cm, source)

    @property
    def runs(self) -> int:
        """The simulated runs made: one per trial, one per distinct PD sequence (analyzers that
        planned the same sequence share its run)."""
        trials = sum(len(c.trials) for c in self.configs.values())
        return trials + len({r.run_dir for r in self.pd if r.run_dir})

    def pd_clean(self) -> tuple[int, int]:
        """The evaluation's own PD sequences: how many ran clean, of how many attempted."""
        own = [r for r in self.pd_of(self.analyzer) if r.sequence]
        return sum(1 for r in own if not r.collapsed and not r.error), len(own)

    def not_run(self) -> list[str]:
        """One line per trial or PD sequence that could not be run: which, and why."""
        lines = [f"{name}/{t.block}: not run: {t.error}" for name, c in self.configs.items()
                 for t in c.trials if t.error]  # fmt: skip
        lines += [f"{r.config}/{r.target} (PD {' -> '.join(r.sequence or ())}): not run: {r.error}"
                  for r in self.pd_of(self.analyzer) if r.error]  # fmt: skip
        return lines

    def summary(self, measured: bool = True) -> dict[str, Any]:
        """The summary.json object. A rerun gives the same one but for `us_per_call`, the only
        measured time in it (left out when not `measured`)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "versions": versions(),
            "suite": self.suite,
            "mode": self.mode,
            "analyzer": self.analyzer,
            "planner": self.planner,
            "masses": self.told,
            "prediction": self.prediction,
            "seed": self.seed,
            "moved_cm": self.moved_cm,
            "configs": {name: _config_json(c) for name, c in self.configs.items()},
            "pd": [_pd_json(r) for r in self.pd_of(self.analyzer)],
            "analyzers": self.comparison(measured),
            "paper": [
                {
                    "config": c.verdict.config,
                    "block": c.verdict.block,
                    "paper": c.verdict.says,
                    "ours": c.ours,
                    "match": c.match,
                    "reason": c.reason,
                }
                for c in self.paper
            ],
        }


def cell(trial: Trial, column: str) -> str:
    """'pulled', 'hit', 'miss', 'over' or '' (neither predicted nor seen)."""
    if column == trial.block:
        return "pulled"
    predicted, seen = column in trial.predicted, column in trial.observed
    return {(True, True): "hit", (False, True): "miss", (True, False): "over"}.get(
        (predicted, seen), ""
    )


def outcome(trial: Trial) -> str:
    """One word for a row: how the prediction fared."""
    if trial.error:
        return "error"
    predicted, seen = set(trial.predicted), set(trial.observed)
    if predicted == seen:
        return "exact" if seen else "safe"
    if not predicted:
        return "dangerous"
    if not seen:
        return "over-cautious"
    return "misses some" if seen - predicted else "over-predicts"


def pd_counts(runs: Sequence[PdRun]) -> dict[str, int]:
    """How one analyzer's PD fared: plans made, and their sequences executed."""
    executed = [r for r in runs if r.sequence and r.error is None and r.collapsed is not None]
    return {
        "targets": len({(r.config, r.target) for r in runs}),
        "no_sequence": sum(r.sequence is None and not r.exhausted for r in runs),
        "over_budget": sum(r.exhausted for r in runs),
        "executed": len(executed),
        "clean": sum(not r.collapsed for r in executed),
        "errors": sum(r.error is not None for r in runs),
    }


def _collapse(r: PdRun) -> dict[str, Any]:
    step = next(i for i, m in enumerate(r.moved_at_step) if m)
    return {"config": r.config, "target": r.target, "sequence": list(r.sequence or ()),
            "step": step + 1, "moved": list(r.moved_at_step[step]), "run": r.run_dir}  # fmt: skip


def _config_json(c: Config) -> dict[str, Any]:
    trials = {
        t.block: {
            "predicted": list(t.predicted),
            **(
                {"predicted_by": {k: list(v) for k, v in t.predicted_by.items()}}
                if len(t.predicted_by) > 1
                else {}
            ),
            "observed": list(t.observed),
            "run": t.run_dir,
            **({"error": t.error} if t.error else {}),
            **({"arm_contacts": list(t.arm_contacts)} if t.arm_contacts else {}),
            **({"cascade": True} if t.cascade else {}),
        }
        for t in c.trials
    }
    return {"trials": trials, "counts": c.counts.to_json(), "relations_match": c.relations_match}


def _pd_json(r: PdRun) -> dict[str, Any]:
    return {
        "config": r.config,
        "target": r.target,
        "sequence": list(r.sequence) if r.sequence else None,
        "collapsed": r.collapsed,
        "moved_at_step": [list(m) for m in r.moved_at_step],
        "paper_case": r.paper_case,
        "paper_sequence": r.paper_sequence,
        "run": r.run_dir,
        **({"error": r.error} if r.error else {}),
        **({"over_budget": True} if r.exhausted else {}),
    }
