# C1: blocks packed tightly into a rectangle (a warehouse shelf). Rebuilt from the facts of the
# paper (docs/paper-facts.md): QS finds exactly b2, b3, b5, b6, b13 and b15 safe, and drops the
# whole group above b4 and above b8 (b11 and b14 among them) because its mass centre lies beyond
# its pivot points. The large carton b13 sits centred over the seam between b9 and b10, and the
# board b14 with b15 on it is centred over the seam between b11 and b12, as equal cartons stacked
# by hand would be; QS's strict "between" (docs/algorithms.md, R3) decides those four verdicts.
name: c1
depth: 0.3            # m, shared by all blocks (the paper: equal depth)
px_per_m: 1000        # bitmap resolution used by the reasoning
tolerance_px: 3       # c in the lies_on definition
friction: 0.5         # Coulomb coefficient, all surfaces
blocks:
  - {name: b1, x: 0.000, z: 0.000, w: 0.400, h: 0.200, mass: 3.00}
  - {name: b2, x: 0.400, z: 0.000, w: 0.200, h: 0.200, mass: 6.00}
  - {name: b3, x: 0.600, z: 0.000, w: 0.225, h: 0.200, mass: 4.50}
  - {name: b4, x: 0.825, z: 0.000, w: 0.775, h: 0.200, mass: 2.50}
  - {name: b5, x: 0.000, z: 0.200, w: 0.200, h: 0.200, mass: 4.00}
  - {name: b6, x: 0.200, z: 0.200, w: 0.300, h: 0.200, mass: 3.50}
  - {name: b7, x: 0.500, z: 0.200, w: 0.700, h: 0.200, mass: 4.00}
  - {name: b8, x: 1.200, z: 0.200, w: 0.400, h: 0.200, mass: 1.50}
  - {name: b9, x: 0.000, z: 0.400, w: 0.375, h: 0.200, mass: 8.00}
  - {name: b10, x: 0.375, z: 0.400, w: 0.375, h: 0.200, mass: 1.50}
  - {name: b11, x: 0.750, z: 0.400, w: 0.425, h: 0.200, mass: 4.00}
  - {name: b12, x: 1.175, z: 0.400, w: 0.425, h: 0.200, mass: 4.50}
  - {name: b13, x: 0.000, z: 0.600, w: 0.750, h: 0.300, mass: 2.00}
  - {name: b14, x: 0.750, z: 0.600, w: 0.850, h: 0.100, mass: 6.50}
  - {name: b15, x: 0.750, z: 0.700, w: 0.850, h: 0.200, mass: 4.00}
