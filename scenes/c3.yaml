# C3, an irregular pile. Rebuilt from the facts of the paper (docs/paper-facts.md):
# a plank b5 on three posts with b6 and b8 on its ends (in the sub-pile b2, b5, b6, b8 they
# balance each other on b2), a staircase b10 -> b12 -> b14 above b6, and on top b13 bridging
# b11 and b14 across a gap with b15 on its right end: PD for b11 needs (b14, b15, b13) or
# (b15, b14, b13) first, and the first of them is unsafe in reality.
name: c3
depth: 0.3            # m, shared by all blocks (the paper: equal depth)
px_per_m: 1000        # bitmap resolution used by the reasoning
tolerance_px: 3       # c in the lies_on definition
friction: 0.5         # Coulomb coefficient, all surfaces
blocks:
  - {name: b1, x: 0.450, z: 0.000, w: 0.300, h: 0.250, mass: 2.25}
  - {name: b2, x: 0.850, z: 0.000, w: 0.250, h: 0.250, mass: 1.88}  # the narrow post b5 balances on in the sub-pile
  - {name: b3, x: 1.550, z: 0.000, w: 0.300, h: 0.250, mass: 2.25}
  - {name: b4, x: 0.100, z: 0.000, w: 0.300, h: 0.650, mass: 5.85}  # a tall post carrying b10's left end
  - {name: b5, x: 0.500, z: 0.250, w: 1.300, h: 0.200, mass: 4.00}  # a plank on b1, b2 and b3
  - {name: b6, x: 0.550, z: 0.450, w: 0.500, h: 0.200, mass: 3.00}
  - {name: b7, x: 1.150, z: 1.250, w: 0.400, h: 0.200, mass: 2.00}  # rests on b14 and the post b9
  - {name: b8, x: 1.300, z: 0.450, w: 0.500, h: 0.200, mass: 3.00}
  - {name: b9, x: 1.300, z: 0.650, w: 0.300, h: 0.600, mass: 5.40}  # a tall post on b8 carrying b7
  - {name: b10, x: 0.300, z: 0.650, w: 0.500, h: 0.200, mass: 3.00}
  - {name: b11, x: 0.400, z: 1.050, w: 0.350, h: 0.200, mass: 2.10}
  - {name: b12, x: 0.350, z: 0.850, w: 0.650, h: 0.200, mass: 3.90}  # reaches back over b4: QS counts it as b10's counterweight
  - {name: b13, x: 0.500, z: 1.250, w: 0.450, h: 0.200, mass: 5.00}  # bridges b11 and b14 across a gap
  - {name: b14, x: 0.850, z: 1.050, w: 0.400, h: 0.200, mass: 3.00}  # a cantilever on b12, held down by b13
  - {name: b15, x: 0.760, z: 1.450, w: 0.180, h: 0.200, mass: 3.00}  # on b13's right end, beyond b11
