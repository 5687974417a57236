"""The closed loop: take a pile apart from the camera (look, decide, pull, look again).

look (the fixed front camera on the live world, names tracked from look to look) -> decide
(the next pull, from what was seen: `planning.unload_order` or the planner's sequence) ->
episode (the loop, in the simulated world).
"""

from .episode import Episode, Nudge, Settings, Step, unload

__all__ = ["Episode", "Nudge", "Settings", "Step", "unload"]
