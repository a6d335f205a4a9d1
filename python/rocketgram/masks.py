"""The chart's masked regions: where a rocket does not lift off, lifts off too slowly
(liftoff thrust-to-weight below 5) or flies too fast for a constant ``Cd`` (Mach above 0.8).

The one home of the masks' colours, hatches and legend texts (:data:`MASKS`, used by the PDF
pages of :mod:`rocketgram.plot` and the web site of :mod:`rocketgram.site`), and of the
regions' geometry (:func:`mask_regions`). numpy only: the site imports it without matplotlib.

A region is bounded by the nomogram's traced lines and the chart's border:

- no liftoff: heavier than ``Nomogram.heaviest_liftoff_mass_kg`` (closed form, a vertical
  line); and the rockets lighter than that which lift off but sink back before burnout
  (thrust falling below weight and drag late in a long burn, at high ``K``: a large part of
  the L400W chart), flagged only per grid point: those stay grid cells
  (:attr:`MaskRegion.cells`, :func:`sink_points`);
- thrust-to-weight below 5: heavier than the ``"thrust_to_weight"`` limit line (exactly
  vertical);
- Mach above 0.8: the side of the ``"max_mach"`` limit line where the largest Mach number is
  above it (lighter, less draggy rockets), traced on the true max-Mach surface.

Each region is a list of closed loops of cubic Bézier segments, with the flagged side on the
left of the loop's direction (counter-clockwise outer loops, clockwise holes: filled with the
nonzero rule, as matplotlib and SVG do). The control points are in chart coordinates (liftoff
mass linear, ``K`` on the surfaces' scale), as those of the level lines: straight parts are
cubics with their control points at thirds, straight in the chart. Tests:
tests/python/test_masks.py samples points inside and just outside each region and checks them
against :func:`rocketgram.flight`.
"""

from __future__ import annotations

from itertools import pairwise
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from rocketgram._core import FLAG_HIGH_MACH, FLAG_LOW_THRUST_TO_WEIGHT, FLAG_NO_LIFTOFF

if TYPE_CHECKING:
    from rocketgram._core import LevelLine, Nomogram, Surfaces

__all__ = ["MASKS", "Mask", "MaskRegion", "mask_regions", "sink_points", "traced"]


class Mask(NamedTuple):
    """How one kind of masked region is shown."""

    #: The ``FLAG_*`` bit of the surfaces' flags.
    bit: int
    #: Name: the ``Surfaces`` attribute of the grid mask.
    name: str
    #: CSS class of the site.
    css: str
    #: Fill colour (and the boundary line's).
    color: str
    #: matplotlib hatch pattern ("" for none).
    hatch: str
    #: Fill opacity of the PDF.
    alpha: float
    #: Legend text.
    label: str


#: The masks in drawing order (the shading and the legend entries follow it).
MASKS = (
    Mask(
        FLAG_NO_LIFTOFF,
        "no_liftoff",
        "no-liftoff",
        "#404040",
        "",
        0.35,
        "no apex: stays on the pad or sinks back before burnout",
    ),
    Mask(
        FLAG_LOW_THRUST_TO_WEIGHT,
        "low_thrust_to_weight",
        "low-tw",
        "#808080",
        "////",
        0.12,
        "liftoff thrust/weight < 5: unsafe",
    ),
    Mask(
        FLAG_HIGH_MACH,
        "high_mach",
        "high-mach",
        "#d08000",
        "\\\\\\\\",
        0.12,
        "Mach > 0.8: constant Cd not credible",
    ),
)


class MaskRegion(NamedTuple):
    """One masked region of a chart."""

    mask: Mask
    #: Closed loops, each an array ``(n_segments, 4, 2)`` of cubic control points ``(m, K)``.
    loops: list[np.ndarray]
    #: The boundary pieces drawn as lines: arrays ``(n_segments, 4, 2)`` like the loops'
    #: (the traced line, or the closed-form vertical), not the chart's border.
    boundary: list[np.ndarray]
    #: Grid points of the region known only per point (rows ``K``, columns mass), shaded as
    #: grid cells, or None: the rockets that sink back before burnout (:func:`sink_points`).
    cells: np.ndarray | None = None


def traced(nomo: Nomogram) -> bool:
    """Whether the nomogram carries its limit lines (results files of schema version 1 do
    not: their masks are only the grid flags)."""
    return nomo.heaviest_liftoff_mass_kg is not None and nomo.surfaces.max_mach is not None


class _Chart:
    """Normalised chart coordinates: 0 to 1 across the mass axis and the ``K`` axis (log10 of
    ``K`` on a log axis), and grid steps."""

    def __init__(self, s: Surfaces) -> None:
        self.log = s.k_scale == "log"
        self.m0, self.m1 = float(s.mass_kg[0]), float(s.mass_kg[-1])
        self.c0, self.c1 = self._c(float(s.k_kg_m[0])), self._c(float(s.k_kg_m[-1]))
        self.nx, self.ny = len(s.mass_kg), len(s.k_kg_m)

    def _c(self, k: float) -> float:
        return float(np.log10(k)) if self.log else k

    def to_unit(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        k = np.log10(p[..., 1]) if self.log else p[..., 1]
        return np.stack(
            [(p[..., 0] - self.m0) / (self.m1 - self.m0), (k - self.c0) / (self.c1 - self.c0)],
            axis=-1,
        )

    def to_data(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        c = self.c0 + q[..., 1] * (self.c1 - self.c0)
        return np.stack(
            [self.m0 + q[..., 0] * (self.m1 - self.m0), 10.0**c if self.log else c], axis=-1
        )


def _straight(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A straight segment as a cubic (control points at thirds)."""
    return np.stack([a, a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0, b])


#: Corners of the unit square at perimeter positions 0, 1, 2, 3 (counter-clockwise).
_CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _perimeter(q: np.ndarray) -> float:
    """Position on the border of the unit square (0 to 4, counter-clockwise from the corner
    (0, 0)) of the border point nearest ``q``."""
    u, v = float(np.clip(q[0], 0.0, 1.0)), float(np.clip(q[1], 0.0, 1.0))
    edge = int(np.argmin([v, 1.0 - u, 1.0 - v, u]))
    return (u, 1.0 + v, 3.0 - u, 4.0 - v)[edge] % 4.0


def _border_point(s: float) -> np.ndarray:
    e = int(s) % 4
    t = s - int(s)
    a, b = _CORNERS[e], _CORNERS[(e + 1) % 4]
    return np.asarray(a + t * (b - a), dtype=float)


def _border(s_a: float, s_b: float) -> list[np.ndarray]:
    """Straight segments along the border from ``s_a`` counter-clockwise to ``s_b``."""
    span = (s_b - s_a) % 4.0
    points = [_border_point(s_a)]
    corner = np.floor(s_a) + 1.0
    while corner < s_a + span:
        points.append(_CORNERS[int(corner) % 4].copy())
        corner += 1.0
    points.append(_border_point(s_b))
    return [_straight(a, b) for a, b in pairwise(points) if float(np.hypot(*(b - a))) > 1e-12]


def _bilinear(grid: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``grid`` (rows ``K``, columns mass) at fractional grid positions ``g[..., (i, j)]``."""
    ny, nx = grid.shape
    x = np.clip(g[..., 0], 0.0, nx - 1.0)
    y = np.clip(g[..., 1], 0.0, ny - 1.0)
    i = np.minimum(np.floor(x).astype(int), nx - 2)
    j = np.minimum(np.floor(y).astype(int), ny - 2)
    tx, ty = x - i, y - j
    out: np.ndarray = (
        (1 - tx) * (1 - ty) * grid[j, i]
        + tx * (1 - ty) * grid[j, i + 1]
        + (1 - tx) * ty * grid[j + 1, i]
        + tx * ty * grid[j + 1, i + 1]
    )
    return out


def _flagged_left(unit: np.ndarray, chart: _Chart, score: np.ndarray) -> bool:
    """Whether the flagged side of a piece (control points in unit coordinates) is on its
    left: ``score`` (a grid, larger toward the flagged side) a half grid step to the left of
    each segment's midpoint against a half step to the right, summed over the segments."""
    t = 0.5
    p = (
        (1 - t) ** 3 * unit[:, 0]
        + 3 * (1 - t) ** 2 * t * unit[:, 1]
        + 3 * (1 - t) * t**2 * unit[:, 2]
        + t**3 * unit[:, 3]
    )
    d = 3 * (
        (1 - t) ** 2 * (unit[:, 1] - unit[:, 0])
        + 2 * (1 - t) * t * (unit[:, 2] - unit[:, 1])
        + t**2 * (unit[:, 3] - unit[:, 2])
    )
    steps = np.array([chart.nx - 1.0, chart.ny - 1.0])
    g, dg = p * steps, d * steps  # in grid steps
    normal = np.column_stack([-dg[:, 1], dg[:, 0]])
    length = np.hypot(normal[:, 0], normal[:, 1])
    ok = length > 0
    normal = normal[ok] / length[ok, None]
    g = g[ok]
    diff = _bilinear(score, g + 0.5 * normal) - _bilinear(score, g - 0.5 * normal)
    return bool(diff.sum() > 0)


def _loops(
    pieces: list[tuple[np.ndarray, bool]], chart: _Chart, score: np.ndarray, whole: bool
) -> list[np.ndarray]:
    """Closed loops of a region (unit coordinates) from the pieces of its boundary
    ``(control points, closed)`` and the border. Each piece is turned so that the flagged
    side is on its left; an open piece's ends are joined along the border,
    counter-clockwise, to the next piece's start. Without open pieces the border itself
    bounds the region where ``whole`` (the chart is flagged away from the closed pieces)."""
    oriented = []
    for unit, closed in pieces:
        if not _flagged_left(unit, chart, score):
            unit = unit[::-1, ::-1]
        oriented.append((unit, closed))
    loops = [u for u, closed in oriented if closed]
    open_ = [u for u, closed in oriented if not closed]
    if not open_:
        if whole:
            loops.insert(0, np.stack(_border(0.0, 4.0 - 1e-15)))
        return loops
    starts = [_perimeter(u[0, 0]) for u in open_]
    ends = [_perimeter(u[-1, 3]) for u in open_]
    unused = set(range(len(open_)))
    eps = 1e-12
    while unused:
        first = min(unused)
        unused.discard(first)
        segments: list[np.ndarray] = []
        current = first
        while True:
            piece = open_[current]
            segments.extend(piece)
            end = piece[-1, 3]
            candidates = [*unused, first]
            nxt = min(candidates, key=lambda j: (starts[j] - ends[current] + eps) % 4.0)
            start = open_[nxt][0, 0]
            on_border = _border_point(ends[current])
            if float(np.hypot(*(on_border - end))) > 1e-12:
                segments.append(_straight(end, on_border))
            segments.extend(_border(ends[current], starts[nxt]))
            begin = _border_point(starts[nxt])
            if float(np.hypot(*(start - begin))) > 1e-12:
                segments.append(_straight(begin, start))
            if nxt == first:
                break
            unused.discard(nxt)
            current = nxt
        loops.append(np.stack(segments))
    return loops


def _line(nomo: Nomogram, quantity: str) -> LevelLine | None:
    return next((ln for ln in nomo.limit_lines if ln.quantity == quantity), None)


def _border_majority(mask: np.ndarray) -> bool:
    edge = np.concatenate([mask[0], mask[-1], mask[1:-1, 0], mask[1:-1, -1]])
    return bool(edge.mean() > 0.5)


def mask_regions(nomo: Nomogram) -> list[MaskRegion]:
    """The masked regions of a nomogram that carries its limit lines (:func:`traced`), in the
    order of :data:`MASKS`; a region that does not reach into the chart is left out.

    Raises ``ValueError`` for a nomogram without limit lines (schema version 1)."""
    if not traced(nomo):
        raise ValueError("the nomogram has no limit lines (a results file of schema version 1)")
    s = nomo.surfaces
    chart = _Chart(s)
    out: list[MaskRegion] = []
    heaviest = nomo.heaviest_liftoff_mass_kg
    for mask in MASKS:
        flags = np.asarray(getattr(s, mask.name), dtype=bool)
        if mask.bit == FLAG_NO_LIFTOFF:
            assert heaviest is not None
            u = (heaviest - chart.m0) / (chart.m1 - chart.m0)
            sinks = sink_points(nomo)
            cells = sinks if sinks.any() else None
            if u >= 1.0:
                if cells is not None:
                    out.append(MaskRegion(mask, [], [], cells))
                continue
            u = max(u, 0.0)
            corners = [np.array(p) for p in ((u, 1.0), (u, 0.0), (1.0, 0.0), (1.0, 1.0))]
            loop = np.stack([_straight(a, b) for a, b in zip(corners, corners[1:] + corners[:1])])
            boundary = [loop[:1]] if u > 0.0 else []
            out.append(
                MaskRegion(mask, [chart.to_data(loop)], [chart.to_data(b) for b in boundary], cells)
            )
            continue
        if mask.bit == FLAG_LOW_THRUST_TO_WEIGHT:
            line = _line(nomo, "thrust_to_weight")
            # Heavier rockets are flagged: the score grows with the mass index.
            score = np.broadcast_to(np.arange(chart.nx, dtype=float), (chart.ny, chart.nx))
        else:
            line = _line(nomo, "max_mach")
            max_mach = s.max_mach
            assert max_mach is not None
            score = np.asarray(max_mach, dtype=float)
        pieces = []
        if line is not None:
            for piece in line.pieces:
                control = np.asarray(piece.control, dtype=float)
                if len(control):
                    pieces.append((chart.to_unit(control), bool(piece.closed)))
        loops = _loops(pieces, chart, score, _border_majority(flags))
        if loops:
            out.append(
                MaskRegion(
                    mask,
                    [chart.to_data(loop) for loop in loops],
                    [chart.to_data(unit) for unit, _ in pieces],
                )
            )
    return out


def sink_points(nomo: Nomogram) -> np.ndarray:
    """Grid points flagged as not flying although lighter than the heaviest liftoff mass
    (rockets that lift off but sink back before burnout): a boolean grid like the flags. The
    traced no-liftoff region leaves them out."""
    s = nomo.surfaces
    heaviest = nomo.heaviest_liftoff_mass_kg
    if heaviest is None:
        return np.zeros(s.no_liftoff.shape, dtype=bool)
    lighter = np.asarray(s.mass_kg, dtype=float)[None, :] < heaviest
    out: np.ndarray = np.asarray(s.no_liftoff, dtype=bool) & lighter
    return out
