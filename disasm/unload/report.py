"""An episode's folder: episode.json (what `--json` prints), report.md, strip.png."""

from __future__ import annotations

import json
from pathlib import Path

from ..atomic import write_text
from ..outputs import make_folder
from ..perception.blocks import Calibration, SeenBlock
from .episode import Episode

EPISODE_FILES = ("episode.json", "report.md", "strip.png", "episode.mcap")


def write_episode(episode: Episode, folder: Path) -> None:
    """Write the folder; episode.json last, so its presence means the rest is complete."""
    from ..figures.strip import draw_strip

    make_folder(folder)
    draw_strip(panels(episode), title(episode), folder / "strip.png")
    write_text(folder / "report.md", report_md(episode))
    write_text(folder / "episode.json", json.dumps(episode.to_json(), indent=2) + "\n")


def title(e: Episode) -> str:
    goal = f"get {e.target}" if e.target else "unload everything"
    return f"{e.scene}: {goal} with {e.analyzer} ({e.mode}); stop: {e.stop}"


def panels(e: Episode) -> list:  # list[Panel]; figures are imported only when drawing
    from ..figures.strip import Panel

    cal = e.calibration
    assert cal is not None, "an episode that ran has its camera's calibration"
    out = []
    for k, look in enumerate(e.looks):
        step = e.steps[k] if k < len(e.steps) else None
        before = e.steps[k - 1] if k else None
        moved = [look.blocks[n] for n in (before.moved if before else ()) if n in look.blocks]
        pull = _px(look.blocks[step.block], cal) if step and step.block in look.blocks else None
        caption = f"{k + 1}: {step.block}" if step else f"end: {len(look.blocks)} left"
        out.append(Panel(look.rgb, caption, pull, [_px(b, cal) for b in moved]))
    return out


def _px(b: SeenBlock, cal: Calibration) -> tuple[int, int, int, int]:
    s = cal.px_per_m
    return (round((b.x - cal.x_left) * s), round((cal.z_top - b.top) * s),
            round((b.right - cal.x_left) * s) - 1, round((cal.z_top - b.z) * s) - 1)  # fmt: skip


def report_md(e: Episode) -> str:
    lines = [f"# {title(e)}", "",
             f"{len(e.steps)} pulls, {e.sim_s:.1f} s simulated in {e.wall_s:.1f} s "
             f"({e.sim_s / max(e.wall_s, 1e-9):.1f}x real time); "
             f"{'clean: nothing unexpected moved' if e.clean else 'NOT clean'}.", "",
             "![the pile before each pull](strip.png)", "",
             "| # | pulled | predicted to fall | moved | the camera saw | replanned |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for k, s in enumerate(e.steps, 1):
        seen = "; ".join(s.seen) + (f" ({s.nudged})" if s.nudged else "")
        lines.append(f"| {k} | {s.block}{' (risk)' if s.risk else ''} | "
                     f"{', '.join(s.predicted) or '-'} | {', '.join(s.moved) or '-'} | "
                     f"{seen or '-'} | {'yes' if s.replanned else 'no'} |")  # fmt: skip
    lines += ["", f"Stop: **{e.stop}**. Left: {', '.join(e.remaining) or 'nothing'}."]
    if e.blocked_by:
        lines += ["", "No block left could be pulled without something falling:", ""]
        lines += [f"- {b} would drop {', '.join(f)}" for b, f in e.blocked_by.items()]
    return "\n".join(lines) + "\n"
