"""Does the pile stand as given? (issue 33) The NumPy proof is sound against lp's statics, and
a pile that cannot stand is refused before any verdict, by every analyzer."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from typer.testing import CliRunner

from disasm.cli import app
from disasm.experiment.generate import Draw, draw_scene
from disasm.model.geometry import geometric_relations
from disasm.model.scene_file import load_scene
from disasm.reasoning.intact import carried_down, held_up, intact_falls
from disasm.reasoning.mechanism import collapse

from ..conftest import dropped_piles, examples

runner = CliRunner()
PLANK = """name: plank
blocks:
  - {name: post, x: 0.0, z: 0.0, w: 0.2, h: 0.4, mass: 3}
  - {name: plank, x: 0.0, z: 0.4, w: 0.8, h: 0.05, mass: 2}
"""  # the plank's centre 20 cm past the post's edge
DEEP = """name: deep
depth: 0.6
blocks:
  - {name: b1, x: 0.0, y: 0.3, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 5}
  - {name: b2, x: 0.0, y: 0.0, z: 0.3, w: 0.4, d: 0.45, h: 0.3, mass: 5}
"""  # b2's centre 7.5 cm in front of b1's front face


def stands(rel) -> bool:
    """lp's statics, the most permissive reading: the scene's friction on every contact."""
    return not collapse(rel, frozenset(rel.names), rel.friction, rel.friction, 0.0).falls


def test_the_papers_piles_are_proved_standing_in_numpy():
    for name in ("c1", "c2", "c3"):
        rel = geometric_relations(load_scene(name))
        assert held_up(rel) and intact_falls(rel) == frozenset(), name


def test_walls_in_depth_are_proved_carton_by_carton_and_never_wrongly():
    """Drawn walls before the at-rest check: every one lp's statics keeps standing is proved by
    handing each carton's load down (linear in the wall's size), and none it drops; so are the
    bench's bonded walls, 240 and 1000 cartons, whose end cartons stand half on their support
    (a load beyond the footing's middle third)."""
    from disasm.experiment.generate import WALL_STYLE
    from disasm.experiment.walls import bonded_wall

    standing = 0
    for index in range(40):
        rel = geometric_relations(draw_scene(3, index, Draw((6, 40), WALL_STYLE)))
        holds = stands(rel)
        assert carried_down(rel) == holds, index
        standing += holds
    assert standing >= 8
    for size in ((10, 8, 3), (20, 10, 5)):
        assert carried_down(geometric_relations(bonded_wall(*size))), size


@settings(max_examples=examples(80), deadline=None)
@given(dropped_piles(min_blocks=1, max_blocks=8))
def test_the_proof_never_holds_up_a_pile_lp_drops(scene):
    rel = geometric_relations(scene)
    if held_up(rel):
        assert stands(rel)
    assert (intact_falls(rel) == frozenset()) == stands(rel)


def test_on_raw_draws_the_proof_is_sound_and_proves_most_that_stand():
    """Generated piles before the at-rest check (some fall): a proof is never wrong, and it
    proves most of those that stand, so planning them loads no SciPy."""
    proved = standing = 0
    for index in range(60):
        rel = geometric_relations(draw_scene(3, index, Draw((8, 20))))
        ok, holds = held_up(rel), stands(rel)
        assert holds or not ok, index
        proved, standing = proved + ok, standing + holds
    assert standing > 20 and proved >= 0.8 * standing


@pytest.mark.parametrize(("text", "first", "falls"), [(PLANK, 4, "plank"), (DEEP, 5, "b2")])
@pytest.mark.parametrize("analyzer", ["qs", "qs-front", "qs+", "lp", "lp-nominal", "lp-robust",
                                      "lp-sampled", "none"])  # fmt: skip
def test_plan_refuses_a_pile_that_cannot_stand_with_every_analyzer(tmp_path, text, first, falls,
                                                                   analyzer):  # fmt: skip
    """Before issue 33 (e0f61da) qs called the plank standing, lp said pulling the post drops
    it, and both gave a table with exit 0."""
    path = tmp_path / "pile.yaml"
    path.write_text(text)
    for extra in ([], ["--target", falls]):
        result = runner.invoke(app, ["plan", str(path), "--analyzer", analyzer, *extra])
        assert result.exit_code == 2, result.output
        assert result.stdout == ""
        line = result.stderr.strip()
        assert line.startswith(f"{path}:{first}: the pile cannot stand as given: with nothing "
                               f"pulled, {falls} falls")  # fmt: skip
        assert "\n" not in line
