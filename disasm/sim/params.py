"""Every number the simulation uses, with its unit, in one frozen record.

The values actually used are written into each run's manifest, so a result can be traced back
to the settings that produced it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

from ..errors import InputError, Problem

MIN_IMAGE_PX, MAX_IMAGE_PX = 64, 4096  # the upper bound keeps one frame under 50 MB


@dataclass(frozen=True)
class SimParams:
    # solver: elliptic cones with a high impratio and a tight Newton tolerance keep piles from
    # creeping (MuJoCo's "Preventing slip" advice); implicitfast is the recommended integrator
    timestep_s: float = 0.002
    impratio: float = 10.0
    tolerance: float = 1e-10
    iterations: int = 100
    noslip_iterations: int = 0
    solref_s: float = 0.004  # contact time constant (>= 2 timesteps, so refsafe leaves it alone)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    torsional_friction: float = 0.005  # condim 4 damps spinning in place
    # outcome: a block "moved" if displaced more than moved_m or turned more than moved_deg
    moved_m: float = 0.01
    moved_deg: float = 5.0
    # rest: a pile is at rest when no block moves faster than these for rest_window_s
    rest_speed_mps: float = 1e-3
    rest_spin_radps: float = 1e-2
    rest_window_s: float = 0.1
    presettle_s: float = 0.3  # intact pile settling into its contacts (sub-millimetre)...
    stability_check_s: float = 2.0  # ... and then staying put; both measured from the scene
    settle_max_s: float = 4.0  # after a removal: run until at rest, at most this long
    settle_min_s: float = 0.5  # ... and at least this long (a collapse may start slowly)
    # rendering of the front camera
    image_width_px: int = 1280
    image_height_px: int = 960
    camera_margin_m: float = 0.15  # empty border around the pile in the front view
    # how the world looks to cameras: "default" (each block in its colour on black, the look
    # every published number was measured in) or "cardboard" (issue 24: one brown, textured,
    # with tape and a label, in front of a grey wall, lit by a lamp)
    look: str = "default"

    def manifest(self) -> dict[str, object]:
        return asdict(self)


DEFAULT = SimParams()


LOOKS = ("default", "cardboard")


def with_look(params: SimParams, look: str) -> SimParams:
    if look not in LOOKS:
        raise InputError([Problem("look", "", f"unknown look {look!r}; use one of "
                                  f"{', '.join(LOOKS)}")])  # fmt: skip
    return replace(params, look=look)


def with_camera(params: SimParams, width_px: int, height_px: int) -> SimParams:
    """`params` with the front camera at width x height pixels, within the sizes it supports."""
    if min(width_px, height_px) < MIN_IMAGE_PX or max(width_px, height_px) > MAX_IMAGE_PX:
        raise InputError([Problem(
            "resolution", "",
            f"{width_px}x{height_px} is outside {MIN_IMAGE_PX}-{MAX_IMAGE_PX} pixels per side",
        )])  # fmt: skip
    return replace(params, image_width_px=width_px, image_height_px=height_px)
