# C2, the paper's running example: each layer shifted relative to the one below.
# Rebuilt from the facts of the paper (docs/paper-facts.md): pulling b6 leaves A_b6 =
# {b7, b8, b10, b11, b13, b14, b15} resting on U_b6 = {b3, b5, b9, b12}; PD for b2 returns
# (b6, b7, b5, b2). b6 overhangs b2 and is held down by b7 and b10; b3 and b4 are double-height
# cartons. Masses are those of cartons of about 100 kg/m3, some of them packed heavier.
name: c2
depth: 0.3            # m, shared by all blocks (the paper: equal depth)
px_per_m: 1000        # bitmap resolution used by the reasoning
tolerance_px: 3       # c in the lies_on definition
friction: 0.5         # Coulomb coefficient, all surfaces
blocks:
  - {name: b1, x: 0.000, z: 0.000, w: 0.250, h: 0.200, mass: 1.50}
  - {name: b2, x: 0.250, z: 0.000, w: 0.470, h: 0.200, mass: 2.82}  # b6 overhangs its right edge
  - {name: b3, x: 1.100, z: 0.000, w: 0.300, h: 0.400, mass: 3.60}
  - {name: b4, x: 1.410, z: 0.000, w: 0.540, h: 0.400, mass: 6.48}
  - {name: b5, x: 0.050, z: 0.200, w: 0.500, h: 0.200, mass: 3.00}
  - {name: b6, x: 0.550, z: 0.200, w: 0.500, h: 0.200, mass: 4.50}  # a cantilever on b2, held by b7 (and b10 through it)
  - {name: b7, x: 0.300, z: 0.400, w: 0.450, h: 0.200, mass: 1.50}  # bridges b5 and b6; b10 keeps it from tipping
  - {name: b8, x: 0.760, z: 0.400, w: 0.500, h: 0.200, mass: 3.00}  # bridges b6 and b3
  - {name: b9, x: 1.270, z: 0.400, w: 0.580, h: 0.200, mass: 3.48}
  - {name: b10, x: 0.480, z: 0.600, w: 0.500, h: 0.200, mass: 4.00}  # mostly over b7; its weight on b7 keeps b6 down
  - {name: b11, x: 0.990, z: 0.600, w: 0.560, h: 0.200, mass: 5.00}
  - {name: b12, x: 1.560, z: 0.600, w: 0.320, h: 0.200, mass: 4.00}  # rests on b9 only
  - {name: b13, x: 0.880, z: 0.800, w: 0.300, h: 0.200, mass: 1.80}  # top row: b13, b14, b15 all rest mainly on b11
  - {name: b14, x: 1.180, z: 0.800, w: 0.180, h: 0.200, mass: 4.00}
  - {name: b15, x: 1.360, z: 0.800, w: 0.320, h: 0.200, mass: 5.00}
