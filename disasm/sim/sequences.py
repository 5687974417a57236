"""Many removal sequences of one pile, in memory, each distinct beginning simulated once.

A pile's runs begin alike: every PD sequence starts with a block that is also pulled alone (its
trial), and the sequences for different targets often share their first blocks. Each run goes
on from the deepest checkpoint a run before it left on the pile's `Shelf` (sim/settled), so each
beginning is simulated once; the outcomes are those of one `simulate` per sequence, bit for bit
(tested). Logged runs share the same way (`evaluate --out`: experiment/jobs.run_batch), their
logs getting the beginning's messages from the checkpoint.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import DisasmError
from .runner import RunOutcome, simulate
from .settled import Settled, Shelf


def run_sequences(start: Settled, sequences: Sequence[tuple[str, ...]]) -> list[RunOutcome]:
    """Each sequence taken off the pile in vanish mode, stopping at its first collapse, as
    `simulate(scene, sequence, "vanish", start=start, log=False)` would; in the order given.
    A run that fails (the simulation diverged) comes back with its `error` and no steps."""
    shelf = Shelf(start, sequences)
    out = []
    for seq in sequences:
        begin = shelf.start_for(seq)
        try:
            run = simulate(start.scene, seq, "vanish", params=start.params, log=False,
                           start=begin, shelf=shelf)  # fmt: skip
        except DisasmError as exc:
            run = RunOutcome(start.scene.name, "vanish", tuple(seq), (), False, False, None, None,
                             0.0, 0.0, start.params, str(exc))  # fmt: skip
        out.append(run)
    return out
