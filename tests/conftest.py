"""Helpers shared by the tests: scenes from text or rows, and a strategy for random piles."""

from __future__ import annotations

import os
import re
from importlib import metadata
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before any test module imports mujoco

import pytest
from hypothesis import strategies as st

from disasm.model.relations import Pile, relations_of
from disasm.model.scene import Block, Scene
from disasm.model.scene_file import load_scene, parse_scene

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
# the libraries whose versions change numbers the README and docs publish
NUMBER_MAKERS = ("mujoco", "numpy", "opencv-python-headless", "scipy")


def _lock_mismatch() -> list[str]:
    """How the installed versions differ from requirements.lock's (for this Python)."""
    from packaging.markers import Marker

    locked: dict[str, str] = {}
    pin = re.compile(r"^([A-Za-z0-9_.-]+)==([^\s;\\]+)\s*(?:;\s*([^\\]+?))?\s*\\?$")
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        m = pin.match(line)
        if m and m[1] in NUMBER_MAKERS and (m[3] is None or Marker(m[3]).evaluate()):
            locked[m[1]] = m[2]
    out = []
    for name in NUMBER_MAKERS:
        installed = metadata.version(name)
        if locked.get(name) != installed:
            out.append(f"{name} {installed} (the lock has {locked.get(name)})")
    return out


# the tier of a folder's tests; elsewhere a test that needs MuJoCo or GL is marked one by one
FOLDER_TIER = {"sim": "sim", "experiment": "sim", "perception": "render", "unload": "render"}
TIERS = ("sim", "render", "slow")


def pytest_collection_modifyitems(items):
    """Every test gets its tier: `sim` or `render` from its folder or its own marker, `core` when
    it has neither (and is not `slow`). `make test-core` runs the core tier with MuJoCo made
    unimportable (DISASM_CORE_ONLY=1), so a core test that touches it fails instead of slowing
    the tier down."""
    for item in items:
        tier = FOLDER_TIER.get(Path(str(item.fspath)).parent.name)
        if tier and item.get_closest_marker(tier) is None:
            item.add_marker(tier)
        if not any(item.get_closest_marker(t) for t in TIERS):
            item.add_marker("core")


CORE_ONLY = os.environ.get("DISASM_CORE_ONLY") == "1"


def examples(n: int) -> int:
    """A property test's example count: `n` in `make test`, a tenth (at least 5) in the core
    tier, which must stay quick; the full count still runs in CI."""
    return max(5, n // 10) if CORE_ONLY else n


class _NoMuJoCo:
    """A meta-path finder that refuses MuJoCo (the core tier's promise, checked)."""

    def find_spec(self, name, path=None, target=None):
        if name == "mujoco" or name.startswith("mujoco."):
            raise ImportError("the core tier does not load MuJoCo: mark this test `sim`")
        return None


if CORE_ONLY:
    import sys

    sys.meta_path.insert(0, _NoMuJoCo())


def pytest_runtest_setup(item):
    """Tests marked `locked` compare with numbers published in the README and docs, which hold
    for requirements.lock's versions: elsewhere (make test-matrix) they skip, and say why. CI sets
    DISASM_REQUIRE_LOCK=1, which makes a mismatch a failure instead of a skip."""
    if item.get_closest_marker("locked") is None:
        return
    mismatch = _lock_mismatch()
    if mismatch:
        why = "published numbers hold for the locked versions; installed: " + ", ".join(mismatch)
        if os.environ.get("DISASM_REQUIRE_LOCK") == "1":
            pytest.fail(why)
        pytest.skip(why)


def scene_of(rows, name="t", px_per_m=1000.0, tolerance_px=3) -> Scene:
    """A validated scene from rows (name, x, z, w, h, mass), through the YAML parser."""
    lines = [f"name: {name}", f"px_per_m: {px_per_m}", f"tolerance_px: {tolerance_px}", "blocks:"]
    for n, x, z, w, h, m in rows:
        lines.append(f"  - {{name: {n}, x: {x}, z: {z}, w: {w}, h: {h}, mass: {m}}}")
    return parse_scene("\n".join(lines) + "\n", f"{name}.yaml")


def pile_of(scene: Scene) -> Pile:
    return Pile.of(relations_of(scene))


# Hand-worked piles shared by the analyzer tests.
TOWER = scene_of(
    [("b1", 0, 0, 0.4, 0.2, 2), ("b2", 0, 0.2, 0.4, 0.2, 2), ("b3", 0, 0.4, 0.4, 0.2, 2)]
)

# Two posts l, r, a plank p across them, a box t in the plank's middle.
BRIDGE = scene_of(
    [
        ("l", 0.0, 0.0, 0.2, 0.4, 3),
        ("r", 0.8, 0.0, 0.2, 0.4, 3),
        ("p", 0.0, 0.4, 1.0, 0.1, 2),
        ("t", 0.4, 0.5, 0.2, 0.2, 2),
    ]
)

# A beam c overhangs its base a to the right (own centre 0.6 > a's edge 0.4); the heavy box w
# on its left end holds it down; a light box x sits on its far end.
COUNTERWEIGHT = scene_of(
    [
        ("a", 0.0, 0.0, 0.4, 0.2, 3),
        ("c", 0.2, 0.2, 0.8, 0.1, 1),
        ("w", 0.2, 0.3, 0.2, 0.2, 8),
        ("x", 0.8, 0.3, 0.2, 0.1, 1),
    ]
)


@pytest.fixture(scope="session")
def bundled():
    """The bundled configurations C1-C3, loaded once."""
    return {name: load_scene(SCENES / f"{name}.yaml") for name in ("c1", "c2", "c3")}


# issue 14's piles: where the maximal stable subset and the collapse mechanism part
# a post, a plank centred on it, a box on each end (issue 14's seesaw)
SEESAW = scene_of(
    [
        ("post", -0.1, 0.0, 0.2, 0.3, 5),
        ("plank", -0.5, 0.3, 1.0, 0.05, 2),
        ("left", -0.5, 0.35, 0.2, 0.2, 2.5),
        ("right", 0.3, 0.35, 0.2, 0.2, 2.5),
    ]
)
# a beam held down on its base by a heavy weight, a light load at its free end
CANTILEVER = scene_of(
    [
        ("base", 0.0, 0.0, 0.4, 0.3, 5),
        ("beam", 0.1, 0.3, 1.0, 0.05, 2),
        ("weight", 0.1, 0.35, 0.2, 0.2, 10),
        ("load", 0.85, 0.35, 0.2, 0.2, 1),
    ]
)
# a deck on two posts, a heavy load over the east post
BRIDGE_LOADED = scene_of(
    [
        ("west", 0.0, 0.0, 0.2, 0.4, 3),
        ("east", 0.8, 0.0, 0.2, 0.4, 3),
        ("deck", 0.0, 0.4, 1.0, 0.05, 2),
        ("load", 0.8, 0.45, 0.2, 0.2, 10),
    ]
)


@st.composite
def dropped_piles(draw, min_blocks=2, max_blocks=6):
    """A random valid pile: blocks dropped one by one onto whatever lies below (on a 5 cm grid)."""
    n = draw(st.integers(min_blocks, max_blocks))
    blocks: list[Block] = []
    for i in range(n):
        x = draw(st.integers(0, 16)) * 0.05
        w = draw(st.integers(2, 10)) * 0.05
        h = draw(st.integers(2, 6)) * 0.05
        mass = draw(st.integers(1, 8)) * 0.5
        under = [b for b in blocks if min(b.right, x + w) - max(b.x, x) > 1e-9]
        z = max((b.top for b in under), default=0.0)
        blocks.append(
            Block(f"b{i + 1}", round(x, 4), round(z, 4), round(w, 4), round(h, 4), mass, "#c8a064")
        )
    return Scene(name="random", blocks=tuple(blocks))


def run_entry(args: list[str]) -> tuple[int, str]:
    """The console entry point itself (`disasm ARGS`), where a usage error is formatted as one
    line: its exit code and its stderr (stdout is dropped)."""
    import contextlib
    import io
    import sys

    from disasm.cli import main

    err = io.StringIO()
    old, sys.argv = sys.argv, ["disasm", *map(str, args)]
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        sys.argv = old
    return code, err.getvalue()


_MEASURED = (
    "import atexit, sys\n"
    "def _peak():\n"
    "    for line in open('/proc/self/status'):\n"
    "        if line.startswith('VmHWM:'):\n"
    "            sys.__stderr__.write('\\nPEAK ' + line.split()[1] + '\\n')\n"
    "atexit.register(_peak)\n"
    "from disasm.cli.app import main\n"
    "sys.argv = ['disasm', *sys.argv[1:]]\n"
    "main()\n"
)


def run_measured(args: list[str], timeout: float = 120.0) -> tuple[int, str, int, float]:
    """`disasm ARGS` in a process of its own: its exit code, its stderr, its peak memory (KiB)
    and its seconds. The peak is VmHWM, which starts afresh at exec; ru_maxrss keeps the
    forking parent's (a pytest worker with MuJoCo loaded: 600 MB before the command runs)."""
    import subprocess
    import sys
    import time

    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _MEASURED, *map(str, args)],
                         capture_output=True, text=True, timeout=timeout)  # fmt: skip
    seconds = time.perf_counter() - start
    lines = out.stderr.splitlines()
    peaks = [int(line.split()[1]) for line in lines if line.startswith("PEAK ")]
    err = "\n".join(line for line in lines if not line.startswith("PEAK ")).strip()
    return out.returncode, err + "\n" if err else "", peaks[-1] if peaks else 0, seconds


def mounted_tmpfs(folder: Path, options: str):
    """A tmpfs mounted on `folder` with `options` (needs root, as here and in CI), for a fixture
    to yield; the test is skipped where mounting is not allowed."""
    import subprocess

    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)],
                             capture_output=True, text=True)  # fmt: skip
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs ({options}) here: {mounted.stderr.strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=True)


# The scene format's pile in depth (docs/scene-format.md, issue 25): b3 rests on b2 alone,
# although from the front it sits over b1 as well
TRUCK_ROW = """\
name: truck_row
depth: 0.5
blocks:
  - {name: b1, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 4}
  - {name: b2, x: 0.0, y: 0.3, z: 0.0, w: 0.4, d: 0.4, h: 0.5, mass: 6}
  - {name: b3, x: 0.0, y: 0.1, z: 0.5, w: 0.4, d: 0.6, h: 0.3, mass: 3}   # on b2 only
"""


# The hand-made piles in depth of issue 25, each checked against MuJoCo (and, once the
# analyzers reason in depth, against lp): what the front view cannot show.
OUT_FRONT = """\
name: out_front
description: a carton over the front edge of its support, held by a heavy one on its back end
depth: 0.5
blocks:
  - {name: low, x: 0.0, y: 0.2, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 5}
  - {name: top, x: 0.0, y: 0.0, z: 0.3, w: 0.4, d: 0.3, h: 0.1, mass: 2}   # centre 5 cm out
  - {name: cw, x: 0.0, y: 0.2, z: 0.4, w: 0.4, d: 0.1, h: 0.2, mass: 6}
"""
BACK_ROW = """\
name: back_row
description: a carton across both rows, held by the taller back row only
depth: 0.6
blocks:
  - {name: f, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 4}
  - {name: k, x: 0.0, y: 0.3, z: 0.0, w: 0.4, d: 0.3, h: 0.4, mass: 4}
  - {name: t, x: 0.0, y: 0.1, z: 0.4, w: 0.4, d: 0.5, h: 0.2, mass: 2}   # 10 cm above f
"""
ACROSS = """\
name: across
description: a carton across two rows of one height, its centre over the front one
depth: 0.6
blocks:
  - {name: f, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.3, h: 0.4, mass: 4}
  - {name: k, x: 0.0, y: 0.3, z: 0.0, w: 0.4, d: 0.3, h: 0.4, mass: 4}
  - {name: t, x: 0.0, y: 0.0, z: 0.4, w: 0.4, d: 0.45, h: 0.2, mass: 2}
"""
SEESAW_Y = """\
name: seesaw_y
description: a long carton balanced along y on a narrow one, a weight at each end
depth: 0.9
blocks:
  - {name: base, x: 0.0, y: 0.3, z: 0.0, w: 0.4, d: 0.2, h: 0.3, mass: 5}
  - {name: plank, x: 0.0, y: 0.0, z: 0.3, w: 0.4, d: 0.9, h: 0.05, mass: 2}
  - {name: fw, x: 0.0, y: 0.0, z: 0.35, w: 0.4, d: 0.1, h: 0.15, mass: 2}
  - {name: bw, x: 0.0, y: 0.8, z: 0.35, w: 0.4, d: 0.1, h: 0.15, mass: 2}
"""

# What MuJoCo drops when one block of a hand-made pile in depth vanishes (tests/sim/test_depth.py
# checks it in MuJoCo, tests/reasoning/test_lp_depth.py holds lp to it)
DEPTH_PULLS = [
    (TRUCK_ROW, "b1", []),
    (TRUCK_ROW, "b2", ["b3"]),
    (OUT_FRONT, "cw", ["top"]),  # the front view sees top squarely on low
    (BACK_ROW, "f", []),
    (BACK_ROW, "k", ["t"]),
    (ACROSS, "k", []),
    (ACROSS, "f", ["t"]),
    (SEESAW_Y, "bw", ["plank", "fw"]),  # it tips towards the camera
    (SEESAW_Y, "fw", ["plank", "bw"]),  # and away from it
]
