"""matplotlib drawings of rocketgram results (install the ``plot`` extra).

matplotlib is imported inside the functions, so ``import rocketgram`` stays light. The
functions never call ``plt.show()``; they return the Figure (or Axes) to save or show.

- :func:`nomogram`: the chart of one motor (the paper's figure 1): drag panels on the left,
  the apogee and apex-time level lines over liftoff mass and ``K`` on the right.
- :func:`flight`: height, velocity and acceleration of one flight over time.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Hashable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from rocketgram._core import standard_density
from rocketgram.masks import MASKS, Mask, MaskRegion, mask_regions, traced
from rocketgram.units import Units, units

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from rocketgram._core import (
        FlightResult,
        GuideEntry,
        LevelLine,
        Motor,
        Nomogram,
        Rocket,
    )

__all__ = ["RocketPoint", "flight", "level_line_path", "nomogram", "rocket_point"]

#: Colours of the chart: apogee lines green, apex-time lines red (as in the paper).
APOGEE_COLOR = "#1a8a2e"
APEX_TIME_COLOR = "#c8102e"
DELAY_COLOR = "#1f4e9c"
DRAG_COLOR = "#555555"
ROCKET_COLOR = "#000000"


def level_line_path(line: LevelLine) -> list[Any]:
    """The pieces of a level line as ``matplotlib.path.Path`` objects, one per piece.

    Each segment's four Bézier control points become one ``MOVETO``/``CURVE4`` run, so the
    drawn curve is exactly the spline (nothing is re-sampled). The control points are exact in
    chart coordinates (linear mass, the surfaces' ``K`` scale): use them on such axes.
    """
    from matplotlib.path import Path

    paths = []
    for piece in line.pieces:
        control = piece.control  # (n_seg, 4, 2)
        if len(control) == 0:
            continue
        vertices = np.concatenate([control[0, :1], control[:, 1:].reshape(-1, 2)])
        codes = np.full(len(vertices), Path.CURVE4, dtype=Path.code_type)
        codes[0] = Path.MOVETO
        paths.append(Path(np.asarray(vertices, dtype=float), codes))
    return paths


def _round_levels(lo: float, hi: float, count: int) -> list[float]:
    """About ``count`` round (1-2-5) values within ``[lo, hi]``, for a log-spaced family."""
    out: list[float] = []
    exp = math.floor(math.log10(lo)) - 1
    while 10.0**exp <= hi * 10:
        for mant in (1.0, 2.0, 5.0):
            v = mant * 10.0**exp
            if lo <= v <= hi:
                out.append(v)
        exp += 1
    if len(out) > count:
        step = math.ceil(len(out) / count)
        out = out[::step]
    return out


def _format_value(v: float) -> str:
    return f"{v:g}"


def _motor_title(motor: Motor) -> str:
    return f"{motor.manufacturer} {motor.designation}"


def _motor_data(motor: Motor, nomo: Nomogram, u: Units) -> str:
    """The second title line: the motor's data and how the chart was computed (plain text:
    mathtext parsing of a new string per page is the slowest part of a catalogue PDF)."""
    delays = f"delays {motor.delays_text}"
    return (
        f"class {motor.impulse_class},  total impulse {motor.total_impulse_ns:.1f} N·s,  "
        f"average thrust {motor.average_thrust_n:.1f} N,  burn time {motor.burn_time_s:.2f} s,  "
        f"propellant {u.small_mass_text(motor.propellant_mass_kg)},  "
        f"loaded {u.small_mass_text(motor.loaded_mass_kg)},  "
        f"diameter {u.diameter_text(motor.diameter_m)},  {delays}\n"
        f"site altitude {u.height_text(nomo.site_altitude_m)},  air density "
        f"{nomo.site_density_kg_m3:.4f} kg/m³,  model {nomo.model}"
    )


@dataclass(frozen=True)
class RocketPoint:
    """A rocket on one motor's chart: where it sits and what the engine says it does.

    The position is the rocket's liftoff mass (dry mass plus the motor's loaded mass) and its
    ``K = rho A Cd`` at the chart's site density; the flight is one :func:`rocketgram.flight`
    with the chart's site and model (the same numbers ``rocketgram flight`` prints for that
    rocket, ``tests/python/test_chart_rocket.py``). Plain values, so it can be handed to the
    processes that draw a catalogue PDF.
    """

    #: The rocket's name, if it has one.
    name: str | None
    #: Liftoff mass, kg, and its range from the dry-mass uncertainty (None without one).
    mass_kg: float
    mass_range_kg: tuple[float, float] | None
    #: ``K`` at the site, kg/m, and its range from the ``Cd`` uncertainty (None without one).
    k_kg_m: float
    k_range_kg_m: tuple[float, float] | None
    #: The (low-Mach) ``Cd``, its uncertainty (absolute), whether a ``Cd(Mach)`` table is flown.
    cd: float
    cd_uncertainty: float
    cd_table: bool
    #: The flight: ``"apex"``, ``"no_liftoff"`` or ``"sinks_before_burnout"``.
    flight_status: str
    apogee_m: float
    apogee_range_m: tuple[float, float] | None
    apex_time_s: float
    ideal_delay_s: float
    #: The listed delay nearest the ideal one, and ``"sold"``/``"drilled"``/``"listed"``
    #: (``"listed"`` when which is which is not known).
    nearest_delay_s: float | None
    nearest_kind: str
    #: The sold (as-shipped) delays where the guide knows them, else None.
    sold_delays_s: tuple[float, ...] | None
    #: The guide's :attr:`~rocketgram.GuideEntry.delay_origin` (``"listed"``,
    #: ``"listed_with_drilled"``, ``"drilled_here"``), None without a guide entry.
    delay_origin: str | None
    #: The guide's status (``"ok"`` or its concerns) where a guide entry was given, else the
    #: engine's warnings joined (``"ok"`` without any).
    status: str


def _flight_settings(settings: Mapping[str, Any] | None) -> dict[str, Any]:
    """The flight keywords of a record's :meth:`~rocketgram.NomogramRecord.nomogram_kwargs`
    (gravity, density override, steps): the settings the chart was computed with."""
    keys = ("g0", "gravity", "rho", "steps", "segment_steps")
    return {k: settings[k] for k in keys if settings and settings.get(k) is not None}


def rocket_point(
    nomo: Nomogram,
    rocket: Rocket,
    *,
    entry: GuideEntry | None = None,
    settings: Mapping[str, Any] | None = None,
) -> RocketPoint:
    """The rocket on the chart of ``nomo``: its position and one engine flight.

    Parameters
    ----------
    nomo : Nomogram
        The chart (its motor, site altitude, temperature offset and model are flown).
    rocket : Rocket
        The rocket (:class:`rocketgram.Rocket`, e.g. ``Rocket.from_toml("rocket.toml")``).
    entry : GuideEntry, optional
        The guide's entry of this motor and rocket: gives the sold/drilled delays and the
        status (``render --rocket`` passes it).
    settings : mapping, optional
        The record's ``nomogram_kwargs()``: gravity, density and step settings of the chart.
    """
    from rocketgram._core import flight as engine_flight

    motor = nomo.motor
    mass = rocket.liftoff_mass_kg(motor.loaded_mass_kg)
    rho = nomo.site_density_kg_m3
    table = rocket.drag_table
    f = engine_flight(
        motor,
        mass=mass,
        diameter=rocket.diameter_m,
        cd=None if table is not None else rocket.cd,
        cd_table=table,
        site_altitude=nomo.site_altitude_m,
        model=nomo.model,
        temperature_offset=nomo.temperature_offset_k,
        cd_uncertainty=rocket.cd_uncertainty or None,
        mass_uncertainty=rocket.dry_mass_uncertainty_kg or None,
        **_flight_settings(settings),
    )
    du = rocket.dry_mass_uncertainty_kg
    nearest_kind = "listed"
    nearest = f.nearest_delay_s
    sold: tuple[float, ...] | None = None
    origin: str | None = None
    status = status_text(";".join(w for w, _ in f.warnings)) or "ok"
    if entry is not None:
        status = status_text(entry.status)
        origin = entry.delay_origin
        if entry.sold_delays_s is not None:
            sold = tuple(entry.sold_delays_s)
        if entry.nearest_delay is not None:
            nearest, _, nearest_kind = entry.nearest_delay
    apogee_range = f.apogee_range_m
    return RocketPoint(
        name=rocket.name,
        mass_kg=mass,
        mass_range_kg=(mass - du, mass + du) if du > 0 else None,
        k_kg_m=rocket.k_kg_m(rho),
        k_range_kg_m=rocket.k_range_kg_m(rho) if rocket.cd_uncertainty > 0 else None,
        cd=rocket.cd,
        cd_uncertainty=rocket.cd_uncertainty,
        cd_table=table is not None,
        flight_status=f.status,
        apogee_m=f.h_s,
        apogee_range_m=(apogee_range[0], apogee_range[1]) if apogee_range else None,
        apex_time_s=f.t_s,
        ideal_delay_s=f.ideal_delay_s,
        nearest_delay_s=nearest,
        nearest_kind=nearest_kind,
        sold_delays_s=sold,
        delay_origin=origin,
        status=status,
    )


def status_text(status: str) -> str:
    """A guide status for reading (``"low_thrust_to_weight;slow_off_rail"`` is
    ``"low thrust to weight, slow off rail"``)."""
    return status.replace("_", " ").replace(";", ", ")


def _readout(point: RocketPoint, u: Units) -> str:
    """The text beside the rocket's marker."""
    name = point.name or "the rocket"
    cd = f"Cd {point.cd:.3g}" + (f" ± {point.cd_uncertainty:.2g}" if point.cd_uncertainty else "")
    if point.cd_table:
        cd += " (low Mach; Cd(Mach) table flown)"
    lines = [f"{name}: {u.mass_text(point.mass_kg)} at liftoff, K {point.k_kg_m:.4g} kg/m, {cd}"]
    if point.flight_status != "apex":
        lines.append(f"no flight: {point.flight_status.replace('_', ' ')}")
        return "\n".join(lines)
    apogee = f"apogee {u.height_text(point.apogee_m)}"
    if point.apogee_range_m is not None:
        lo, hi = point.apogee_range_m
        apogee += f" ({u.h(lo):.0f} to {u.h(hi):.0f})"
    lines.append(f"{apogee},  time to apogee {point.apex_time_s:.1f} s")
    delay = f"ideal delay {point.ideal_delay_s:.1f} s"
    if point.nearest_delay_s is not None:
        kind = "" if point.nearest_kind == "listed" else f" {point.nearest_kind}"
        delay += f",  nearest{kind} {point.nearest_delay_s:g} s"
    lines.append(delay)
    lines.append(f"status: {point.status}")
    return "\n".join(lines)


#: Label font size, pt: legible on an A4 print.
LABEL_SIZE = 7.0


@functools.lru_cache(maxsize=4096)
def _text_size_pt(text: str, size: float) -> tuple[float, float]:
    """Width and height of a one-line label in the default font, pt (the same few hundred
    labels recur on every page of a catalogue)."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import text_to_path

    w, h, _ = text_to_path.get_text_width_height_descent(
        text, FontProperties(size=size), ismath=False
    )
    return float(w), float(h)


@functools.lru_cache(maxsize=16)
def _unit_box(nu: int, nv: int, grow: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample offsets filling a unit box (``nu`` across, ``nv`` up, scaled by ``grow``),
    centred on 0, in the order of :meth:`_Labels._box_points`."""
    mu, mv = np.meshgrid(np.linspace(-0.5, 0.5, nu) * grow, np.linspace(-0.5, 0.5, nv) * grow)
    return mu.ravel(), mv.ravel()


class _Labels:
    """Places one label on each level line where it covers neither another line nor a label.

    The main panel is rasterised into cells of a few pixels: a count of line samples per cell
    (every drawn curve, sampled densely from its Bézier segments) and a mask of cells taken
    by labels. Each candidate position along a line (its own samples, away from the edges)
    gets an upright label box rotated to the local tangent; the cost counts the cells it
    would hide of other lines and of placed labels. The cheapest candidate wins; among equal
    ones, the one farthest from the labels already placed. The most constrained lines (the
    fewest candidates) are labelled first.
    """

    CELL = 3.0  # px at the figure's dpi

    def __init__(self, ax: Axes) -> None:
        self.ax = ax
        self.px_per_pt = ax.figure.dpi / 72.0
        bbox = ax.get_window_extent()
        self.x0, self.y0 = float(bbox.x0), float(bbox.y0)
        self.nx = max(int(bbox.width / self.CELL) + 1, 1)
        self.ny = max(int(bbox.height / self.CELL) + 1, 1)
        self.width, self.height = float(bbox.width), float(bbox.height)
        self.lines = np.zeros((self.ny, self.nx), dtype=np.float32)
        self.taken = np.zeros((self.ny, self.nx), dtype=bool)
        self.pending: list[tuple[Any, np.ndarray, str, str, str]] = []
        #: The artists of the level lines and labels (see :class:`_Reuse`).
        self.reuse = _Reuse(ax)
        self.placed: list[tuple[float, float]] = []

    def _cells(self, px: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        i = np.floor((px[..., 0] - self.x0) / self.CELL).astype(int)
        j = np.floor((px[..., 1] - self.y0) / self.CELL).astype(int)
        ok = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        return np.clip(i, 0, self.nx - 1), np.clip(j, 0, self.ny - 1), ok

    def _count(self, px: np.ndarray, weight: float = 1.0) -> None:
        """Adds ``weight`` to each cell the curve through ``px`` passes: one count per cell,
        however densely it is sampled there (an in-place add through repeated indices adds
        once to each)."""
        if len(px):
            i, j, ok = self._cells(px)
            self.lines.ravel()[j[ok] * self.nx + i[ok]] += np.float32(weight)

    def samples(self, line: LevelLine) -> np.ndarray:
        """Display-space points along the line's Bézier segments, about 1 px apart."""
        chunks = []
        to_px = self.ax.transData.transform
        for piece in line.pieces:
            control = np.asarray(piece.control, dtype=float)
            if len(control) == 0:
                continue
            cpx = to_px(control.reshape(-1, 2)).reshape(-1, 4, 2)
            polygon = np.linalg.norm(np.diff(cpx, axis=1), axis=2).sum(axis=1)
            n = int(min(max(polygon.max(), 4.0), 400.0))
            t = np.linspace(0.0, 1.0, n)[:, None, None]
            b = (
                (1 - t) ** 3 * cpx[None, :, 0]
                + 3 * (1 - t) ** 2 * t * cpx[None, :, 1]
                + 3 * (1 - t) * t**2 * cpx[None, :, 2]
                + t**3 * cpx[None, :, 3]
            )  # (n, n_seg, 2)
            chunks.append(b.transpose(1, 0, 2).reshape(-1, 2))
        return np.concatenate(chunks) if chunks else np.zeros((0, 2))

    def obstacle(self, line: LevelLine, weight: float = 1.0) -> np.ndarray:
        """Adds a drawn curve that labels should not cover; returns its samples."""
        px = self.samples(line)
        self._count(px, weight)
        return px

    def curve(self, px: np.ndarray, weight: float = 1.0) -> None:
        """Adds an obstacle given by display points (dense enough to be continuous)."""
        if len(px) > 1:
            d = np.linalg.norm(np.diff(px, axis=0), axis=1)
            n = np.maximum(np.ceil(d).astype(int), 1)
            t = np.concatenate([np.linspace(0, 1, k, endpoint=False) for k in n])
            seg = np.repeat(np.arange(len(n)), n)
            px = px[seg] + (px[seg + 1] - px[seg]) * t[:, None]
        self._count(px, weight)

    def add(self, line: LevelLine, color: str, text: str, gid: str, px: np.ndarray) -> None:
        """Queues a label for ``line`` (whose samples ``px`` are already obstacles)."""
        if len(px) > 1:
            self.pending.append((line, px, color, text, gid))

    def _box(self, text: str, size: float) -> tuple[float, float]:
        w, h = _text_size_pt(text, size)
        pad = 1.5 * self.px_per_pt
        return w * self.px_per_pt + 2 * pad, h * self.px_per_pt + 2 * pad

    #: Label variants tried in order while the best so far still collides: font size (pt),
    #: whether the label follows the line (else horizontal), offset across the line (in
    #: label heights; a label beside its line where none fits on it), and whether centres
    #: are pulled inside the panel (for lines too short to hold a label).
    VARIANTS = (
        (LABEL_SIZE, True, 0.0, False),
        (LABEL_SIZE, False, 0.0, False),
        (6.0, True, 0.0, False),
        (6.0, False, 0.0, False),
        (5.5, True, 0.0, False),
        (5.5, True, 0.9, False),
        (5.5, True, -0.9, False),
        (5.5, False, 0.0, True),
        (5.5, False, 1.0, True),
        (5.5, False, -1.0, True),
    )

    def _candidates(self, px: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres along a line (every few px) and the tangent angle there, kept upright."""
        step = max(int(len(px) / 160), 1)
        idx = np.arange(2, len(px) - 2, step)
        if len(idx) == 0:
            idx = np.arange(len(px))
        lo = np.clip(idx - 4, 0, len(px) - 1)
        hi = np.clip(idx + 4, 0, len(px) - 1)
        tangent = px[hi] - px[lo]
        angle = np.arctan2(tangent[:, 1], tangent[:, 0])
        angle = np.where(angle > math.pi / 2, angle - math.pi, angle)
        angle = np.where(angle < -math.pi / 2, angle + math.pi, angle)
        return px[idx], angle

    def _inside(self, centre: np.ndarray, angle: np.ndarray, w: float, h: float) -> np.ndarray:
        """Whether the whole rotated box stays inside the panel."""
        half_x = 0.5 * (np.abs(np.cos(angle)) * w + np.abs(np.sin(angle)) * h)
        half_y = 0.5 * (np.abs(np.sin(angle)) * w + np.abs(np.cos(angle)) * h)
        u = centre[:, 0] - self.x0
        v = centre[:, 1] - self.y0
        inside: np.ndarray = (
            (u - half_x > 2)
            & (u + half_x < self.width - 2)
            & (v - half_y > 2)
            & (v + half_y < self.height - 2)
        )
        return inside

    def _box_cells(
        self, c: np.ndarray, a: np.ndarray, w: float, h: float, nu: int, nv: int, grow: float
    ) -> np.ndarray:
        """The cells of :meth:`_box_points` as flat indices into the grids with a border of
        one cell (``(ny + 2, nx + 2)``), points off the grid on the border: shape
        ``(n_boxes, nu * nv)``. The same arithmetic as ``_cells(_box_points(...))`` for each
        point: the box is a lattice, so the terms along its width (``c + u w cos``) are
        computed once per column and those along its height once per row; the flat index is
        computed in floating point, where sums of whole numbers below ``2**53`` are exact."""
        gu, gv = _unit_box(nu, nv, grow)
        u, v = gu[:nu] * w, gv[::nu] * h
        cos, sin = np.cos(a)[:, None], np.sin(a)[:, None]
        n = len(c)
        # x = c_x + u w cos - v h sin and y = c_y + u w sin + v h cos, in that order.
        x = np.subtract((c[:, 0:1] + u * cos)[:, None, :], (v * sin)[:, :, None])
        y = np.add((c[:, 1:2] + u * sin)[:, None, :], (v * cos)[:, :, None])
        for t, origin, top in ((x, self.x0, self.nx), (y, self.y0, self.ny)):
            t -= origin
            t /= self.CELL
            np.floor(t, out=t)
            np.clip(t, -1, top, out=t)
            t += 1
        y *= self.nx + 2
        y += x
        cells: np.ndarray = y.reshape(n, nu * nv).astype(np.intp)
        return cells

    @staticmethod
    def _box_points(
        c: np.ndarray, a: np.ndarray, w: float, h: float, nu: int, nv: int, grow: float = 1.0
    ) -> np.ndarray:
        """Points filling rotated boxes: shape ``(n_boxes, nu * nv, 2)``."""
        gu, gv = _unit_box(nu, nv, grow)
        cos, sin = np.cos(a)[:, None], np.sin(a)[:, None]
        return np.stack(
            [
                c[:, 0:1] + gu * w * cos - gv * h * sin,
                c[:, 1:2] + gu * w * sin + gv * h * cos,
            ],
            axis=-1,
        )

    def place_all(self) -> None:
        """Places every queued label (the most constrained line first), then drops the
        artists of the previous nomogram not reused (:meth:`_Reuse.finish`)."""
        jobs = []
        for line, px, color, text, gid in self.pending:
            centre, angle = self._candidates(px)
            w, h = self._box(text, LABEL_SIZE)
            n_inside = int(self._inside(centre, angle, w, h).sum())
            jobs.append((n_inside, px, centre, angle, color, text, gid))
        jobs.sort(key=lambda j: j[0])
        # The grids with a border of empty cells: box samples off the panel read zeros
        # there (as the masked samples of :meth:`_cells` would count).
        taken = np.zeros((self.ny + 2, self.nx + 2), dtype=bool)
        taken[1:-1, 1:-1] = self.taken
        lines = np.zeros((self.ny + 2, self.nx + 2), dtype=np.float32)
        lines[1:-1, 1:-1] = self.lines
        # The other lines of a label's line: the counts less one (floored at 0) in the cells
        # its own samples pass, changed only in those cells and restored after the label.
        other_lines = lines.copy()
        other_flat, lines_flat, taken_flat = other_lines.ravel(), lines.ravel(), taken.ravel()
        to_data = self.ax.transData.inverted()
        for _, px, centre, angle, color, text, gid in jobs:
            oi, oj, ook = self._cells(px)
            own = (oj[ook] + 1) * (self.nx + 2) + (oi[ook] + 1)
            other_flat[own] = np.maximum(lines_flat[own] - np.float32(1.0), 0.0)
            best: tuple[float, Any] | None = None
            for rank, (size, follow, offset, clamp) in enumerate(self.VARIANTS):
                if (offset or clamp) and best is not None and best[0] < 1000.0:
                    break  # off-line labels only where every on-line one hides a label
                if best is not None and best[0] <= 3.0 * rank:
                    break  # costs are >= 0: no later variant can win against this one
                w, h = self._box(text, size)
                a = angle if follow else np.zeros_like(angle)
                c = centre
                if offset:
                    # Across the label's own direction (its "up").
                    c = c + offset * h * np.column_stack([-np.sin(a), np.cos(a)])
                if clamp:
                    lo = np.array([self.x0 + w / 2 + 3, self.y0 + h / 2 + 3])
                    hi = np.array(
                        [self.x0 + self.width - w / 2 - 3, self.y0 + self.height - h / 2 - 3]
                    )
                    c = np.clip(c, lo, np.maximum(lo, hi))
                inside = self._inside(c, a, w, h)
                if not inside.any():
                    continue
                c, a = c[inside], a[inside]
                # A slightly larger box than drawn, sampled finer than a cell along its edges,
                # so rotated corners cannot slip between samples into a placed label.
                cells = self._box_cells(c, a, w, h, 13, 4, 1.15)
                # Covering a label is all but forbidden; hiding bits of other lines is not.
                cost = other_flat[cells].sum(axis=1) + 1000.0 * taken_flat[cells].sum(axis=1)
                if self.placed:
                    p = np.asarray(self.placed)
                    dist = np.min(
                        np.hypot(c[:, None, 0] - p[None, :, 0], c[:, None, 1] - p[None, :, 1]),
                        axis=1,
                    )
                else:
                    dist = np.full(len(c), 1e3)
                # Smaller, unrotated or offset labels only where the preferred one collides.
                score = cost - np.minimum(dist, 200.0) / 100.0
                k = int(np.argmin(score))
                # Later variants must save more than a few covered cells to win.
                effective = float(cost[k]) + 3.0 * rank
                if best is None or effective < best[0]:
                    best = (effective, (c[k], float(a[k]), w, h, size))
                if cost[k] == 0.0:
                    break
            if best is None:
                # Not even a clamped label fits (a panel smaller than a label).
                mid = len(centre) // 2
                w, h = self._box(text, LABEL_SIZE)
                best = (0.0, (centre[mid], float(angle[mid]), w, h, LABEL_SIZE))
            ck, ca, w, h, size = best[1]
            mark = self._box_points(ck[None, :], np.array([ca]), w, h, 17, 5, grow=1.25)[0]
            mi, mj, mok = self._cells(mark)
            self.taken[mj[mok], mi[mok]] = True
            taken[mj[mok] + 1, mi[mok] + 1] = True
            self.placed.append((float(ck[0]), float(ck[1])))
            other_flat[own] = lines_flat[own]
            x, y = to_data.transform(ck)
            self.reuse.label(float(x), float(y), text, color, size, math.degrees(ca), gid)
        self.reuse.finish()


class _Reuse:
    """The level lines' and labels' artists of the axes' previous nomogram (hidden by
    :func:`_empty`), set to a new nomogram's values and reused in order: creating a patch or
    a text with its box and its clip to the panel is most of the cost of drawing one. New
    ones are added after them and unused ones removed (:meth:`finish`). Each kind has a
    z-order of its own (level lines 4, labels 6), so its drawing order is the order of the
    calls, as if every artist were new: the page's PDF is byte for byte that of a new figure
    (``test_render.py::test_a_reused_figure_draws_what_a_new_one_draws``)."""

    #: Attributes of the axes holding each kind's artists, in order.
    KINDS = ("_rocketgram_level_paths", "_rocketgram_labels")

    def __init__(self, ax: Axes) -> None:
        self.ax = ax
        self.old = {k: [a for a in getattr(ax, k, ()) if a.axes is ax] for k in self.KINDS}
        self.used: dict[str, list[Any]] = {k: [] for k in self.KINDS}

    def _next(self, kind: str) -> Any:
        old, used = self.old[kind], self.used[kind]
        return old[len(used)] if len(used) < len(old) else None

    def path(self, path: Any, color: str, linewidth: float, linestyle: str, gid: str) -> None:
        """A level line's path (``PathPatch``, unfilled, z-order 4)."""
        from matplotlib.patches import PathPatch

        patch = self._next(self.KINDS[0])
        if patch is not None:
            patch.set_path(path)
            patch.set_edgecolor(color)
            patch.set_linestyle(linestyle)
            patch.set_linewidth(linewidth)
            patch.set_gid(gid)
            patch.set_visible(True)
        else:
            patch = PathPatch(
                path,
                fill=False,
                edgecolor=color,
                linewidth=linewidth,
                linestyle=linestyle,
                gid=gid,
                zorder=4,
            )
            # add_artist, not add_patch: the limits are set, and add_patch's data-limit
            # update (Bézier extrema of every segment) costs more than the drawing.
            self.ax.add_artist(patch)
        self.used[self.KINDS[0]].append(patch)

    def label(
        self, x: float, y: float, text: str, color: str, size: float, rotation: float, gid: str
    ) -> None:
        """A level label: centred on ``(x, y)`` (data), rotated, in a white box, z-order 6."""
        t = self._next(self.KINDS[1])
        if t is not None:
            t.set_position((x, y))
            t.set_text(text)
            t.set_color(color)
            t.set_fontsize(size)
            t.set_rotation(rotation)
            t.set_gid(gid)
            t.set_visible(True)
        else:
            t = _label_text()(
                x,
                y,
                text,
                color=color,
                fontsize=size,
                rotation=rotation,
                rotation_mode="anchor",
                ha="center",
                va="center",
                gid=gid,
                bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.85},
                zorder=6,
                clip_on=True,
                transform=self.ax.transData,
            )
            self.ax.add_artist(t)  # clipped to the panel, as Axes.text clips
        self.used[self.KINDS[1]].append(t)

    def finish(self) -> None:
        """Removes the old artists not reused; the axes keep the used ones for the next."""
        for kind in self.KINDS:
            for a in self.old[kind][len(self.used[kind]) :]:
                a.remove()
            setattr(self.ax, kind, self.used[kind])


@functools.lru_cache(maxsize=1)
def _label_text() -> Any:
    """The level labels' text class (made on first use: matplotlib is imported only when
    drawing): a ``Text`` that lays itself out once per draw, where ``Text.draw`` with a box
    lays out twice (for the box, then for the glyphs) with nothing changed in between."""
    from matplotlib.text import Text

    class LabelText(Text):
        _drawing = False
        _layout: Any = None

        def draw(self, renderer: Any) -> None:
            self._drawing, self._layout = True, None
            try:
                super().draw(renderer)
            finally:
                self._drawing, self._layout = False, None

        def _get_layout(self, renderer: Any, *args: Any, **kwargs: Any) -> Any:
            # Text._get_layout is private (not in matplotlib's type stubs).
            layout = super()._get_layout  # type: ignore[misc]
            if not self._drawing or args or kwargs:
                return layout(renderer, *args, **kwargs)
            if self._layout is None or self._layout[0] is not renderer:
                self._layout = (renderer, layout(renderer))
            return self._layout[1]

    return LabelText


#: Opacity of the delay bands' shading.
_BAND_ALPHA = 0.07


def _shaded_delays(nomo: Nomogram, point: RocketPoint | None) -> frozenset[float]:
    """The delays whose bands are shaded.

    With a rocket that reaches apogee: its candidate delays, those whose band holds its ideal
    delay (ejection within the tolerance of apogee), else the nearest one. Without: every
    delay when the bands are apart; when neighbouring bands touch or overlap (AeroTech's
    drilled delays 2 s apart with ±1 s bands tile the chart), every other delay, so that each
    shaded stripe is one delay's band.
    """
    delays = sorted(d.delay_s for d in nomo.delay_lines)
    if not delays:
        return frozenset()
    tol = {d.delay_s: d.tolerance_s for d in nomo.delay_lines}
    if point is not None and point.flight_status == "apex":
        ideal = point.ideal_delay_s
        near = [d for d in delays if abs(d - ideal) <= tol[d]]
        return frozenset(near or [min(delays, key=lambda d: abs(d - ideal))])
    if _bands_touch(nomo):
        return frozenset(delays[::2])
    return frozenset(delays)


def _bands_touch(nomo: Nomogram) -> bool:
    """Whether two neighbouring delays' bands touch or overlap."""
    lines = sorted(nomo.delay_lines, key=lambda d: d.delay_s)
    return any(
        b.delay_s - a.delay_s <= a.tolerance_s + b.tolerance_s + 1e-9
        for a, b in itertools.pairwise(lines)
    )


def _mark_rocket(ax: Axes, point: RocketPoint, u: Units, labels: _Labels) -> None:
    """The rocket's marker, its ``K`` segment (``Cd`` uncertainty) or box (with a dry-mass
    uncertainty), and the readout beside it; all obstacles for the level labels."""
    from matplotlib.patches import Rectangle

    m, k = point.mass_kg, point.k_kg_m
    k_lo, k_hi = point.k_range_kg_m or (k, k)
    if point.mass_range_kg is not None:
        m_lo, m_hi = point.mass_range_kg
        ax.add_artist(
            Rectangle(
                (m_lo, k_lo),
                m_hi - m_lo,
                k_hi - k_lo,
                fill=False,
                edgecolor=ROCKET_COLOR,
                linewidth=1.0,
                zorder=7,
                gid="rocket:box",
            )
        )
        corners = np.array([[m_lo, k_lo], [m_hi, k_lo], [m_hi, k_hi], [m_lo, k_hi], [m_lo, k_lo]])
        labels.curve(ax.transData.transform(corners), 3.0)
    if point.k_range_kg_m is not None:
        ax.plot(
            [m, m],
            [k_lo, k_hi],
            color=ROCKET_COLOR,
            linewidth=2.0,
            zorder=7,
            solid_capstyle="butt",
            gid="rocket:cd_range",
        )
        for kk in (k_lo, k_hi):
            ax.plot([m], [kk], marker="_", markersize=9, color=ROCKET_COLOR, zorder=7)
        labels.curve(ax.transData.transform(np.array([[m, k_lo], [m, k_hi]])), 3.0)
    ax.plot(
        [m],
        [k],
        marker="o",
        markersize=7,
        markerfacecolor="white",
        markeredgecolor=ROCKET_COLOR,
        markeredgewidth=1.6,
        zorder=8,
        gid="rocket:point",
    )
    text = _readout(point, u)
    (x_lo, x_hi), (y_lo, y_hi) = ax.get_xlim(), ax.get_ylim()
    bbox = ax.get_window_extent()
    box_style = {
        "boxstyle": "round,pad=0.3",
        "fc": "white",
        "ec": ROCKET_COLOR,
        "lw": 0.6,
        "alpha": 0.92,
    }
    if not (x_lo <= m <= x_hi and y_lo <= k <= y_hi):
        # Off the chart: the readout in the panel's upper right corner, saying so.
        text += "\n(the rocket lies outside this chart)"
        px, py = bbox.x1 - 6, bbox.y1 - 6
        right, up = False, False
        off = (0.0, 0.0)
        ax.annotate(
            text,
            (1.0, 1.0),
            xytext=(-6, -6),
            xycoords="axes fraction",
            textcoords="offset points",
            fontsize=7,
            color=ROCKET_COLOR,
            ha="right",
            va="top",
            multialignment="left",
            zorder=9,
            bbox=box_style,
            gid="rocket:readout",
        )
    else:
        # The readout goes into the quarter of the panel opposite the marker, near it.
        px, py = ax.transData.transform((m, k))
        right = px < bbox.x0 + 0.5 * bbox.width
        up = py < bbox.y0 + 0.5 * bbox.height
        off = (14 if right else -14, 14 if up else -14)
        ax.annotate(
            text,
            (m, k),
            xytext=off,
            textcoords="offset points",
            fontsize=7,
            color=ROCKET_COLOR,
            ha="left" if right else "right",
            va="bottom" if up else "top",
            multialignment="left",
            zorder=9,
            bbox=box_style,
            arrowprops={"arrowstyle": "-", "color": ROCKET_COLOR, "lw": 0.6},
            gid="rocket:readout",
            annotation_clip=False,
        )
    # Keep the level labels off the readout box: mark its cells as taken.
    widths = [_text_size_pt(line, 7.0) for line in text.splitlines()]
    w = (max(wd for wd, _ in widths) + 8) * labels.px_per_pt
    h = (len(widths) * 7.0 * 1.2 + 8) * labels.px_per_pt
    x0 = px + off[0] * labels.px_per_pt - (0 if right else w)
    y0 = py + off[1] * labels.px_per_pt - (0 if up else h)
    xs = np.linspace(x0, x0 + w, max(int(w / labels.CELL) + 2, 2))
    ys = np.linspace(y0, y0 + h, max(int(h / labels.CELL) + 2, 2))
    gx, gy = np.meshgrid(xs, ys)
    i, j, ok = labels._cells(np.stack([gx.ravel(), gy.ravel()], axis=-1))
    labels.taken[j[ok], i[ok]] = True


def _scaled_axis(axis: Any, factor: float) -> None:
    """Round ticks in another unit on an axis whose data are SI (``shown = si * factor``):
    the data and the level lines' control points stay exact."""
    from matplotlib.ticker import FuncFormatter, Locator, MaxNLocator

    inner = MaxNLocator(nbins="auto", steps=[1, 2, 2.5, 5, 10])

    class Scaled(Locator):
        def __call__(self) -> Any:
            assert self.axis is not None
            lo, hi = self.axis.get_view_interval()
            return self.tick_values(lo, hi)

        def tick_values(self, vmin: float, vmax: float) -> Any:
            inner.set_axis(self.axis)
            return np.asarray(inner.tick_values(vmin * factor, vmax * factor)) / factor

    axis.set_major_locator(Scaled())
    axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v * factor:.6g}"))


def _default_axis(axis: Any) -> None:
    """matplotlib's default ticks on a linear axis (a reused figure may hold scaled ones)."""
    from matplotlib.ticker import AutoLocator, ScalarFormatter

    if not isinstance(axis.get_major_locator(), AutoLocator):
        axis.set_major_locator(AutoLocator())
        axis.set_major_formatter(ScalarFormatter())


def _draw_lines(
    ax: Axes,
    lines: Sequence[LevelLine],
    *,
    color: str,
    labels: _Labels,
    text: Any = None,
    linewidth: float = 1.1,
    linestyle: str = "-",
    weight: float = 1.0,
) -> int:
    """Draws level lines exactly from their control points on ``ax`` (the axes of
    ``labels``, whose :class:`_Reuse` makes the patches) and queues their labels
    (``text(line)``, none if ``text`` is None); returns the number of paths."""
    count = 0
    for line in lines:
        for path in level_line_path(line):
            labels.reuse.path(
                path, color, linewidth, linestyle, f"level:{line.quantity}:{line.target:g}"
            )
            count += 1
        px = labels.obstacle(line, weight)
        if text is not None:
            labels.add(line, color, text(line), f"label:{line.quantity}:{line.target:g}", px)
    return count


def _flag_regions(nomo: Nomogram) -> list[tuple[Mask, Any]]:
    """The invalid regions present in the nomogram, in the order of :data:`MASKS` (the
    shading and its legend entries both follow this list): ``(mask, region)`` with a
    :class:`~rocketgram.masks.MaskRegion` bounded by the traced limit lines, or, for a
    results file without them (schema version 1), the grid mask of the flag."""
    if traced(nomo):
        return [(r.mask, r) for r in mask_regions(nomo)]
    s = nomo.surfaces
    grids = [(m, np.asarray(getattr(s, m.name), dtype=bool)) for m in MASKS]
    return [(m, g) for m, g in grids if g.any()]


def _bezier_path(segments: Any, *, closed: bool) -> Any:
    """Cubic segments ``(n, 4, 2)`` as one ``MOVETO``/``CURVE4`` path (closed: ending in
    ``CLOSEPOLY``)."""
    from matplotlib.path import Path

    vertices = [segments[0, 0], *segments[:, 1:].reshape(-1, 2)]
    codes = [Path.MOVETO] + [Path.CURVE4] * (3 * len(segments))
    if closed:
        vertices.append(segments[0, 0])
        codes.append(Path.CLOSEPOLY)
    return Path(np.asarray(vertices, dtype=float), codes)


#: Width of a masked region's boundary line, pt.
MASK_EDGE_WIDTH = 0.6


def _shade_flags(ax: Axes, nomo: Nomogram, regions: list[tuple[Mask, Any]] | None = None) -> None:
    """Shades the invalid regions (:func:`_flag_regions`): each traced region as one path of
    its loops (Bézier pieces of the limit lines joined along the chart's border, drawn
    exactly, in data coordinates like the level lines) with its boundary line drawn thin;
    what is known only per grid point (old results files; rockets that lift off but sink back
    before burnout, :attr:`~rocketgram.masks.MaskRegion.cells`) as ``contourf`` cells."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    s = nomo.surfaces

    def cells(grid: Any, mask: Mask) -> None:
        ax.contourf(
            s.mass_kg,
            s.k_kg_m,
            grid.astype(float),
            levels=[0.5, 1.5],
            colors=[mask.color],
            alpha=mask.alpha,
            hatches=[mask.hatch or None],
            zorder=1,
        )

    for mask, region in _flag_regions(nomo) if regions is None else regions:
        if not isinstance(region, MaskRegion):
            cells(region, mask)
            continue
        if region.cells is not None:
            cells(region.cells, mask)
        if not region.loops:
            continue
        path = Path.make_compound_path(*[_bezier_path(loop, closed=True) for loop in region.loops])
        patch = PathPatch(
            path,
            facecolor=mask.color,
            edgecolor="none",
            alpha=mask.alpha,
            hatch=mask.hatch or None,
            zorder=1,
            gid=f"mask:{mask.name}",
        )
        # The hatch as contourf draws it: black at the fill's opacity (matplotlib before 3.10
        # has no per-patch hatch colour: its rcParams hatch colour is used there).
        if hasattr(patch, "set_hatchcolor"):
            patch.set_hatchcolor((0.0, 0.0, 0.0, mask.alpha))
        # add_artist, not add_patch: as the level lines (no data-limit update).
        ax.add_artist(patch)
        for piece in region.boundary:
            ax.add_artist(
                PathPatch(
                    _bezier_path(piece, closed=False),
                    fill=False,
                    edgecolor=mask.color,
                    linewidth=MASK_EDGE_WIDTH,
                    zorder=1.2,
                    gid=f"mask-edge:{mask.name}",
                )
            )


#: One legend entry: ``("line" | "patch", keyword arguments as sorted pairs)``, hashable so
#: that equal legends are recognised (see :func:`_stamp_keys`).
_LegendEntry = tuple[str, tuple[tuple[str, Any], ...]]


def _entry(kind: str, **kw: Any) -> _LegendEntry:
    return (kind, tuple(sorted(kw.items())))


def _legend_spec(
    nomo: Nomogram,
    point: RocketPoint | None = None,
    unit_system: str = "metric",
    regions: list[tuple[Mask, Any]] | None = None,
) -> tuple[_LegendEntry, ...]:
    """The legend of a nomogram: the line families, the delay lines and their bands (if the
    motor has delays; which bands are shaded, :func:`_shaded_delays`), each shaded region
    present (``regions``: :func:`_flag_regions` of ``nomo``, if already made), the best-mass
    curves present, the rocket's marker."""
    u = units(unit_system)
    entries = [
        _entry("line", color=APOGEE_COLOR, label=f"apogee above the site ({u.height[1]})"),
        _entry("line", color=APEX_TIME_COLOR, label="time to apogee from ignition (s)"),
    ]
    if nomo.delay_lines:
        tolerance = nomo.delay_lines[0].tolerance_s
        sold = point.sold_delays_s if point is not None else None
        drilled = sold is not None and any(d.delay_s not in sold for d in nomo.delay_lines)
        origin = point.delay_origin if point is not None else None
        if sold is not None:
            what = "sold delay"
        elif origin == "listed":
            what = "delay (all sold)"
        elif origin is not None:
            what = "delay, sold or drilled (not known)"
        else:
            what = "listed delay (may be drilled)"
        entries.append(
            _entry("line", color=DELAY_COLOR, linestyle="--", label=f"{what}: ejection at apogee")
        )
        if drilled:
            entries.append(
                _entry(
                    "line",
                    color=DELAY_COLOR,
                    linestyle="-.",
                    linewidth=0.9,
                    label="drilled delay (AeroTech's drilling tool)",
                )
            )
        if point is not None and point.flight_status == "apex":
            which = "the rocket's candidate delays"
        elif _bands_touch(nomo):
            which = "every other delay"
        else:
            which = "each delay"
        entries.append(
            _entry(
                "patch",
                facecolor=DELAY_COLOR,
                alpha=0.2,
                edgecolor=DELAY_COLOR,
                linestyle=":",
                label=f"±{tolerance:g} s band (ejection near apogee): {which}",
            )
        )
    for mask, _region in _flag_regions(nomo) if regions is None else regions:
        entries.append(
            _entry(
                "patch",
                facecolor=mask.color,
                alpha=max(mask.alpha, 0.3),
                hatch=mask.hatch,
                label=mask.label,
            )
        )
    for best, color, label in _best_mass_curves(nomo):
        if len(best) > 1:
            entries.append(_entry("line", color=color, linestyle="-.", linewidth=1.6, label=label))
    if point is not None:
        seg = " (bar: K over Cd ±)" if point.k_range_kg_m is not None else ""
        entries.append(
            _entry(
                "line",
                color=ROCKET_COLOR,
                marker="o",
                markerfacecolor="white",
                linestyle="-" if seg else "none",
                linewidth=2.0,
                label=f"the rocket on this motor{seg}",
            )
        )
    return tuple(entries)


def _best_mass_curves(nomo: Nomogram) -> list[tuple[Any, str, str]]:
    return [
        (nomo.best_mass_apogee, APOGEE_COLOR, "mass of the highest apogee, per K"),
        (nomo.best_mass_apex_time, APEX_TIME_COLOR, "mass of the longest time to apogee, per K"),
    ]


def _legend(fig: Figure, spec: tuple[_LegendEntry, ...]) -> None:
    """The legend above the main panel, from :func:`_legend_spec`."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Line2D([], [], **dict(kw)) if kind == "line" else Patch(**dict(kw)) for kind, kw in spec
    ]
    fig.legend(
        handles=handles,
        loc="lower left",
        bbox_to_anchor=(_MAIN[0], _MAIN[1] + _MAIN[3] + 0.058, _MAIN[2], 0.09),
        mode="expand",
        ncol=2,
        fontsize=7,
        frameon=False,
        handlelength=2.4,
        borderaxespad=0.0,
    )


def _k_axis(axis: Any) -> None:
    """Log ``K`` axis: round 1-2-5 ticks as plain decimals (no 10^n mathtext)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:.6g}"))
    # No minor ticks: with the 1-2-5 grid they add nothing but drawing time.
    axis.set_minor_locator(NullLocator())
    axis.set_minor_formatter(NullFormatter())


#: Grid lines of the main panel: width and opacity (the colour is matplotlib's grid colour).
_GRID = {"linewidth": 0.35, "alpha": 0.5}


def _k_grid(ax: Axes) -> None:
    """The main panel's horizontal grid lines at the major ``K`` ticks, as one line artist
    drawn like matplotlib's grid lines (same colour, width, opacity, z-order, clipping):
    the grid is part of the page while the ``K`` axis belongs to the frame (:func:`_layer`)."""
    import matplotlib
    from matplotlib.lines import Line2D

    axis = ax.yaxis
    scale = axis.get_transform()
    lo, hi = sorted(scale.transform(np.asarray(ax.get_ylim(), dtype=float)))
    tol = 1e-10 * (hi - lo)  # matplotlib keeps ticks within this of the view
    ys = [
        float(v)
        for v in axis.get_majorticklocs()
        if lo - tol <= float(scale.transform(np.array([v]))[0]) <= hi + tol
    ]
    xs: list[float] = []
    yy: list[float] = []
    for y in ys:
        xs += [0.0, 1.0, math.nan]
        yy += [y, y, math.nan]
    line = Line2D(
        xs,
        yy,
        transform=ax.get_yaxis_transform(which="grid"),
        color=matplotlib.rcParams["grid.color"],
        linestyle=matplotlib.rcParams["grid.linestyle"],
        marker="",
        zorder=1.5,
        linewidth=_GRID["linewidth"],
        alpha=_GRID["alpha"],
    )
    ax.add_artist(line)


def _panel_title(ax: Axes, text: str) -> None:
    """A title above a panel (``set_title`` re-measures the tick labels on every draw)."""
    ax.text(0.5, 1.012, text, transform=ax.transAxes, ha="center", va="bottom", fontsize=8)


class _Frame(NamedTuple):
    """Everything the fixed part of a page depends on: the drag panels, the ``K`` axis and the
    page background. Nomograms with equal frames have identical fixed
    parts, so a catalogue PDF draws each distinct one once (see :func:`_stamp_keys`)."""

    diameter_m: float
    k_lo: float
    k_hi: float
    log_k: bool
    site_altitude_m: float
    site_density_kg_m3: float
    temperature_offset_k: float
    #: ``"metric"`` or ``"imperial"``: the diameter and altitude axes' units.
    units: str = "metric"


def _frame(nomo: Nomogram, unit_system: str = "metric") -> _Frame:
    s = nomo.surfaces
    k = s.k_kg_m
    return _Frame(
        diameter_m=float(nomo.motor.diameter_m),
        k_lo=float(k[0]),
        k_hi=float(k[-1]),
        log_k=s.k_scale == "log",
        site_altitude_m=float(nomo.site_altitude_m),
        site_density_kg_m3=float(nomo.site_density_kg_m3),
        temperature_offset_k=float(nomo.temperature_offset_k),
        units=unit_system,
    )


def _stamp_keys(
    nomo: Nomogram,
    point: RocketPoint | None = None,
    unit_system: str = "metric",
    regions: list[tuple[Mask, Any]] | None = None,
) -> dict[str, Hashable]:
    """The keys of a nomogram page's fixed layers (:func:`_layer`): ``"frame"`` and
    ``"legend"``. Pages with equal keys have identical such layers. ``regions``: as for
    :func:`_legend_spec`."""
    return {
        "frame": _frame(nomo, unit_system),
        "legend": _legend_spec(nomo, point, unit_system, regions),
    }


def _drag_panels(ax_d: Axes, ax_rho: Axes, ax_atm: Axes, frame: _Frame) -> None:
    """The left part of the chart: diameter and ``Cd`` give ``A Cd``; times ``rho`` gives K."""
    rho_site = frame.site_density_kg_m3
    site_altitude_m = frame.site_altitude_m
    k_lo, k_hi = frame.k_lo, frame.k_hi
    rho_lo, rho_hi = 0.55, 1.30
    rho_lo = min(rho_lo, 0.9 * rho_site)
    rho_hi = max(rho_hi, 1.05 * rho_site)
    # A Cd levels whose K at any density of the panel lies in the chart.
    acw_levels = _round_levels(k_lo / rho_hi, k_hi / rho_lo, 9)
    label_box = {"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none"}
    u = units(frame.units)
    # Diameters on the shown unit's axis (mm or in); altitudes in km or thousands of ft.
    d_factor, d_unit = u.diameter
    h_factor, h_unit = (u.height[0] / 1e3, "1000 ft") if u.imperial else (1e-3, "km")

    # Diameter over Cd: curves A Cd = const.
    cw = np.linspace(0.2, 1.2, 200)
    d_motor = frame.diameter_m * d_factor
    d_lo, d_hi = 0.8 * d_motor, 4.5 * d_motor
    for n, acw in enumerate(acw_levels):
        d_mm = np.sqrt(4.0 * acw / (math.pi * cw)) * d_factor
        ax_d.plot(cw, d_mm, color=DRAG_COLOR, linewidth=0.8)
        inside = np.nonzero((d_mm > d_lo * 1.04) & (d_mm < d_hi * 0.96) & (cw < 1.15))[0]
        if len(inside):
            # Alternate along the curve so neighbouring labels do not line up.
            j = inside[int(len(inside) * (0.35 if n % 2 else 0.65))]
            ax_d.text(
                cw[j],
                d_mm[j],
                f"{acw * 1e4:g}",
                fontsize=6.5,
                color=DRAG_COLOR,
                ha="center",
                va="center",
                bbox=label_box,
                zorder=3,
            )
    ax_d.set_xlim(0.2, 1.2)
    ax_d.set_ylim(d_lo, d_hi)
    ax_d.set_xlabel("drag coefficient Cd")
    ax_d.set_ylabel(f"body diameter d ({d_unit})")
    _panel_title(ax_d, "A·Cd in cm², A = π d²/4")
    ax_d.xaxis.set_label_coords(0.5, -0.046)
    ax_d.yaxis.set_label_coords(-0.2, 0.5)
    ax_d.tick_params(labelsize=7)
    ax_d.grid(True, linewidth=0.3, alpha=0.5)

    # K over rho: rays K = rho A Cd, sharing the K axis with the main panel.
    rho = np.linspace(rho_lo, rho_hi, 50)
    for acw in acw_levels:
        ax_rho.plot(rho, rho * acw, color=DRAG_COLOR, linewidth=0.8)
        y = rho_lo * acw
        if k_lo * 1.05 <= y <= k_hi / 1.15:
            ax_rho.text(
                rho_lo + 0.01,
                y,
                f"{acw * 1e4:g}",
                fontsize=6.5,
                color=DRAG_COLOR,
                ha="left",
                va="bottom",
                zorder=3,
            )
    ax_rho.axvline(rho_site, color=DELAY_COLOR, linestyle="--", linewidth=0.9)
    ax_rho.set_xlim(rho_lo, rho_hi)
    ax_rho.set_xlabel("air density ρ (kg/m³)")
    _panel_title(ax_rho, "A·Cd (cm²) to K = ρ·A·Cd")
    ax_rho.xaxis.set_label_coords(0.5, -0.046)
    ax_rho.tick_params(labelsize=7)
    ax_rho.tick_params(axis="y", which="both", labelleft=False, labelright=False)
    ax_rho.grid(True, which="major", linewidth=0.3, alpha=0.5)

    # Standard atmosphere above the density panel: site altitude -> density.
    h_top = max(4000.0, site_altitude_m + 1500.0)
    h = np.linspace(0.0, h_top, 120)
    rho_h = standard_density(h, temperature_offset=frame.temperature_offset_k)
    ax_atm.plot(rho_h, h * h_factor, color=DRAG_COLOR, linewidth=1.0)
    ax_atm.plot(
        [rho_lo, rho_site, rho_site],
        [site_altitude_m * h_factor, site_altitude_m * h_factor, 0.0],
        color=DELAY_COLOR,
        linestyle="--",
        linewidth=0.9,
    )
    ax_atm.text(
        rho_site - 0.01,
        (site_altitude_m + 0.04 * h_top) * h_factor,
        f"site {u.height_text(site_altitude_m)}: ρ = {rho_site:.3f}",
        fontsize=6.5,
        color=DELAY_COLOR,
        ha="right",
        va="bottom",
    )
    ax_atm.set_xlim(rho_lo, rho_hi)
    ax_atm.set_ylim(0.0, h_top * h_factor)
    ax_atm.set_ylabel(f"site altitude ({h_unit})", fontsize=8)
    _panel_title(ax_atm, "U.S. Standard Atmosphere 1976")
    ax_atm.yaxis.set_label_coords(-0.115, 0.5)
    ax_atm.tick_params(labelbottom=False, labelsize=7)
    ax_atm.grid(True, linewidth=0.3, alpha=0.5)


#: Panel rectangles ``[left, bottom, width, height]`` in figure fractions (A4 landscape).
_MAIN = (0.395, 0.075, 0.515, 0.655)
_RHO = (0.225, 0.075, 0.16, 0.655)
_DIAM = (0.06, 0.075, 0.145, 0.655)
_ATM = (0.225, 0.785, 0.16, 0.09)


def _empty(ax: Axes) -> None:
    """Removes the axes' content; the level lines' and labels' artists are only hidden, for
    :class:`_Reuse`."""
    kept = {id(a) for kind in _Reuse.KINDS for a in getattr(ax, kind, ())}
    for artist in [*ax.lines, *ax.patches, *ax.texts, *ax.collections, *ax.images]:
        if id(artist) in kept:
            artist.set_visible(False)
        else:
            artist.remove()


def _panels(fig: Figure) -> tuple[Axes, Axes, Axes, Axes]:
    """The four panels, made on a cleared figure, or reused when the figure holds the panels
    of an earlier nomogram (a catalogue PDF draws every page on one figure; new axes would
    create all their ticks again, the costliest part of a page). :func:`_draw` empties them."""
    made = getattr(fig, "_rocketgram_panels", None)
    if made is not None and list(fig.axes) == list(made):
        return made  # type: ignore[no-any-return]
    fig.clear()
    ax = fig.add_axes(_MAIN)
    ax_rho = fig.add_axes(_RHO, sharey=ax)
    ax_d = fig.add_axes(_DIAM)
    ax_atm = fig.add_axes(_ATM, sharex=ax_rho)
    made = (ax, ax_rho, ax_d, ax_atm)
    fig._rocketgram_panels = made  # type: ignore[attr-defined]
    fig._rocketgram_frame = None  # type: ignore[attr-defined]
    fig._rocketgram_legend = None  # type: ignore[attr-defined]
    fig._rocketgram_top = None  # type: ignore[attr-defined]
    return made


def nomogram(
    nomo: Nomogram,
    *,
    fig: Figure | None = None,
    rocket: Rocket | RocketPoint | None = None,
    units: str = "metric",
    guide: GuideEntry | None = None,
) -> Figure:
    """Draws the nomogram of one motor (the paper's figure 1) on an A4-landscape figure.

    Left: the rocket diameter over ``Cd`` gives ``A Cd``; the density panel (with the
    standard-atmosphere curve above it for the site altitude) turns it into ``K``, the
    vertical axis shared with the main panel. Main panel: liftoff mass (linear) by ``K``
    (the surfaces' scale, log by default), green ``h_S`` lines, red ``t_S`` lines, the delay
    lines with their tolerance bands, the invalid regions shaded, the best-mass curves. Each
    line carries one label placed where it hides no other line or label; the legend above
    the panel explains colours and shading.

    Parameters
    ----------
    nomo : Nomogram
        From :func:`rocketgram.nomogram` or a record of :func:`rocketgram.open_results`.
    fig : matplotlib.figure.Figure, optional
        Drawn into (cleared first); default a new 11.69 x 8.27 in figure.
    rocket : Rocket or RocketPoint, optional
        Marks the rocket's point (liftoff mass with this motor, ``K`` from its diameter and
        ``Cd``), the ``Cd`` uncertainty as a segment of ``K`` (a box with a dry-mass
        uncertainty), and a readout of its flight (:func:`rocket_point`); only the delay
        bands of its candidate delays are shaded.
    units : {"metric", "imperial"}, default "metric"
        Imperial: masses in lb (motor masses in oz), heights in ft (the level lines stay at
        their values, labelled in ft), diameters in in. ``K`` stays in kg/m in both: it is
        the drag parameter of the results file and of ``--k``, read only between panels.
    guide : GuideEntry, optional
        With ``rocket``: the guide's entry of this motor, for sold/drilled delays and status.

    Returns
    -------
    matplotlib.figure.Figure
        Its main panel is ``fig.axes[0]``.
    """
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(11.69, 8.27))
    point: RocketPoint | None
    if rocket is None or isinstance(rocket, RocketPoint):
        point = rocket
    else:
        point = rocket_point(nomo, rocket, entry=guide)
    return _draw(nomo, fig, point=point, unit_system=units)


def _draw(
    nomo: Nomogram,
    fig: Figure,
    *,
    frame: bool = True,
    legend: bool = True,
    point: RocketPoint | None = None,
    unit_system: str = "metric",
) -> Figure:
    """:func:`nomogram` on ``fig``; with ``frame=False`` or ``legend=False`` those layers
    (:func:`_layer`) keep what the figure last held instead of this nomogram's (a catalogue
    PDF draws each distinct one once and stamps it under the pages). Either is redrawn only
    when its key (:func:`_stamp_keys`) differs from what the figure holds.
    ``fig._rocketgram_stamps`` holds this nomogram's keys."""
    ax, ax_rho, ax_d, ax_atm = _panels(fig)
    _empty(ax)
    for artist in list(fig.texts):
        artist.remove()
    u = units(unit_system)
    # The shaded regions (traced from the limit lines) serve the legend and the shading.
    regions = _flag_regions(nomo)
    keys = _stamp_keys(nomo, point, unit_system, regions)
    fig._rocketgram_stamps = keys  # type: ignore[attr-defined]
    s = nomo.surfaces
    motor = nomo.motor
    mass, k = s.mass_kg, s.k_kg_m

    log_k = s.k_scale == "log"
    ax.set_yscale("log" if log_k else "linear")
    ax.set_xlim(mass[0], mass[-1])
    ax.set_ylim(k[0], k[-1])
    if log_k:
        _k_axis(ax.yaxis)

    _shade_flags(ax, nomo, regions)
    labels = _Labels(ax)

    # Delay bands, shaded in one pass from the coast-time grid: inside a band where the
    # distance to the nearest shaded delay is below its tolerance (bands may overlap).
    shaded = _shaded_delays(nomo, point)
    if shaded:
        coast = np.where(s.no_liftoff, np.nan, s.coast_time_s)
        margin = np.min(
            [
                np.abs(coast - d.delay_s) - d.tolerance_s
                for d in nomo.delay_lines
                if d.delay_s in shaded
            ],
            axis=0,
        )
        if np.nanmin(margin) < 0:
            ax.contourf(
                mass,
                k,
                margin,
                levels=[np.nanmin(margin) - 1.0, 0.0],
                colors=[DELAY_COLOR],
                alpha=_BAND_ALPHA,
                zorder=2,
            )
    sold = point.sold_delays_s if point is not None else None
    for d in nomo.delay_lines:
        drilled = sold is not None and d.delay_s not in sold
        if d.delay_s in shaded:
            _draw_lines(
                ax,
                [d.early_edge, d.late_edge],
                color=DELAY_COLOR,
                labels=labels,
                linewidth=0.5,
                linestyle=":",
                weight=0.3,
            )
        _draw_lines(
            ax,
            [d.center],
            color=DELAY_COLOR,
            labels=labels,
            text=(lambda ln: f"{_format_value(ln.target)} s drilled")
            if drilled
            else (lambda ln: f"delay {_format_value(ln.target)} s"),
            linewidth=0.9 if drilled else 1.4,
            linestyle="-." if drilled else "--",
        )

    # Plain "500 m" / "12 s" labels: colour and unit say which family (see the legend).
    _draw_lines(
        ax,
        nomo.apogee_lines,
        color=APOGEE_COLOR,
        labels=labels,
        text=lambda ln: u.level_text(ln.target),
    )
    _draw_lines(
        ax,
        nomo.apex_time_lines,
        color=APEX_TIME_COLOR,
        labels=labels,
        text=lambda ln: f"{_format_value(ln.target)} s",
    )

    for best, color, _label in _best_mass_curves(nomo):
        if len(best) > 1:
            ax.plot(best.mass_kg, best.k_kg_m, color=color, linestyle="-.", linewidth=1.6)
            labels.curve(ax.transData.transform(np.column_stack([best.mass_kg, best.k_kg_m])))
    if point is not None:
        _mark_rocket(ax, point, u, labels)
    labels.place_all()

    if legend and fig._rocketgram_legend != keys["legend"]:  # type: ignore[attr-defined]
        for old in list(fig.legends):
            old.remove()
        _legend(fig, keys["legend"])  # type: ignore[arg-type]
        fig._rocketgram_legend = keys["legend"]  # type: ignore[attr-defined]

    ax.set_xlabel(f"liftoff mass m with the loaded motor ({u.mass[1]})")
    if u.imperial:
        _scaled_axis(ax.xaxis, u.mass[0])
    else:
        _default_axis(ax.xaxis)
    ax.tick_params(labelleft=False, left=True, right=True, labelright=True, labelsize=7.5)
    ax.yaxis.set_label_position("right")
    ax.set_ylabel("K = ρ·A·Cd at the site (kg/m)")
    # Fixed label positions: the automatic ones measure every tick label of the shared
    # axes, a tenth of a page's drawing time.
    ax.xaxis.set_label_coords(0.5, -0.047)
    ax.yaxis.set_label_coords(1.085, 0.5)
    ax.grid(True, axis="x", which="major", **_GRID)
    _k_grid(ax)
    mp = motor.propellant_mass_kg

    def to_m0(m: Any) -> Any:
        return np.asarray(m, dtype=float) - mp

    def to_m(m0: Any) -> Any:
        return np.asarray(m0, dtype=float) + mp

    top = fig._rocketgram_top  # type: ignore[attr-defined]
    if top is not None and list(ax.child_axes) == [top]:
        top.set_functions((to_m0, to_m))
        # set_functions alone keeps the scale made with the first functions while the
        # parent's scale stays the same: set it as the secondary axis would (inverse roles).
        top.set_xscale("function", functions=(to_m, to_m0))
    else:
        for child in list(ax.child_axes):
            child.remove()
        top = ax.secondary_xaxis("top", functions=(to_m0, to_m))
        top.tick_params(labelsize=7)
        fig._rocketgram_top = top  # type: ignore[attr-defined]
    top.set_xlabel(f"burnt-out mass m₀ = m − mₚ ({u.mass[1]}), mₚ = propellant", fontsize=8)
    if u.imperial:
        _scaled_axis(top.xaxis, u.mass[0])
    else:
        _default_axis(top.xaxis)

    if frame and fig._rocketgram_frame != keys["frame"]:  # type: ignore[attr-defined]
        for a in (ax_rho, ax_d, ax_atm):
            _empty(a)
        _drag_panels(ax_d, ax_rho, ax_atm, keys["frame"])  # type: ignore[arg-type]
        fig._rocketgram_frame = keys["frame"]  # type: ignore[attr-defined]

    fig.text(0.06, 0.958, _motor_title(motor), fontsize=14, weight="bold", va="baseline")
    fig.text(0.06, 0.945, _motor_data(motor, nomo, u), fontsize=8.5, va="top", linespacing=1.45)
    return fig


#: The layers of a nomogram page (:func:`_layer`).
LAYERS = ("frame", "legend", "page")


@contextmanager
def _layer(fig: Figure, name: str) -> Iterator[None]:
    """Shows only one layer of a figure drawn by :func:`_draw` while in the block (to save
    it); the three layers, stacked in the order of :data:`LAYERS`, give the whole figure.

    - ``"frame"``: the white page and panel background, the drag panels and the ``K`` axis
      (ticks, tick labels and axis label). It depends only on :class:`_Frame`.
    - ``"legend"``: the legend, from :func:`_legend_spec`.
    - ``"page"``: everything else: the main panel's content and frame, its mass axes (the
      top one places its label from its tick labels), the title and motor data. Nothing of it overlaps the other layers except the main
      panel's content over its background.

    Raises ``ValueError`` for an unknown layer, or for ``"frame"``/``"legend"`` when the
    figure holds those of another nomogram (drawn with ``frame=False``/``legend=False``).
    """
    ax, ax_rho, ax_d, ax_atm = fig._rocketgram_panels  # type: ignore[attr-defined]
    top = fig._rocketgram_top  # type: ignore[attr-defined]
    keys = fig._rocketgram_stamps  # type: ignore[attr-defined]
    hide: list[Any]
    if name == "frame":
        if fig._rocketgram_frame != keys["frame"]:  # type: ignore[attr-defined]
            raise ValueError("the figure holds the frame of another nomogram")
        hide = [
            *ax.lines,
            *ax.patches,
            *ax.texts,
            *ax.collections,
            *ax.images,
            *ax.spines.values(),
            ax.xaxis,
            top,
            *fig.texts,
            *fig.legends,
        ]
    elif name == "legend":
        if fig._rocketgram_legend != keys["legend"]:  # type: ignore[attr-defined]
            raise ValueError("the figure holds the legend of another nomogram")
        hide = [fig.patch, ax, ax_rho, ax_d, ax_atm, *fig.texts]
    elif name == "page":
        hide = [fig.patch, ax.patch, ax_rho, ax_d, ax_atm, ax.yaxis, *fig.legends]
    else:
        raise ValueError(f"unknown layer {name!r}: one of {', '.join(LAYERS)}")
    shown = [a.get_visible() for a in hide]
    for a in hide:
        a.set_visible(False)
    try:
        yield
    finally:
        for a, v in zip(hide, shown):
            a.set_visible(v)


def flight(
    result: FlightResult, *, motor: Motor | None = None, fig: Figure | None = None
) -> Figure:
    """Height, velocity and acceleration of one flight over time.

    Burnout ``t_B`` and apex ``t_S`` are marked, and when ``motor`` is given the times its
    sold delays fire (``t_B + delay``).

    Parameters
    ----------
    result : FlightResult
        From :func:`rocketgram.flight` with ``trajectory=True``.
    motor : Motor, optional
        The motor flown, for its delays.
    fig : matplotlib.figure.Figure, optional
        Drawn into (cleared first); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        With three axes (height, velocity, acceleration).

    Raises
    ------
    ValueError
        The result has no trajectory.
    """
    import matplotlib.pyplot as plt

    traj = result.trajectory
    if traj is None:
        raise ValueError(
            "the result has no trajectory: call rocketgram.flight(..., trajectory=True)"
        )
    if fig is None:
        fig = plt.figure(figsize=(8.27, 8.0))
    else:
        fig.clear()
    axes = fig.subplots(3, 1, sharex=True)
    t = traj.t_s
    series = (
        (traj.h_m, "height above the site (m)"),
        (traj.v_m_s, "velocity (m/s)"),
        (traj.a_m_s2, "acceleration (m/s²)"),
    )
    for ax, (values, label) in zip(axes, series):
        ax.plot(t, values, color="black", linewidth=1.2)
        ax.set_ylabel(label)
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.axvline(result.t_b, color=APEX_TIME_COLOR, linestyle="--", linewidth=0.9)
        ax.axvline(result.t_s, color=APOGEE_COLOR, linestyle="--", linewidth=0.9)
        if motor is not None:
            for d in motor.delays_s:
                ax.axvline(result.t_b + d, color=DELAY_COLOR, linestyle=":", linewidth=0.9)
    top = axes[0]
    top.annotate(
        f"burnout $t_B$ = {result.t_b:.2f} s",
        (result.t_b, 0.02),
        xycoords=("data", "axes fraction"),
        rotation=90,
        fontsize=7,
        color=APEX_TIME_COLOR,
        ha="right",
        va="bottom",
    )
    top.annotate(
        f"apex $t_S$ = {result.t_s:.2f} s, $h_S$ = {result.h_s:.0f} m",
        (result.t_s, 0.02),
        xycoords=("data", "axes fraction"),
        rotation=90,
        fontsize=7,
        color=APOGEE_COLOR,
        ha="right",
        va="bottom",
    )
    if motor is not None:
        for d in motor.delays_s:
            top.annotate(
                f"delay {d:g} s",
                (result.t_b + d, 0.98),
                xycoords=("data", "axes fraction"),
                rotation=90,
                fontsize=7,
                color=DELAY_COLOR,
                ha="right",
                va="top",
            )
    axes[-1].set_xlabel("time from ignition (s)")
    fig.suptitle(
        f"{result.designation}: liftoff mass {result.liftoff_mass_kg:.3f} kg, "
        f"K = {result.k_site_kg_m:.4g} kg/m, model {result.model}",
        fontsize=10,
    )
    return fig
