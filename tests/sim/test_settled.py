"""A pile settled once: every run started from it is the run that settles the pile itself, bit for
bit, and no run leaks into the next (in real MuJoCo)."""

from __future__ import annotations

import pytest

from disasm.sim.runner import simulate
from disasm.sim.settled import Settled

from ..conftest import scene_of


def test_vanish_runs_from_the_settled_pile_are_the_runs_from_scratch(bundled):
    c2 = bundled["c2"]
    start = Settled.of(c2)
    # b10 is the paper's collapse (b6 and b7 fall), b6 a clean pull, then a sequence
    for sequence in (["b10"], ["b6"], ["b6", "b7", "b5", "b2"], ["b10"]):
        fresh = simulate(c2, sequence, "vanish", log=False)
        again = simulate(c2, sequence, "vanish", log=False, start=start)
        assert again.steps == fresh.steps  # moved sets, displacements, turns: every bit
        assert {"b6", "b7"} <= set(again.moved) if sequence == ["b10"] else not again.moved
    # the run simulates only its own part: the at-rest check is behind it
    check = start.params.presettle_s + start.params.stability_check_s
    assert fresh.sim_seconds == pytest.approx(again.sim_seconds + check)


def test_a_run_changes_nothing_the_next_run_starts_from(bundled):
    c2 = bundled["c2"]
    start = Settled.of(c2)
    before = start.data.qpos.copy(), start.model.geom_contype.copy()
    simulate(c2, ["b10"], "vanish", log=False, start=start)  # a collapse, b10 parked away
    assert (start.data.qpos == before[0]).all() and (start.model.geom_contype == before[1]).all()


def test_a_pile_not_at_rest_stops_every_run_with_the_reason_and_its_folder_says_so(tmp_path):
    falling = scene_of([("a", 0.0, 0.0, 0.2, 0.2, 1.0), ("top", 0.15, 0.2, 0.2, 0.05, 1.0)])
    start = Settled.of(falling)
    assert start.problem and "is not stable at rest" in start.problem
    with pytest.raises(Exception, match="is not stable at rest"):
        simulate(falling, ["a"], "vanish", out_dir=tmp_path, start=start)
    assert "is not stable at rest" in (tmp_path / "outcome.json").read_text()


def test_a_start_of_another_world_is_refused(bundled):
    start = Settled.of(bundled["c2"])
    with pytest.raises(ValueError, match="not this run's world"):
        simulate(bundled["c1"], ["b1"], "vanish", log=False, start=start)
    with pytest.raises(ValueError, match="not this run's world"):
        simulate(bundled["c2"], ["b1"], "arm", log=False, start=start)


@pytest.mark.slow
def test_an_arm_pull_from_the_settled_pile_is_the_pull_from_scratch(bundled):
    c2 = bundled["c2"]
    start = Settled.of(c2, arm=True)
    fresh = simulate(c2, ["b6"], "arm", log=False)
    again = simulate(c2, ["b6"], "arm", log=False, start=start)
    assert again.steps == fresh.steps and not again.moved


def test_sequences_that_share_beginnings_are_each_the_run_of_its_own(bundled):
    from disasm.sim.sequences import run_sequences

    c2 = bundled["c2"]
    start = Settled.of(c2)
    sequences = [("b6",), ("b6", "b7"), ("b6", "b7", "b5", "b2"), ("b10", "b6"), ("b10",),
                 ("b6", "b7", "b5")]  # fmt: skip
    shared = run_sequences(start, sequences)
    for seq, run in zip(sequences, shared, strict=True):
        alone = simulate(c2, seq, "vanish", log=False, start=start)
        assert run.steps == alone.steps and run.sequence == seq
        assert run.collapsed == alone.collapsed and run.error is None
    assert [s.block for s in shared[3].steps] == ["b10"]  # b10 collapses: the run stops there


def _messages(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return [(c.topic, m.log_time, m.sequence, m.data) for _, c, m in
                make_reader(f).iter_messages() if c.topic != "/disasm/outcome"]  # fmt: skip


def test_a_logged_run_from_a_checkpoint_logs_what_the_whole_run_logs(bundled, tmp_path):
    """The PD sequence for b2 goes on from its trial's checkpoint (b6 alone): its log gets the
    trial's messages and then its own, as if it had run from the start."""
    from disasm.sim.settled import Checkpoint, Shelf

    c2 = bundled["c2"]
    start = Settled.of(c2)
    sequences = [("b6",), ("b6", "b7", "b5", "b2")]
    shelf = Shelf(start, sequences)
    shared = []
    for k, seq in enumerate(sequences):
        begin = shelf.start_for(seq)
        assert isinstance(begin, Checkpoint) == (k == 1)  # the second goes on from the first
        shared.append(simulate(c2, seq, "vanish", out_dir=tmp_path / f"s{k}", images=False,
                               start=begin, shelf=shelf))  # fmt: skip
    for k, seq in enumerate(sequences):
        alone = simulate(c2, seq, "vanish", out_dir=tmp_path / f"a{k}", images=False, start=start)
        assert shared[k].steps == alone.steps
        assert shared[k].sim_seconds == pytest.approx(alone.sim_seconds)
        assert _messages(tmp_path / f"s{k}" / "run.mcap") == _messages(
            tmp_path / f"a{k}" / "run.mcap"
        )


def test_a_parked_block_falling_fast_is_no_runaway_but_a_pile_block_is(bundled):
    from disasm.errors import SimulationError
    from disasm.sim.world import RUNAWAY, RUNAWAY_EVERY

    world = Settled.of(bundled["c2"]).world()
    world.vanish("b6")  # parked far below; vanish mode has no gravity compensation compiled in
    dof = world.model.jnt_dofadr[world.model.body_jntadr[world.body_id("b6")]]
    world.data.qvel[dof + 2] = -2 * RUNAWAY  # as after 200 s of free fall
    world.step(RUNAWAY_EVERY)  # checked on the way: nothing to say
    pile = world.model.jnt_dofadr[world.model.body_jntadr[world.body_id("b1")]]
    world.data.qvel[pile] = 2 * RUNAWAY  # a block of the pile this fast is a runaway
    with pytest.raises(SimulationError, match="ran away"):
        world._check_diverged()
