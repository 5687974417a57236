"""Ctrl-C and SIGTERM end every command within seconds, solves included (issue 33)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from disasm import interrupts


def test_a_signal_outside_a_solver_interrupts_at_once_and_inside_one_when_it_returns():
    with pytest.raises(KeyboardInterrupt):
        interrupts.handler(signal.SIGTERM, None)
    ran_on = False
    with pytest.raises(KeyboardInterrupt), interrupts.deferred():
        interrupts.handler(signal.SIGTERM, None)  # remembered, not raised here
        assert interrupts.pending()
        ran_on = True
    assert ran_on and not interrupts.pending()


@pytest.mark.slow
def test_sigterm_ends_plan_with_lp_on_a_1000_carton_wall_within_seconds(tmp_path):
    """Before issue 33 (e0f61da) HiGHS never returned to Python: SIGTERM went unanswered for
    five minutes. Now HiGHS's interrupt callbacks stop the solve and the command exits 130."""
    from disasm.experiment.walls import bonded_wall
    from disasm.model.scene_write import scene_yaml

    wall = tmp_path / "wall.yaml"
    wall.write_text(scene_yaml(bonded_wall(20, 10, 5)))
    command = [sys.executable, "-m", "disasm", "plan", str(wall), "--analyzer", "lp"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(8)  # the first lp question solves the intact wall's equilibrium, for minutes
    assert process.poll() is None, process.communicate()
    process.send_signal(signal.SIGTERM)
    sent = time.perf_counter()
    out, err = process.communicate(timeout=30)
    assert time.perf_counter() - sent < 5
    assert process.returncode == 130 and err.strip().splitlines()[-1] == "interrupted", err
    assert out == ""
