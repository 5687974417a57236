"""QS calls C2's b10 safe to pull. Pull it with the arm in MuJoCo, in memory, and see.

Nothing is written: `simulate` without `out_dir` keeps the run in memory.
"""

import disasm

scene = disasm.load_scene("c2")
predicted = disasm.survey(disasm.pile_of(scene), "qs")["b10"]
print(f"QS predicts: {', '.join(predicted) or 'nothing falls'}")
outcome = disasm.simulate(scene, "b10", mode="arm")
step = outcome.steps[0]
print(f"in simulation: {', '.join(step.moved) or 'nothing'} moved")
for block in step.moved:
    print(f"  {block}: displaced {100 * step.displacement_m[block]:.1f} cm")
