"""Relations from the geometry (issue 25): on a 2D pile they are the bitmap's exactly, field by
field, on the bundled configurations, on hundreds of generated piles and on piles that are on
no grid at all (scaled, at odd resolutions and tolerances)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from disasm.experiment.families import family_piles
from disasm.experiment.generate import Draw, draw_scene
from disasm.model.bitmap import rasterize
from disasm.model.geometry import relations_of_geometry
from disasm.model.relations import Relations, relations_from_bitmap
from disasm.model.scene import Block, Scene, scene_problems
from disasm.model.scene_file import load_scene

from ..conftest import examples

FIELDS = ("names", "mass", "centre", "extent", "lies_on", "border", "tolerance_px", "height",
          "centre_z", "beside", "friction", "px_per_m")  # fmt: skip


def from_bitmap(scene: Scene) -> Relations:
    masses = {b.name: b.mass for b in scene.blocks}
    return relations_from_bitmap(rasterize(scene), masses, scene.tolerance_px, scene.friction)


def differences(scene: Scene) -> list[str]:
    """Every field (and key) where the geometry's relations differ from the bitmap's."""
    a, b = from_bitmap(scene), relations_of_geometry(scene)
    out = []
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, dict):
            if list(x) != list(y):  # the analyzers iterate them: the order must agree too
                out.append(f"{scene.name} {name}: keys {list(x)} != {list(y)}")
            out += [f"{scene.name} {name}[{k}]: bitmap {x.get(k)} != geometry {y.get(k)}"
                    for k in sorted(set(x) | set(y), key=str) if x.get(k) != y.get(k)]  # fmt: skip
        elif x != y:
            out.append(f"{scene.name} {name}: bitmap {x} != geometry {y}")
    return out


def off_grid(scene: Scene, rng: np.random.Generator) -> Scene:
    """The pile scaled by an odd factor (every edge off the millimetre grid, contacts kept),
    at an odd resolution and tolerance."""
    f = float(rng.uniform(0.7, 1.4))
    blocks = tuple(dataclasses.replace(b, x=b.x * f, z=b.z * f, w=b.w * f, h=b.h * f)
                   for b in scene.blocks)  # fmt: skip
    ppm = float(rng.choice([333.3, 517.0, 777.7, 1000.0, 1234.5]))
    c = int(rng.integers(2, 6))
    return dataclasses.replace(scene, name=f"{scene.name}x{f:.3f}", blocks=blocks, px_per_m=ppm,
                               tolerance_px=c)  # fmt: skip


@pytest.mark.parametrize("name", ["c1", "c2", "c3"])
def test_the_configurations_relations_from_the_geometry_are_the_bitmap_s(name):
    assert differences(load_scene(name)) == []


def test_on_500_generated_piles_the_geometry_gives_the_bitmap_s_relations():
    piles = [draw_scene(7, k, Draw((3, 20))) for k in range(examples(500))]
    found = [d for pile in piles for d in differences(pile)]
    assert found == [], "\n".join(found[:20])


def test_off_the_grid_and_beyond_the_generator_the_geometry_gives_the_bitmap_s_relations():
    rng = np.random.default_rng(25)
    n = examples(150)
    piles = [off_grid(draw_scene(8, k, Draw((3, 20))), rng) for k in range(n)]
    piles += [off_grid(p, rng) for p in family_piles(6)]
    piles = [p for p in piles if not scene_problems(p)]  # tolerance 5 px may make a block thin
    assert len(piles) > 0.8 * n
    found = [d for pile in piles for d in differences(pile)]
    assert found == [], "\n".join(found[:20])


def test_a_gap_of_c_minus_2_pixels_is_lies_on_and_c_minus_1_is_not():
    def pair(gap_px: int) -> Scene:
        low = Block("low", 0.0, 0.0, 0.2, 0.1, 1.0, "#888888")
        up = Block("up", 0.05, 0.1 + gap_px / 1000, 0.1, 0.1, 1.0, "#888888")
        return Scene("gap", (low, up), tolerance_px=4, px_per_m=1000)

    assert relations_of_geometry(pair(2)).lies_on["up"] == ("low",)
    assert relations_of_geometry(pair(3)).lies_on["up"] == ()
    assert differences(pair(2)) == differences(pair(3)) == []
