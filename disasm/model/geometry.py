"""The paper's relations computed from the boxes themselves, without drawing the bitmap.

`relations_of` reads a scene given as geometry here; `relations.relations_from_bitmap` stays for
what a camera saw. Both must give the same relations, so the geometry is put on the pixel grid
the bitmap would have (`bitmap.grid_of`: the same origin, the same rounding of every edge to
the nearest pixel edge), and each relation is then the bitmap's definition worked out for two
rectangles of pixels instead of read pixel by pixel:

- lies_on(u, l): in a column they share, a pixel of u is d rows above one of l, 0 < d < c. For
  rectangles the smallest such d is the gap between u's bottom edge and l's top edge plus one,
  so: they share a column and that gap is 0 to c - 2 pixels. No third block can stand in such
  a gap, since every block spans at least c pixels (the scene's check). The ground is every
  row below z = 0, across every column.
- border(u, l): the columns they share; left_p, right_p are its outer pixel edges.
- centre, centre_z: the centroid of the block's pixels, i.e. the middle of its rectangle on the
  grid; extent, height: the rectangle's pixel edges.
- beside(a, b): in a row they share, a pixel of b is 0 < d < c columns right of one of a, with
  only empty pixels between (which the c-pixel minimum again guarantees); its z span is the
  rows they share.

These are the contacts of the pile (`contacts.contacts_of`, which works them out in x, y and z
on that grid) seen along x and z: on a 2D pile every block spans the same y. Every comparison is
in whole pixels, so the relations are exactly the bitmap's (a property test compares them on
hundreds of piles), at a few microseconds per block pair instead of a raster.
"""

from __future__ import annotations

from .contacts import Contacts, contacts_of
from .relations import Relations
from .scene import Scene


def relations_of_geometry(scene: Scene) -> Relations:
    """The relations of a 2D scene's exact bitmap, computed from its rectangles."""
    k = contacts_of(scene)
    label = {n: i for i, n in enumerate(scene.names)}  # the bitmap lists side contacts by label
    beside = {pair: (z0, z1) for pair, (_, _, z0, z1) in k.side_x.items()}
    return Relations(
        names=k.names,
        mass=k.mass,
        centre={n: c[0] for n, c in k.centre.items()},
        extent={n: (b[0], b[1]) for n, b in k.box.items()},
        lies_on=k.lies_on,
        border={pair: (x0, x1) for pair, (x0, x1, _, _) in k.patch.items()},
        tolerance_px=k.tolerance_px,
        height={n: (b[4], b[5]) for n, b in k.box.items()},
        centre_z={n: c[2] for n, c in k.centre.items()},
        beside=dict(sorted(beside.items(), key=lambda kv: (label[kv[0][0]], label[kv[0][1]]))),
        friction=k.friction,
        px_per_m=k.px_per_m,
        mass_range=k.mass_range,
        scene=scene,
    )


def geometric_relations(scene: Scene) -> Relations | Contacts:
    """What the analyzers read of a scene given as geometry: a 2D pile's relations (its exact
    bitmap's), or, for a pile in depth, its contacts."""
    return contacts_of(scene) if scene.in_depth else relations_of_geometry(scene)
