"""What made a result: the versions of disasm, Python and the libraries, and the platform.

Every record disasm writes (a run's and an evaluation's `manifest.json`, `summary.json`, the MCAP
header) carries `versions()`, and `disasm --version` prints it, so a number can always be traced
to what produced it. Versions are read from the installed distributions' metadata, so asking
imports none of MuJoCo, OpenCV or SciPy (the planner's cold start stays light).
"""

from __future__ import annotations

import platform
from functools import cache

from . import __version__

SCHEMA_VERSION = 1  # of every JSON file disasm writes; raised when a field changes meaning

# the name a record uses -> the distribution it is read from
LIBRARIES = {
    "mujoco": "mujoco",
    "numpy": "numpy",
    "opencv": "opencv-python-headless",
    "scipy": "scipy",
    "highspy": "highspy",
    "mcap": "mcap",
}


def _installed(distribution: str) -> str | None:
    from importlib import metadata  # here, not at the top: it costs the CLI's start 30 ms

    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


@cache
def versions() -> dict[str, str | None]:
    """disasm, Python, each library (None where not installed) and the platform."""
    return {
        "disasm": __version__,
        "python": platform.python_version(),
        **{name: _installed(dist) for name, dist in LIBRARIES.items()},
        "platform": f"{platform.system()}-{platform.release()}-{platform.machine()}",
    }


def version_text() -> str:
    """One line a person reads: `disasm 0.1.0 (Python 3.11.7, MuJoCo 4.1.0, ...)`."""
    v = versions()
    labels = {"mujoco": "MuJoCo", "numpy": "NumPy", "opencv": "OpenCV", "scipy": "SciPy",
              "highspy": "highspy", "mcap": "mcap"}  # fmt: skip
    parts = [f"Python {v['python']}"]
    parts += [f"{label} {v[name] or 'not installed'}" for name, label in labels.items()]
    return f"disasm {v['disasm']} ({', '.join(parts)}; {v['platform']})"


def manifest(command: str, **fields: object) -> dict[str, object]:
    """A `manifest.json` (a run's, an evaluation's): what made it, the fields given, and when."""
    import time

    return {"schema_version": SCHEMA_VERSION, "versions": versions(), "command": command,
            **fields, "created": time.strftime("%Y-%m-%dT%H:%M:%S")}  # fmt: skip
