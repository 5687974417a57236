"""Box faces in a picture the project did not render: segment labels from the pixels alone.

The render segmenter (`segment`) knows MuJoCo's look: bright faces inset on black. A user's
picture has a wall and a floor of its own, boxes of one brown, tape and labels on them. So:

1. background: learnt from the picture's border (the wall around the pile and the floor
   below it), in Lab, where lighting moves L and hardly a and b; what is far from every
   border colour is foreground;
2. seams: dark lines between boxes, found as valleys (a morphological black-hat along rows
   for vertical seams, along columns for horizontal ones, after smoothing along the seam),
   kept only where they run straight for a few centimetres; a step from brown to a white
   label is no valley, so clutter does not cut a face;
3. colour: a picture without seams (flat colours) separates boxes by colour steps instead;
4. faces: connected pieces of foreground between seams, each holding a few centimetres
   square (a box's rim cut off by its seam is no face); seam pixels go to the nearer face,
   and a piece or a background-coloured hole enclosed by one face is clutter on it (a logo,
   a white label) and joins it.

The box prior on the rectangles read from the faces (seams closed where boxes rest on each
other, side-by-side overlaps split) is `blocks.snapped`'s.
"""

from __future__ import annotations

import cv2
import numpy as np

BORDER_SHARE = 0.02  # of the picture's smaller side: the strip the background is learnt from
L_WEIGHT = 0.3  # light and shadow change L far more than a and b: L counts less
MIN_BG_DISTANCE = 8.0  # Lab units: closer to a border colour than this is background
MIN_BG_SHARE = 0.15  # a border colour on less of the border than this may be a box's
SEAM_M = 0.012  # the widest dark line that is still a seam between two boxes
LINE_M = 0.03  # a seam runs straight at least this far
MIN_FACE_M = 0.03  # pieces smaller than this square are clutter or noise, not faces
DARK_SHARE = 0.5  # darker than this share of the foreground's median lightness: no face
SPLIT_SHARE = 0.6  # a seam through this share of a face's line splits the face there
BRIDGE_PX = 3  # a neck this narrow between two pieces of face joins nothing
CONTAINED_SHARE = 0.8  # a piece with this share of its rectangle in another's is part of it
SEAMED_SHARE = 0.01  # a picture with this share of its foreground on seams shows seams


def segment_picture(rgb: np.ndarray, px_per_m: float) -> np.ndarray:
    """Segment labels (0: background) for a fronto-parallel picture of a pile."""
    lab = cv2.cvtColor(rgb.astype(np.float32) / 255.0, cv2.COLOR_RGB2Lab)
    fg = foreground(lab)
    seam = seam_px(px_per_m)
    line_px = max(5, round(LINE_M * px_per_m))
    rows, cols = seams(lab[:, :, 0], seam, line_px)
    valleys = rows | cols
    seamed = fg.any() and valleys[fg].mean() > SEAMED_SHARE
    boundary = valleys if seamed else colour_steps(lab)
    face_px = max(3, round(MIN_FACE_M * px_per_m / 2))
    # what is far darker than the faces and wider than a seam is no face: the side of a box
    # seen at an angle, a gap deep in shadow
    if fg.any():
        lightness = lab[:, :, 0]
        fg = fg & ~((lightness < DARK_SHARE * float(np.median(lightness[fg]))) & ~valleys)
    faces = _merge_clutter(_grow_into(_pieces(fg & ~boundary, face_px), fg), fg)
    faces = _merge_contained(faces)
    faces = _split_along(faces, rows, cols, 2 * face_px) if seamed else faces
    return _absorb_fragments(faces, face_px)


def seam_px(px_per_m: float) -> int:
    """The widest dark line between two boxes that is still a seam, in pixels."""
    return max(2, round(SEAM_M * px_per_m))


def foreground(lab: np.ndarray) -> np.ndarray:
    """Pixels far from every colour of the picture's border."""
    rows, cols = lab.shape[:2]
    s = max(2, round(BORDER_SHARE * min(rows, cols)))
    border = np.concatenate([lab[:s].reshape(-1, 3), lab[-s:].reshape(-1, 3),
                             lab[:, :s].reshape(-1, 3), lab[:, -s:].reshape(-1, 3)])  # fmt: skip
    w = np.array([L_WEIGHT, 1.0, 1.0], np.float32)
    samples = (border * w).astype(np.float32)
    k = 4
    cv2.setRNGSeed(0)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.1)
    _, own, centres = cv2.kmeans(samples, k, None, criteria, 3, cv2.KMEANS_PP_CENTERS)
    own = own.ravel()
    # a box the frame cuts off is on the border too, but only along a short stretch of it
    wide = [c for c in range(k) if (own == c).mean() >= MIN_BG_SHARE]
    spread = np.linalg.norm(samples - centres[own], axis=1)[np.isin(own, wide)]
    centres = centres[wide]
    limit = max(MIN_BG_DISTANCE, 2.0 * float(np.percentile(spread, 99.5)))
    flat = (lab * w).reshape(-1, 3)
    near = np.full(flat.shape[0], np.inf, np.float32)
    for c in centres:
        near = np.minimum(near, np.linalg.norm(flat - c, axis=1))
    far = (near > limit).reshape(rows, cols).astype(np.uint8)
    return np.asarray(cv2.morphologyEx(far, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))) > 0


def seams(lightness: np.ndarray, seam_px: int, line_px: int) -> tuple[np.ndarray, np.ndarray]:
    """Dark lines at most seam_px wide that run straight for line_px: (along rows, along
    columns), i.e. the seams above and below boxes, and those beside them."""
    across = seam_px + 2 + (1 - seam_px % 2)  # odd (a centred kernel), and closes a seam
    out = []
    for along, line in (((line_px, 1), (1, line_px)), ((1, line_px), (line_px, 1))):
        smooth = cv2.blur(lightness, along)  # along the seam: noise averages out, seams stay
        kernel = np.ones((across, 1) if line[0] == 1 else (1, across), np.uint8)
        hat = cv2.morphologyEx(smooth, cv2.MORPH_BLACKHAT, kernel)
        dark = (hat > float(np.median(hat)) * 3.0 + 2.0).astype(np.uint8)
        out.append(cv2.morphologyEx(dark, cv2.MORPH_OPEN, np.ones(line, np.uint8)) > 0)
    return out[0], out[1]


def colour_steps(lab: np.ndarray) -> np.ndarray:
    """Where the colour changes from one pixel to the next (a picture without seams)."""
    grad = np.zeros(lab.shape[:2], np.float32)
    for ch in cv2.split(lab):
        gx = cv2.Sobel(ch, cv2.CV_32F, 1, 0, ksize=3)
        gy = cv2.Sobel(ch, cv2.CV_32F, 0, 1, ksize=3)
        grad = np.maximum(grad, cv2.magnitude(gx, gy))
    return grad > 8.0


def _pieces(mask: np.ndarray, min_px: int) -> np.ndarray:
    """Connected pieces of the mask that hold a min_px square: thinner ones (a box's rim cut
    off by its seam, a strip above the tape) are no faces, and growth gives them to one."""
    # a bridge a pixel or two wide (where two seams nearly meet at a corner) joins no faces;
    # in a coarse picture such a bridge is all there is of a face's corner
    thinned: np.ndarray = mask.astype(np.uint8)
    if min_px >= 2 * BRIDGE_PX:
        thinned = np.asarray(cv2.erode(thinned, np.ones((BRIDGE_PX, BRIDGE_PX), np.uint8)))
    _, labels = cv2.connectedComponents(thinned, connectivity=4)
    core = cv2.erode(thinned, np.ones((min_px, min_px), np.uint8)) > 0
    keep = np.unique(labels[core])
    labels[~np.isin(labels, keep)] = 0
    return labels


def _grow_into(labels: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """Every unlabelled allowed pixel joins the nearest piece (seams split in their middle)."""
    out = labels.copy()
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    for _ in range(64):
        todo = allowed & (out == 0)
        if not todo.any():
            break
        grown = cv2.dilate(out.astype(np.float32), cross)
        low = -cv2.dilate(-np.where(out > 0, out, 1 << 24).astype(np.float32), cross)
        take = todo & (grown > 0) & (grown == low)
        if not take.any():
            take = todo & (grown > 0)  # two pieces meet here: the larger label, a tie
        if not take.any():
            break
        out[take] = grown[take].astype(out.dtype)
    return out


def _merge_clutter(labels: np.ndarray, fg: np.ndarray) -> np.ndarray:
    """A piece whose surroundings are one face is clutter on that face (a logo ringed by its
    own dark outline): it joins it. So does a hole of background colour inside one face (a
    white label on a grey wall); a face never joins a hole."""
    _, holes = cv2.connectedComponents((~fg).astype(np.uint8), connectivity=4)
    edge = np.unique(np.concatenate([holes[0], holes[-1], holes[:, 0], holes[:, -1]]))
    first = int(labels.max()) + 1
    out = np.where(fg, labels, 0).astype(np.int32)
    inner = ~fg & ~np.isin(holes, edge)
    out[inner] = holes[inner] + first
    changed = True
    while changed:
        changed = False
        for k in np.unique(out[out > 0]).tolist():
            host = _enclosing(out, k)
            if host and host < first:
                out[out == k] = host
                changed = True
    out[out >= first] = 0
    return out


def _merge_contained(labels: np.ndarray) -> np.ndarray:
    """A piece whose rectangle lies mostly inside another's is part of that face (a corner
    that a logo's outline cut off): boxes seen from the front never overlap."""
    out = labels.copy()
    while True:
        boxes = _boxes(out)
        pair = next(((a, b) for a, ra in boxes.items() for b, rb in boxes.items()
                     if a != b and _area(ra) < _area(rb)
                     and _inter(ra, rb) >= CONTAINED_SHARE * _area(ra)), None)  # fmt: skip
        if pair is None:
            return out
        out[out == pair[0]] = pair[1]


_Box = tuple[int, int, int, int]  # rows [r0, r1), columns [c0, c1)


def _boxes(labels: np.ndarray) -> dict[int, _Box]:
    rows, cols = np.nonzero(labels)
    values = labels[rows, cols]
    out = {}
    for k in np.unique(values).tolist():
        mine = values == k
        r, c = rows[mine], cols[mine]
        out[k] = (int(r.min()), int(r.max()) + 1, int(c.min()), int(c.max()) + 1)
    return out


def _area(b: _Box) -> int:
    return (b[1] - b[0]) * (b[3] - b[2])


def _inter(a: _Box, b: _Box) -> int:
    h = min(a[1], b[1]) - max(a[0], b[0])
    w = min(a[3], b[3]) - max(a[2], b[2])
    return max(h, 0) * max(w, 0)


def _enclosing(labels: np.ndarray, k: int) -> int:
    """The one label around k's pixels (at least 95 % of its ring), or 0."""
    rows, cols = np.nonzero(labels == k)
    r0, r1 = max(rows.min() - 1, 0), rows.max() + 2
    c0, c1 = max(cols.min() - 1, 0), cols.max() + 2
    window = labels[r0:r1, c0:c1]
    mine = (window == k).astype(np.uint8)
    ring = (cv2.dilate(mine, np.ones((3, 3), np.uint8)) > 0) & (mine == 0)
    around = window[ring]
    if around.size == 0:
        return 0
    values, counts = np.unique(around, return_counts=True)
    best = int(values[counts.argmax()])
    return best if best > 0 and counts.max() >= 0.95 * around.size else 0


def _absorb_fragments(labels: np.ndarray, min_px: int) -> np.ndarray:
    """A segment that holds no min_px square is no face (what a split cut off a face's ragged
    edge, seen at an angle): it joins the segment it borders most, or is dropped."""
    out = labels.copy()
    square = np.ones((min_px, min_px), np.uint8)
    for k, (r0, r1, c0, c1) in _boxes(labels).items():
        mine = (labels[r0:r1, c0:c1] == k).astype(np.uint8)
        if cv2.erode(mine, square, borderValue=0).any():
            continue
        window = out[max(r0 - 1, 0) : r1 + 1, max(c0 - 1, 0) : c1 + 1]
        own = (window == k).astype(np.uint8)
        ring = (cv2.dilate(own, np.ones((3, 3), np.uint8)) > 0) & (own == 0)
        around = window[ring & (window > 0)]
        window[own > 0] = int(np.bincount(around).argmax()) if around.size else 0
    return out


def _split_along(labels: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                 margin: int) -> np.ndarray:  # fmt: skip
    """The box prior: a face crossed by one seam over most of its extent is two faces (a
    seam with a gap let them run together). Split there, again until no seam crosses one."""
    out = labels.copy()
    queue = [int(k) for k in np.unique(out[out > 0])]
    while queue:
        k = queue.pop()
        ys, xs = np.nonzero(out == k)
        y0, x0 = ys.min(), xs.min()
        mine = out[y0 : ys.max() + 1, x0 : xs.max() + 1] == k
        for axis, seam in ((1, cols),):  # a seam beside boxes splits columns
            line = _crossing(mine, seam[y0 : ys.max() + 1, x0 : xs.max() + 1], axis, margin)
            if line is None:
                continue
            new = int(out.max()) + 1
            part = np.zeros(mine.shape, bool)
            if axis == 1:
                part[:, line:] = mine[:, line:]
            else:
                part[line:, :] = mine[line:, :]
            window = out[y0 : ys.max() + 1, x0 : xs.max() + 1]
            window[part] = new
            queue += [k, new]
            break
    return out


def _crossing(mine: np.ndarray, seam: np.ndarray, axis: int, margin: int) -> int | None:
    """The column (axis 1) or row (axis 0) where a seam at least 2 x `margin` long crosses at
    least SPLIT_SHARE of the face's pixels in that line, at least `margin` from its edges;
    None if none does."""
    along = 0 if axis == 1 else 1
    count = mine.sum(axis=along)
    dark = (seam & mine).sum(axis=along)
    share = np.where(dark >= 2 * margin, dark / np.maximum(count, 1), 0.0)  # long seams only
    share[:margin] = 0
    share[max(len(share) - margin, 0) :] = 0
    hits = np.flatnonzero(share >= SPLIT_SHARE)
    if hits.size == 0:
        return None
    run = hits[hits <= hits[0] + margin]  # the first seam's lines: split in its middle
    return int((run[0] + run[-1] + 1) // 2)
