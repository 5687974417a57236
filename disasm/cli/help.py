"""`--help` as a well-kept command line writes it: each option with the metavar that names what it
wants (SCENE, BLOCK, N, FILE) and none on a flag, no Python types, and prose that wraps.

Typer shows every parameter's type (`<list[str]>`, `<bool>` on a flag); here both columns are
built from the parameter's own declaration (its names, metavar, help and default), so the help
reads the same whatever Typer version draws it (0.16 put a backslash before its brackets).
"""

from __future__ import annotations

from typing import Any

from typer.core import TyperCommand


class Command(TyperCommand):
    """A command whose usage line and `--help` name what each parameter wants."""

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if param.param_type_name == "argument":
                pieces.append(_usage(param))
        return pieces

    def format_options(self, ctx: Any, formatter: Any) -> None:
        args, opts = [], []
        for param in self.get_params(ctx):
            if getattr(param, "hidden", False):
                continue
            if param.param_type_name == "argument":
                args.append((_usage(param), _help(param)))
            else:
                opts.append((_names(param), _help(param)))
        for title, rows in (("Arguments", args), ("Options", opts)):
            if rows:
                with formatter.section(title):
                    formatter.write_dl(rows)


# what each parameter wants, by its name in the commands (one vocabulary for all of them)
METAVARS = {
    "scene": "SCENE", "scenes": "SCENE", "path": "FILE.mcap", "target": "BLOCK", "block": "BLOCK",
    "sequence": "B1,B2,...", "analyzer": "NAME", "planner": "NAME", "mode": "MODE",
    "out": "FOLDER", "png": "FILE.png", "seed": "N", "workers": "N", "max_calls": "N",
    "max_pulls": "N", "max_attempts": "N", "pd_budget": "N", "piles": "N", "n": "N",
    "max_seconds": "SECONDS", "moved_cm": "CM", "moved_deg": "DEGREES", "style": "STYLE",
    "resolution": "WxH", "blocks": "N..M", "density": "KG/M3", "cluster": "ADDRESS",
    "px_per_m": "PX", "pull_friction": "MU", "origin": "X,Z", "nudge": "B:DX[@K]",
    "noise": "SIGMA", "blur": "PIXELS", "depth": "METRES", "camera_file": "CAMERA.yaml",
    "masses": "scene|density[:KG]|jitter:PCT[:SEED]", "mass_range": "LO,HI", "source": "FOLDER",
}  # fmt: skip


def metavar_of(param: Any) -> str:
    """What a parameter wants, in capitals: its declared metavar, or the one of its name."""
    return param.metavar or METAVARS.get(param.name) or param.name.upper()


def _usage(param: Any) -> str:
    name = metavar_of(param) + ("..." if param.nargs != 1 else "")
    return name if param.required else f"[{name}]"


def _help(param: Any) -> str:
    """The help text, then what Typer would add in brackets: a default, or "required"."""
    text = " ".join((getattr(param, "help", None) or "").split())
    extra = []
    if param.param_type_name == "argument":
        extra += ["required"] if param.required else []
    elif param.show_default and param.default is not None and not callable(param.default):
        if not getattr(param, "is_flag", False):
            extra.append(f"default: {param.default}")
        elif param.secondary_opts:  # --log / --no-log: the one in force
            chosen = param.opts if param.default else param.secondary_opts
            extra.append(f"default: {chosen[0].lstrip('-')}")
    return f"{text}  [{'; '.join(extra)}]" if extra else text


def _names(param: Any) -> str:
    names = ", ".join(sorted(param.opts, key=len))
    if getattr(param, "is_flag", False):
        return names + "".join(f" / {o}" for o in param.secondary_opts)
    return f"{names} {metavar_of(param)}"
