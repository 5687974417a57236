"""What the paper reports for single pulls (`../shared/paper/FACTS.md`), and how our trials
compare with it.

Each verdict holds only what the paper states: QS's call (safe or not), the simulator's call,
the blocks it names as falling, and how the two relate ("over": QS predicted more than fell,
"miss": some block fell that QS did not predict). A comparison checks each stated part
against a trial and, where one fails, says why in one line computed from the trial itself.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, Protocol

Relation = Literal["agree", "over", "miss"]


@dataclass(frozen=True)
class PaperVerdict:
    config: str
    block: str
    qs_safe: bool  # the paper's QS says nothing else falls
    sim_safe: bool  # the paper's simulation shows nothing else moving
    relation: Relation
    sim_falls: frozenset[str] = frozenset()  # blocks the paper names as falling in simulation
    sim_falls_exact: bool = False  # ... and no others
    says: str = ""  # the paper's claim, in a few words


def _safe(config: str, *blocks: str) -> tuple[PaperVerdict, ...]:
    return tuple(
        PaperVerdict(config, b, True, True, "agree", says="safe; simulation agrees") for b in blocks
    )


def _over(config: str, *blocks: str) -> tuple[PaperVerdict, ...]:
    says = "QS predicts more falls than seen"
    return tuple(PaperVerdict(config, b, False, False, "over", says=says) for b in blocks)


def _missed(
    config: str, block: str, says: str, falls: tuple[str, ...] = (), exact: bool = False
) -> PaperVerdict:
    """QS calls `block` safe, and the simulation collapses (`falls` among what fell)."""
    return PaperVerdict(config, block, True, False, "miss", frozenset(falls), exact, says)


VERDICTS: tuple[PaperVerdict, ...] = (
    *_safe("c1", "b2", "b3", "b5", "b6", "b13", "b15"),
    *_over("c1", "b4", "b8"),
    PaperVerdict("c1", "b7", False, False, "miss", says="QS misses some blocks that fell"),
    PaperVerdict("c1", "b11", False, False, "miss", says="QS misses some blocks that fell"),
    *_safe("c2", "b1", "b3", "b5", "b6", "b8", "b12", "b13", "b14", "b15"),
    _missed("c2", "b10", "QS: safe; simulation: b6 and b7 fall", ("b6", "b7"), exact=True),
    *_over("c2", "b4", "b9"),
    *_safe("c3", "b1", "b2", "b3", "b4", "b7", "b15"),
    _missed("c3", "b6", "QS: safe; simulation collapses"),
    _missed("c3", "b14", "QS: safe; simulation: b13 and b15 fall", ("b13", "b15")),
)


@dataclass(frozen=True)
class PaperPd:
    """A sequence of the paper's Table 1 and what its simulation showed."""

    config: str
    target: str
    sequence: tuple[str, ...]
    collapses: bool | None  # None: the paper reports no outcome for it
    says: str


PD_CASES: tuple[PaperPd, ...] = (
    PaperPd("c2", "b2", ("b6", "b7", "b5", "b2"), False, "a correct, non-trivial decomposition"),
    PaperPd(
        "c3", "b11", ("b14", "b15", "b13", "b11"), True,
        "unsafe: after b14 is pulled, b15 falls to the right",
    ),
    PaperPd(
        "c3", "b11", ("b15", "b14", "b13", "b11"), None,
        "the other order PD may return; no outcome reported",
    ),
)  # fmt: skip
PD_TARGETS = frozenset((c.config, c.target) for c in PD_CASES)


def paper_pd(config: str, target: str, sequence: tuple[str, ...]) -> PaperPd | None:
    return next(
        (c for c in PD_CASES if (c.config, c.target, c.sequence) == (config, target, sequence)),
        None,
    )


class TrialLike(Protocol):
    @property
    def predicted(self) -> tuple[str, ...]: ...

    @property
    def observed(self) -> tuple[str, ...]: ...

    @property
    def displacement_cm(self) -> Mapping[str, float]: ...  # every other block's, cm


@dataclass(frozen=True)
class Comparison:
    verdict: PaperVerdict
    ours: str
    match: bool
    reason: str  # why not, in one line ("" when it matches)


def compare(
    verdict: PaperVerdict, trial: TrialLike, moved_cm: float, source: str = ""
) -> Comparison:
    """Check every part of the paper's verdict against one trial."""
    predicted, observed = set(trial.predicted), set(trial.observed)
    reasons = []
    if verdict.qs_safe != (not predicted):
        reasons.append(
            f"our QS{source} predicts {_list(predicted)} falls"
            if predicted
            else f"our QS{source} predicts nothing falls"
        )
    if verdict.sim_safe and observed:
        reasons.append(f"in MuJoCo {_moved(observed, trial)} (threshold {moved_cm:g} cm)")
    elif not verdict.sim_safe and not observed:
        reasons.append(f"nothing moved more than {moved_cm:g} cm in MuJoCo ({_largest(trial)})")
    elif not verdict.sim_safe:
        named = verdict.sim_falls
        if not named <= observed or (verdict.sim_falls_exact and observed != named):
            reasons.append(f"MuJoCo drops {_list(observed)}, the paper {_list(named)}")
    if not reasons and not verdict.sim_safe:
        if verdict.relation == "over" and not observed < predicted:
            reasons.append(
                f"MuJoCo drops the whole group QS predicts ({_list(observed)}), not less"
                if observed == predicted
                else f"MuJoCo drops {_list(observed - predicted)} beyond QS's prediction"
            )
        if verdict.relation == "miss" and observed <= predicted:
            reasons.append(f"MuJoCo drops no block QS did not predict ({_list(observed)})")
    ours = f"QS: {_list(predicted) or 'safe'}; sim: {_list(observed) or 'safe'}"
    return Comparison(verdict, ours, not reasons, "; ".join(reasons))


def compare_all(
    trials: Mapping[str, Mapping[str, TrialLike]], moved_cm: float, source: str = ""
) -> list[Comparison]:
    """The comparison for every paper verdict whose configuration was run."""
    return [
        compare(v, trials[v.config][v.block], moved_cm, source)
        for v in VERDICTS
        if v.config in trials and v.block in trials[v.config]
    ]


def _list(blocks: set[str] | frozenset[str]) -> str:
    return ", ".join(sorted(blocks, key=_block_key))


def _block_key(name: str) -> tuple[int, str]:
    digits = "".join(ch for ch in name if ch.isdigit())
    return (int(digits) if digits else 0, name)


def _moved(observed: set[str], trial: TrialLike) -> str:
    parts = [
        f"{b} moved {trial.displacement_cm.get(b, 0.0):.1f} cm"
        for b in sorted(observed, key=_block_key)
    ]
    return ", ".join(parts)


def _largest(trial: TrialLike) -> str:
    if not trial.displacement_cm:
        return "no other block"
    block, cm = max(trial.displacement_cm.items(), key=lambda kv: kv[1])
    return f"largest: {block}, {cm:.2f} cm" if cm >= 0.01 else "none moved even 0.1 mm"
