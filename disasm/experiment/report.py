"""An evaluation as files: classification matrices (PNG and markdown), report.md, summary.json
and the manifest. The matrices follow the paper's Fig. 3: a row per pulled block, a column per
block, green where a fall was predicted and seen, red where seen but not predicted, blue where
predicted but not seen.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..atomic import write_text
from ..figures.matrix import draw_comparison, draw_matrix
from ..provenance import manifest, version_text
from .paper import VERDICTS, paper_pd
from .results import Config, Evaluation, PdRun, Trial, cell, outcome

MAX_MATRICES = 12  # beyond this many configurations the report lists trials instead

MD_SYMBOL = {"hit": "+", "miss": "−", "over": "o", "pulled": "■", "": " "}


def matrix_markdown(config: Config) -> str:
    names = config.scene.names
    lines = [
        "| pulled | " + " | ".join(names) + " | outcome |",
        "|---|" + "---|" * len(names) + "---|",
    ]
    for t in config.trials:
        cells = [MD_SYMBOL[cell(t, n)] for n in names]
        lines.append(f"| **{t.block}** | " + " | ".join(cells) + f" | {outcome(t)} |")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- report.md


def title_of(ev: Evaluation, config: Config) -> str:
    c = config.counts
    return (
        f"{config.scene.name}: {ev.analyzer} ({ev.prediction}) vs MuJoCo ({ev.mode}): "
        f"{c.correct_safe} correct safe, {c.dangerous} dangerous, {c.over_cautious} over-cautious"
    )


def report_markdown(ev: Evaluation, wall_s: float, runs: int) -> str:
    source = "the perceived bitmap" if ev.prediction == "perceived" else "the exact geometry"
    out = [
        f"# disasm evaluate: {ev.suite}",
        "",
        f"Mode **{ev.mode}**, analyzer **{ev.analyzer}** on {source}, seed {ev.seed}; a block "
        f"*moved* if displaced more than {ev.moved_cm:g} cm (or turned more than the "
        f"threshold in `manifest.json`). {runs} simulated runs in {wall_s:.0f} s with "
        f"{version_text()}.",
        "",
        "## Headline",
        "",
        "| config | trials | safe predicted | safe in simulation | correct safe | dangerous | "
        "over-cautious | exact fall set | perceived relations exact |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, config in ev.configs.items():
        c = config.counts
        errors = f" ({c.errors} failed to run)" if c.errors else ""
        out.append(
            f"| {name} | {c.trials}{errors} | {c.safe_predicted} | {c.safe_observed} | "
            f"{c.correct_safe} | {c.dangerous} | {c.over_cautious} | {c.exact} | "
            f"{'yes' if config.relations_match else 'NO'} |"
        )
    out += [
        "",
        "*dangerous*: predicted safe, yet something fell. *over-cautious*: predicted a fall, "
        "nothing fell. *exact*: the predicted fall set is the one seen (safe included).",
        "",
        "How to read a matrix: each row is one trial, the pulled block dark. A green cell with + "
        "is a block QS said would fall and that fell; red with − fell without QS predicting it "
        "(the dangerous kind); blue was predicted to fall and stayed. A row with no colour but "
        "the pulled block is a safe pull that was predicted safe.",
    ]
    out += _comparison_section(ev)
    if len(ev.configs) <= MAX_MATRICES:
        for name, config in ev.configs.items():
            out += _config_section(name, config)
    else:
        out += _dangerous_section(ev)
    out += _paper_section(ev)
    out += _mistakes_section(ev)
    out += _pd_section(ev.pd_of(ev.analyzer))
    return "\n".join(out) + "\n"


def _mistakes_section(ev: Evaluation) -> list[str]:
    """The paper's documented QS mistakes, and what each analyzer says there instead."""
    trials = {(t.config, t.block): t for c in ev.configs.values() for t in c.trials}
    cases = [v for v in VERDICTS if v.relation != "agree" and (v.config, v.block) in trials]
    if len(ev.analyzers) < 2 or not cases:
        return []
    out = [
        "",
        "## The paper's QS mistakes, analyzer by analyzer",
        "",
        "Where the paper reports QS wrong (a missed fall or more predicted than fell), each "
        "analyzer's prediction against this simulation: **exact**, *safe* but something fell "
        "(dangerous), or the blocks predicted.",
        "",
        "| case | the paper | simulation (ours) | " + " | ".join(ev.analyzers) + " |",
        "|---|---|---|" + "---|" * len(ev.analyzers),
    ]
    for v in cases:
        t = trials[(v.config, v.block)]
        seen = ", ".join(t.observed) or "nothing"
        calls = [_call(t.predicted_by[a], t.observed) for a in ev.analyzers]
        out.append(f"| {v.config}/{v.block} | {v.says} | {seen} | " + " | ".join(calls) + " |")
    out += _pd_cases_rows(ev)
    return out


def _call(predicted: tuple[str, ...], observed: tuple[str, ...]) -> str:
    if set(predicted) == set(observed):
        return "**exact**" if observed else "safe, **exact**"
    if not predicted:
        return "*safe* (dangerous)"
    return ", ".join(predicted)


def _pd_cases_rows(ev: Evaluation) -> list[str]:
    """PD's first sequence for the paper's Table 1 targets, per analyzer, as executed."""
    out = []
    for config, target in sorted({(r.config, r.target) for r in ev.pd if r.paper_case}):
        cells = []
        for a in ev.analyzers:
            runs = [r for r in ev.pd_of(a) if (r.config, r.target) == (config, target)]
            first = runs[0] if runs else None
            if first is None or first.sequence is None:
                cells.append("no sequence" if first else "safe at once")
                continue
            verdict = "collapses" if first.collapsed else "clean"
            cells.append(f"{' → '.join(first.sequence)}: {verdict}")
        out.append(f"| PD {config}/{target} | Table 1 | (first sequence executed) | "
                   + " | ".join(cells) + " |")  # fmt: skip
    return out


def _comparison_section(ev: Evaluation) -> list[str]:
    if len(ev.analyzers) < 2:
        return []
    out = [
        "",
        "## Analyzers compared",
        "",
        "The same simulated trials, every analyzer's prediction against them (all "
        "configurations together). Time per call: one call per block of each intact pile.",
        "",
        "![analyzers compared](analyzers.png)",
        "",
        "*fewer than seen*: a collapse predicted, but not every block that fell; *cascades*: of "
        "those, the trials where every block missed is one the exact statics (lp-nominal's "
        "collapse mechanism) keeps standing: knocked down by the falling ones, which no statics "
        "can know.",
        "",
        "| analyzer | trials | exact | dangerous | over-cautious | fewer than seen | cascades | "
        "µs per call | PD: planned and run | clean | no sequence | over budget |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, c in ev.comparison().items():
        pd = c["pd"]
        out.append(
            f"| {name} | {c['trials']} | {c['exact']} ({_pct(c['exact'], c['trials'])}) | "
            f"{c['dangerous']} ({_pct(c['dangerous'], c['trials'])}) | "
            f"{c['over_cautious']} ({_pct(c['over_cautious'], c['trials'])}) | "
            f"{c['fewer_than_seen']} | {c['cascades']} | {c['us_per_call']:.0f} | "
            f"{pd['executed']} | {pd['clean']} | {pd['no_sequence']} | "
            f"{pd['over_budget']} |"
        )
    for name, c in ev.comparison().items():
        if c["pd_collapses"]:
            out += ["", f"PD sequences of **{name}** that collapsed:", ""]
            out += [f"- {x['config']}/{x['target']}: {' → '.join(x['sequence'])}, at step "
                    f"{x['step']} ({x['sequence'][x['step'] - 1]}): {', '.join(x['moved'])} "
                    f"moved ([run]({x['run']}/run.mcap))" for x in c["pd_collapses"]]  # fmt: skip
    return out


def _pct(k: int, n: int) -> str:
    return f"{100 * k / n:.1f} %" if n else "-"


def _dangerous_section(ev: Evaluation) -> list[str]:
    """Too many configurations for a matrix each: list the dangerous trials instead."""
    trials = [t for c in ev.configs.values() for t in c.trials if outcome(t) == "dangerous"]
    out = ["", f"## Dangerous trials ({ev.analyzer})", ""]
    out += [f"- **{t.config}/{t.block}**: seen {_seen(t)} ([run]({t.run_dir}/run.mcap))"
            for t in trials] or ["None."]  # fmt: skip
    return out


def _config_section(name: str, config: Config) -> list[str]:
    out = ["", f"## {name}", "", f"![{name} classification matrix](matrix_{name}.png)", ""]
    out += ["<details><summary>as a table</summary>", "", matrix_markdown(config), "", "</details>"]
    differing = [t for t in config.trials if outcome(t) not in ("safe", "exact")]
    if differing:
        out += ["", "Where prediction and simulation differ:", ""]
        for t in differing:
            if t.error:
                out.append(f"- **{t.block}**: the run failed: {t.error}")
                continue
            out.append(
                f"- **{t.block}** ({outcome(t)}): predicted {', '.join(t.predicted) or 'nothing'}; "
                f"seen {_seen(t)} ([run]({t.run_dir}/run.mcap))"
            )
    return out


def _seen(t: Trial) -> str:
    if not t.observed:
        return "nothing"
    return ", ".join(f"{b} ({t.displacement_cm.get(b, 0):.1f} cm)" for b in t.observed)


def _paper_section(ev: Evaluation) -> list[str]:
    rows = ev.paper
    if not rows:
        return []
    matched = sum(r.match for r in rows)
    out = [
        "",
        "## Beside the paper",
        "",
        f"Every single-pull verdict the paper states (`FACTS.md`), against ours: {matched} of "
        f"{len(rows)} match. A mismatch says why, from the trial itself.",
        "",
        "| config | block | the paper | ours | match | why not |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        v = r.verdict
        mark = "yes" if r.match else "**no**"
        out.append(f"| {v.config} | {v.block} | {v.says} | {r.ours} | {mark} | {r.reason} |")
    out += [
        "",
        'The paper\'s printed counts ("6/9/6, 6/9/6, and 0/1/2") are garbled in the text and '
        "contradict its own lists, so they are not compared. Its lists name 6 (C1), 9 (C2) and "
        "6 (C3) blocks as safe in both QS and simulation; the headline's *correct safe* column "
        "is the same measure.",
    ]
    return out


def _pd_section(runs: tuple[PdRun, ...]) -> list[str]:
    if not runs:
        return []
    out = ["", "## PD verification", ""]
    cases = [r for r in runs if r.paper_case]
    if cases:
        out += ["The paper's cases (Table 1):", ""]
        out += [f"- {_pd_line(r)}" for r in cases]
        out.append("")
    out += [
        "Every block that cannot be pulled at once, its PD sequence executed (a run stops at "
        "the first step that moves something):",
        "",
        "| config | target | sequence | outcome |",
        "|---|---|---|---|",
    ]
    for r in runs:
        seq = " → ".join(r.sequence) if r.sequence else "none (PD: no safe sequence)"
        out.append(f"| {r.config} | {r.target} | {seq} | {_pd_outcome(r)} |")
    return out


def _pd_outcome(r: PdRun) -> str:
    if r.sequence is None and r.exhausted:
        return "not run: PD ran out of its call budget (--pd-budget) before an answer"
    if r.sequence is None:
        return "not run"
    if r.error:
        return f"failed to run: {r.error}"
    if not r.collapsed:
        return f"clean: {len(r.moved_at_step)} pulls, nothing moved"
    step = next(i for i, m in enumerate(r.moved_at_step) if m)
    moved = ", ".join(r.moved_at_step[step])
    return f"collapse at step {step + 1} ({r.sequence[step]}): {moved} moved"


def _pd_line(r: PdRun) -> str:
    seq = " → ".join(r.sequence) if r.sequence else "no sequence"
    paper = paper_pd(r.config, r.target, r.sequence) if r.sequence else None
    if paper is None:
        return (
            f"**{r.config}/{r.target}**: {seq}: {_pd_outcome(r)}; the paper lists other sequences"
        )
    if paper.collapses is None or r.collapsed is None or r.error:
        verdict = ""
    else:
        verdict = " — **agrees**" if paper.collapses == r.collapsed else " — **differs**"
    return f"**{r.config}/{r.target}**: {seq}: {_pd_outcome(r)}. The paper: {paper.says}{verdict}"


# ----------------------------------------------------------------------------- files


def write_report(
    ev: Evaluation, folder: Path, wall_s: float, runs: int, command: str, workers: int,
    params: dict[str, Any], measured: bool = True, extra: dict[str, Any] | None = None,
) -> list[Path]:  # fmt: skip
    """Write the figures, report.md, summary.json and manifest.json; summary.json last, so its
    presence means the evaluation finished. Not `measured`: summary.json holds no time (the
    manifest has them), so that reruns give the same file."""
    written = []
    for name, config in ev.configs.items() if len(ev.configs) <= MAX_MATRICES else ():
        path = folder / f"matrix_{name}.png"
        draw_matrix(config, title_of(ev, config), path)
        written.append(path)
    if len(ev.analyzers) > 1:
        draw_comparison(ev, folder / "analyzers.png")
        written.append(folder / "analyzers.png")
    write_text(folder / "report.md", report_markdown(ev, wall_s, runs))
    about = manifest(command, workers=workers, runs=runs, wall_seconds=round(wall_s, 1),
                     params=params, masses=ev.told,
                     **(extra or {}))  # fmt: skip
    if not measured:
        about["us_per_call"] = {k: round(v, 1) for k, v in ev.us_per_call.items()}
    write_text(folder / "manifest.json", json.dumps(about, indent=2) + "\n")
    write_text(folder / "summary.json", json.dumps(ev.summary(measured), indent=2) + "\n")
    return [*written, folder / "report.md", folder / "manifest.json", folder / "summary.json"]
