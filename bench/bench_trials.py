"""Simulated trials at scale (issue 16): how fast vanish trials run, against how they used to run
and against MuJoCo itself.

- side by side, on 20 random piles (seed 0; every trial and qs's PD sequences), 2 worker
  processes: each run rebuilding its world and re-running the 2.3 s at-rest check (as every
  run did before), each pile settled once (`sim.settled`), and settled once with the runs
  sharing their beginnings (`sim.sequences`, what `disasm benchmark` does). The moved sets must
  be identical.
- the limit: simulated seconds per wall second of bare `mj_step` in a tight loop on the same
  settled piles, and how close the harness comes to it (one process, removals only).
- `mujoco.rollout` (C threads, no GIL) against worker processes, on 2 cores: every trial of the
  20 piles, rolled out in chunks of 50 steps with the same rest rule between chunks.
"""

from __future__ import annotations

import copy
import os
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
from mujoco import rollout

from disasm.experiment.generate import Draw, pile_at_rest
from disasm.experiment.run import Runs
from disasm.model.relations import Pile, relations_of
from disasm.model.scene import Scene
from disasm.planning import pile_dec
from disasm.provenance import version_text
from disasm.reasoning import ANALYZERS
from disasm.sim.runner import simulate
from disasm.sim.sequences import run_sequences
from disasm.sim.settled import Settled
from disasm.sim.world import PARK_Z_M

PILES, WORKERS, CHUNK = 20, 2, 50


def jobs_of(scene: Scene) -> list[tuple[str, ...]]:
    pile = Pile.of(relations_of(scene))
    plans = {b: pile_dec(b, pile, ANALYZERS["qs"], max_calls=2000) for b in scene.names}
    runs = Runs.of((scene,), ["qs"], {"qs": {scene.name: plans}})
    return [j.sequence for j in runs.jobs]


def each_run_alone(scene: Scene) -> list[tuple]:
    return [simulate(scene, s, "vanish", log=False).steps for s in jobs_of(scene)]


def settled_once(scene: Scene) -> list[tuple]:
    start = Settled.of(scene)
    return [simulate(scene, s, "vanish", log=False, start=start).steps for s in jobs_of(scene)]


def shared(scene: Scene) -> list[tuple]:
    return [r.steps for r in run_sequences(Settled.of(scene), jobs_of(scene))]


def timed(fn, scenes: list[Scene]) -> tuple[float, list]:
    with ProcessPoolExecutor(WORKERS) as pool:
        list(pool.map(abs, range(WORKERS)))  # the workers are up before the clock starts
        t = time.perf_counter()
        out = list(pool.map(fn, scenes))
        return time.perf_counter() - t, out


def limit(scenes: list[Scene]) -> tuple[float, float]:
    """(bare mj_step, harness) simulated seconds per wall second, one process."""
    bare_sim = bare_wall = sim = wall = 0.0
    for scene in scenes[:5]:
        start = Settled.of(scene)
        w = start.world()
        t = time.perf_counter()
        for _ in range(2000):
            mujoco.mj_step(w.model, w.data)
        bare_wall += time.perf_counter() - t
        bare_sim += 2000 * w.model.opt.timestep
        for b in scene.names:
            run = simulate(scene, (b,), "vanish", log=False, start=start)
            sim, wall = sim + run.sim_seconds, wall + run.wall_seconds
    return bare_sim / bare_wall, sim / wall


def trials_settled(scene: Scene) -> list[tuple[str, ...]]:
    """Every block pulled alone, each pile settled once (the harness, for the rollout)."""
    start = Settled.of(scene)
    return [simulate(scene, (b,), "vanish", log=False, start=start).steps[0].moved
            for b in scene.names]  # fmt: skip


def rolled_out(scenes: list[Scene]) -> tuple[float, float, int, int]:
    """Every trial by mujoco.rollout on WORKERS threads, and by the harness in WORKERS
    processes: wall seconds of each, trials, moved sets that differ."""
    harness_s, harness = timed(trials_settled, scenes)
    t = time.perf_counter()
    differ = trials = 0
    for s, seen in zip(scenes, harness, strict=True):
        moved = _rollout_pile(Settled.of(s))
        differ += sum(a != b for a, b in zip(moved, seen, strict=True))
        trials += len(moved)
    return time.perf_counter() - t, harness_s, trials, differ


def _rollout_pile(start: Settled) -> list[tuple[str, ...]]:
    scene, p = start.scene, start.params
    models, states, warm = [], [], []
    for k, b in enumerate(scene.names):
        m = copy.copy(start.model)
        d = mujoco.MjData(m)
        mujoco.mj_copyData(d, m, start.data)
        i = m.body(f"block/{b}").id
        g = m.body_geomadr[i]
        m.geom_contype[g] = m.geom_conaffinity[g] = 0
        m.body_gravcomp[i] = 1.0
        adr, vadr = m.jnt_qposadr[m.body_jntadr[i]], m.jnt_dofadr[m.body_jntadr[i]]
        d.qpos[adr : adr + 7] = (k, 0.0, PARK_Z_M, 1, 0, 0, 0)
        d.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(m, d)
        state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        models.append(m)
        states.append(state)
        warm.append(d.qacc_warmstart.copy())
    n = len(models)
    before = np.array(states)
    nq = models[0].nq
    datas = [mujoco.MjData(models[0]) for _ in range(WORKERS)]
    first = True  # later chunks start without a warm start: rollout does not hand it back
    active, calm, steps = np.ones(n, bool), np.zeros(n, int), np.zeros(n, int)
    current = before.copy()
    window, lo, hi = round(p.rest_window_s / p.timestep_s), p.settle_min_s, p.settle_max_s
    while active.any():
        idx = np.flatnonzero(active)
        out, _ = rollout.rollout([models[i] for i in idx], datas, current[idx], nstep=CHUNK,
                                 initial_warmstart=np.array([warm[i] for i in idx]) if first
                                 else None)  # fmt: skip
        first = False
        qvel = out[:, :, 1 + nq : 1 + nq + models[0].nv].reshape(len(idx), CHUNK, -1, 6)
        sq = qvel * qvel
        ok = ((np.sqrt(sq[..., :3].sum(-1)) <= p.rest_speed_mps)
              & (np.sqrt(sq[..., 3:].sum(-1)) <= p.rest_spin_radps))  # fmt: skip
        ok[np.arange(len(idx)), :, idx] = True  # the removed block, parked, is not the pile
        still = ok.all(-1)
        for row, i in enumerate(idx):
            for k in range(CHUNK):
                calm[i] = calm[i] + 1 if still[row, k] else 0
                steps[i] += 1
                t = steps[i] * p.timestep_s
                if (calm[i] >= window and t >= lo) or t >= hi:
                    active[i] = False
                    current[i] = out[row, k]
                    break
            else:
                current[i] = out[row, -1]
    moved = []
    for k, b in enumerate(scene.names):
        q0, q1 = before[k, 1 : 1 + nq].reshape(-1, 7), current[k, 1 : 1 + nq].reshape(-1, 7)
        out_b = []
        for j, name in enumerate(scene.names):
            if name == b:
                continue
            diff = np.zeros(3)
            mujoco.mju_subQuat(diff, q1[j, 3:], q0[j, 3:])
            if np.linalg.norm(q1[j, :3] - q0[j, :3]) > p.moved_m or np.degrees(
                    np.linalg.norm(diff)) > p.moved_deg:  # fmt: skip
                out_b.append(name)
        moved.append(tuple(out_b))
    return moved


def main() -> None:
    print(version_text())
    scenes = [pile_at_rest(0, i, Draw((8, 20)), 200).scene for i in range(PILES)]
    runs = sum(len(jobs_of(s)) for s in scenes)
    old_s, old = timed(each_run_alone, scenes)
    set_s, settled = timed(settled_once, scenes)
    new_s, new = timed(shared, scenes)
    same = old == settled == new
    print(f"{runs} vanish runs on {PILES} piles, {WORKERS} processes:")
    print(f"  each run rebuilt and re-checked (before)  {old_s:6.1f} s")
    print(f"  each pile settled once                    {set_s:6.1f} s   {old_s / set_s:4.1f}x")
    print(f"  settled once, beginnings shared (after)   {new_s:6.1f} s   {old_s / new_s:4.1f}x"
          f"   moved sets {'identical' if same else 'DIFFER'}")  # fmt: skip
    bare, harness = limit(scenes)
    print(f"limit: bare mj_step {bare:5.1f}x real time; trials in the harness {harness:5.1f}x: "
          f"{harness / bare:.2f} of the limit")  # fmt: skip
    roll_s, proc_s, trials, differ = rolled_out(scenes)
    print(f"{trials} trials: mujoco.rollout ({WORKERS} threads, chunks of {CHUNK} steps) "
          f"{roll_s:.1f} s, {differ} moved sets differ; worker processes ({WORKERS}) {proc_s:.1f} s"
          f": {'rollout' if roll_s < proc_s else 'processes'} faster by "
          f"{max(roll_s, proc_s) / min(roll_s, proc_s):.2f}x")  # fmt: skip


if __name__ == "__main__":
    main()
