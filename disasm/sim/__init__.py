"""The MuJoCo side: scenes compiled to MJCF, the arm, removals and their outcomes.

Only this package (and vision) imports MuJoCo; the reasoning core never does. MUJOCO_GL must be
chosen before MuJoCo is first imported: it defaults to egl, which renders on the CPU through
Mesa on machines without a screen. A backend whose library is missing makes `import mujoco`
itself fail, so that failure is turned into a clear error here.
"""

import os

from ..errors import EnvironmentProblem

os.environ.setdefault("MUJOCO_GL", "egl")

try:
    import mujoco  # noqa: F401
except Exception as exc:  # the GL backends raise AttributeError, ImportError, OSError, ...
    raise EnvironmentProblem(
        f"cannot load MuJoCo with MUJOCO_GL={os.environ['MUJOCO_GL']}: "
        f"{type(exc).__name__}: {exc}. Use MUJOCO_GL=egl (Mesa's EGL renders on the CPU) "
        "or unset it"
    ) from None
