"""The paper's running example: which blocks must come off C2 before b2 can be pulled out?

QS (Alg. 1-3) says what falls; PD (Alg. 4) finds the shortest safe sequence. Pure reasoning:
no simulation, no rendering.
"""

import disasm

scene = disasm.load_scene("c2")
pile = disasm.pile_of(scene)
plan = disasm.plan(pile, "b2", analyzer="qs", planner="pd")
print(f"pulled now, b2 would drop {', '.join(plan.falls)}")
print(f"take off in order: {' -> '.join(plan.sequence or ())}")
print(f"QS calls: {plan.analyzer_calls}")
