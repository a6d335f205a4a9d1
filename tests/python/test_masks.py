"""The masked regions of a chart (rocketgram.masks) against the engine: points inside a drawn
region are flagged by ``rocketgram.flight`` at that (m, K), points outside are not, away from
the boundary by more than the tracer's tolerance; the PDF draws exactly those regions, and
old results files (no limit lines) still get the grid cells."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import rocketgram
import rocketgram.plot
from rocketgram.masks import MASKS, mask_regions, sink_points, traced

#: Charts of every kind: a long burn (J350W), a big motor (M1297W), a short burn whose
#: chart has Mach above 0.8 only at its lightest masses (G339N), one the Mach line does not
#: cross (C3.4T), one where the rockets sink back before burnout at high K (L400W).
MOTORS = ["J350W", "M1297W", "G339N", "C3.4T", "L400W"]
#: No catalogue chart reaches its motor's heaviest liftoff mass (the mass axis ends where the
#: liftoff thrust-to-weight is 3, far lighter): a J350W chart made heavier shows the region.
HEAVY = "J350W to 110 kg"
#: Distance from a region's boundary, in the chart's unit square (1 = the whole axis), beyond
#: which sampled points must agree with the engine. The traced lines are within 1e-3 of the
#: surface's level (relative), far inside this; the margin keeps the samples off the line.
MARGIN = 0.004


@pytest.fixture(scope="module")
def nomos(catalog: rocketgram.Catalog) -> dict[str, rocketgram.Nomogram]:
    out = {
        name: rocketgram.nomogram(catalog.find(name, manufacturer="AeroTech"), grid=24)
        for name in MOTORS
    }
    out[HEAVY] = rocketgram.nomogram(
        catalog.find("J350W", manufacturer="AeroTech"), grid=24, mass_range=(1.0, 110.0)
    )
    return out


def _unit(nomo: rocketgram.Nomogram, p: np.ndarray) -> np.ndarray:
    s = nomo.surfaces
    log = s.k_scale == "log"
    c = np.log10 if log else (lambda v: v)
    m0, m1 = s.mass_kg[0], s.mass_kg[-1]
    k0, k1 = c(s.k_kg_m[0]), c(s.k_kg_m[-1])
    return np.column_stack([(p[:, 0] - m0) / (m1 - m0), (c(p[:, 1]) - k0) / (k1 - k0)])


def _data(nomo: rocketgram.Nomogram, q: np.ndarray) -> np.ndarray:
    s = nomo.surfaces
    log = s.k_scale == "log"
    k0, k1 = s.k_kg_m[0], s.k_kg_m[-1]
    m = s.mass_kg[0] + q[:, 0] * (s.mass_kg[-1] - s.mass_kg[0])
    k = k0 * (k1 / k0) ** q[:, 1] if log else k0 + q[:, 1] * (k1 - k0)
    return np.column_stack([m, k])


def _flatten(nomo: rocketgram.Nomogram, segments: np.ndarray, n: int = 24) -> np.ndarray:
    """Points along cubic segments given in data coordinates, evaluated in unit coordinates
    (where the curves are Béziers)."""
    u = _unit(nomo, segments.reshape(-1, 2)).reshape(-1, 4, 2)
    t = np.linspace(0.0, 1.0, n)[:, None, None]
    b = (
        (1 - t) ** 3 * u[None, :, 0]
        + 3 * (1 - t) ** 2 * t * u[None, :, 1]
        + 3 * (1 - t) * t**2 * u[None, :, 2]
        + t**3 * u[None, :, 3]
    )
    return b.transpose(1, 0, 2).reshape(-1, 2)


def _inside(nomo: rocketgram.Nomogram, loops: list[np.ndarray], q: np.ndarray) -> np.ndarray:
    """Nonzero winding number of the flattened loops around unit points ``q``."""
    winding = np.zeros(len(q), dtype=int)
    for loop in loops:
        poly = _flatten(nomo, loop)
        a, b = poly, np.roll(poly, -1, axis=0)
        for (ax_, ay), (bx, by) in zip(a, b):
            up = (ay <= q[:, 1]) & (by > q[:, 1])
            down = (ay > q[:, 1]) & (by <= q[:, 1])
            cross = (bx - ax_) * (q[:, 1] - ay) - (q[:, 0] - ax_) * (by - ay)
            winding += (up & (cross > 0)).astype(int) - (down & (cross < 0)).astype(int)
    return winding != 0


def _distance(poly: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance from unit points ``q`` to a polyline."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(
        ((q[:, None, :] - a[None]) * ab[None]).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-30),
        0,
        1,
    )
    closest = a[None] + t[..., None] * ab[None]
    return np.asarray(np.hypot(*(q[:, None, :] - closest).transpose(2, 0, 1)).min(axis=1))


def _engine_flag(motor: rocketgram.Motor, name: str, m: float, k: float) -> bool:
    r = rocketgram.flight(motor, mass=m, k=k)
    if name == "no_liftoff":
        return r.status == "no_liftoff"
    if name == "low_thrust_to_weight":
        return r.thrust_to_weight < 5.0
    return r.status != "no_liftoff" and r.max_mach > 0.8


def _boundary_distance(nomo: rocketgram.Nomogram, region: Any, q: np.ndarray) -> np.ndarray:
    d = np.full(len(q), np.inf)
    for piece in region.boundary:
        d = np.minimum(d, _distance(_flatten(nomo, piece), q))
    return d


@pytest.mark.parametrize("name", [*MOTORS, HEAVY])
def test_regions_agree_with_the_engine(nomos: dict[str, rocketgram.Nomogram], name: str) -> None:
    """Random points of the chart: inside a region exactly where the engine flags them (away
    from the region's boundary line); every kind the grid flags has a region."""
    nomo = nomos[name]
    assert traced(nomo)
    motor = nomo.motor
    regions = {r.mask.name: r for r in mask_regions(nomo)}
    s = nomo.surfaces
    for mask in MASKS:
        grid = np.asarray(getattr(s, mask.name), dtype=bool)
        if mask.name == "no_liftoff":
            grid = grid & ~sink_points(nomo)
        # A region wherever the grid flags a point (a region may also reach into a corner
        # between grid points).
        if grid.any():
            assert mask.name in regions, mask.name
    rng = np.random.default_rng(15)
    q = rng.uniform(0.0, 1.0, size=(120, 2))
    points = _data(nomo, q)
    for mask_name, region in regions.items():
        inside = _inside(nomo, region.loops, q)
        far = _boundary_distance(nomo, region, q) > MARGIN
        checked = 0
        for (m, k), ins, ok in zip(points, inside, far):
            if not ok:
                continue
            assert _engine_flag(motor, mask_name, m, k) == bool(ins), (mask_name, m, k, ins)
            checked += 1
        assert checked > 80


@pytest.mark.parametrize("name", [*MOTORS, HEAVY])
def test_points_beside_the_boundary(nomos: dict[str, rocketgram.Nomogram], name: str) -> None:
    """Across each boundary line, a little to each side: the side inside the region is
    flagged by the engine, the other is not."""
    nomo = nomos[name]
    motor = nomo.motor
    checked = 0
    for region in mask_regions(nomo):
        for piece in region.boundary:
            u = _unit(nomo, piece.reshape(-1, 2)).reshape(-1, 4, 2)
            mid = 0.125 * (u[:, 0] + 3 * u[:, 1] + 3 * u[:, 2] + u[:, 3])
            tangent = u[:, 3] + u[:, 2] - u[:, 1] - u[:, 0]
            normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
            normal /= np.hypot(normal[:, 0], normal[:, 1])[:, None]
            for c, n in zip(mid[:: max(len(mid) // 6, 1)], normal[:: max(len(mid) // 6, 1)]):
                pair = np.array([c + 2 * MARGIN * n, c - 2 * MARGIN * n])
                keep = np.all((pair > 0.001) & (pair < 0.999), axis=1)
                inside = _inside(nomo, region.loops, pair)
                for (m, k), ins, ok in zip(_data(nomo, pair), inside, keep):
                    if ok:
                        assert _engine_flag(motor, region.mask.name, m, k) == bool(ins)
                        checked += 1
                if keep.all():
                    assert inside[0] != inside[1], "one side in, one side out"
    if mask_regions(nomo):
        assert checked >= 4


def test_closed_form_boundaries(nomos: dict[str, rocketgram.Nomogram]) -> None:
    """The thrust-to-weight boundary is the vertical m = F_avg / (5 g), the no-liftoff one
    the heaviest liftoff mass; both regions lie on their heavier side."""
    g = 9.80665
    for nomo in nomos.values():
        regions = {r.mask.name: r for r in mask_regions(nomo)}
        s = nomo.surfaces
        m_tw = nomo.motor.average_thrust_n / (5.0 * g)
        tw = regions.get("low_thrust_to_weight")
        if s.mass_kg[0] < m_tw < s.mass_kg[-1]:
            assert tw is not None and len(tw.boundary) == 1
            xs = tw.boundary[0][..., 0]
            assert np.allclose(xs, m_tw, rtol=1e-3)
            corners = np.concatenate(tw.loops).reshape(-1, 2)
            assert corners[:, 0].min() == pytest.approx(xs.min(), rel=1e-9)
            assert corners[:, 0].max() == pytest.approx(s.mass_kg[-1], rel=1e-12)
        heaviest = nomo.heaviest_liftoff_mass_kg
        assert heaviest is not None
        nl = regions.get("no_liftoff")
        assert (nl is not None and nl.loops != []) == (heaviest < s.mass_kg[-1])
        if nl is not None and nl.loops:
            assert nl.boundary[0][..., 0] == pytest.approx(heaviest)
            motor = nomo.motor
            k = float(np.sqrt(s.k_kg_m[0] * s.k_kg_m[-1]))
            assert rocketgram.flight(motor, mass=heaviest * 0.999, k=k).status != "no_liftoff"
            assert rocketgram.flight(motor, mass=heaviest * 1.001, k=k).status == "no_liftoff"
    heavy = {r.mask.name: r for r in mask_regions(nomos[HEAVY])}
    assert heavy["no_liftoff"].loops


def test_a_chart_without_a_mach_line(nomos: dict[str, rocketgram.Nomogram]) -> None:
    """C3.4T's Mach line does not cross its chart: no Mach region, and the engine stays below
    Mach 0.8 even at the chart's lightest, slickest corner; G339N's line does cross."""
    nomo = nomos["C3.4T"]
    line = next(ln for ln in nomo.limit_lines if ln.quantity == "max_mach")
    assert not line.pieces
    s = nomo.surfaces
    corner = rocketgram.flight(nomo.motor, mass=s.mass_kg[0], k=s.k_kg_m[0])
    assert corner.max_mach < 0.8
    assert not any(r.mask.name == "high_mach" for r in mask_regions(nomo))
    g339 = next(ln for ln in nomos["G339N"].limit_lines if ln.quantity == "max_mach")
    assert g339.pieces
    assert any(r.mask.name == "high_mach" for r in mask_regions(nomos["G339N"]))


def test_rockets_that_sink_back_stay_cells(nomos: dict[str, rocketgram.Nomogram]) -> None:
    """L400W lifts off everywhere on its chart (its heaviest liftoff mass is far above it), but
    at high K its rockets stop climbing before burnout: the grid flags those as not flying,
    and the no-liftoff region keeps them as cells, exactly the flagged grid points."""
    nomo = nomos["L400W"]
    s = nomo.surfaces
    assert nomo.heaviest_liftoff_mass_kg is not None
    assert nomo.heaviest_liftoff_mass_kg > s.mass_kg[-1]
    region = next(r for r in mask_regions(nomo) if r.mask.name == "no_liftoff")
    assert region.loops == [] and region.cells is not None
    np.testing.assert_array_equal(region.cells, s.no_liftoff)
    jj, ii = np.nonzero(region.cells)
    for j, i in list(zip(jj, ii))[:: max(len(jj) // 5, 1)]:
        r = rocketgram.flight(nomo.motor, mass=s.mass_kg[i], k=s.k_kg_m[j])
        assert r.status == "sinks_before_burnout"
    for nomo in nomos.values():
        if not sink_points(nomo).any():
            assert all(r.cells is None for r in mask_regions(nomo))


def _mask_cells(ax: Any) -> list[str]:
    """The colours of the contourf cell sets on the panel that are masks' (the delay bands
    are contourf too, in their own colour)."""
    from matplotlib.colors import to_hex
    from matplotlib.contour import ContourSet

    colours = {m.color for m in MASKS}
    out = []
    for c in ax.collections:
        if isinstance(c, ContourSet):
            hexes = {to_hex(fc, keep_alpha=False) for fc in c.get_facecolor()}
            out += sorted(hexes & colours)
    return out


def test_pdf_draws_the_regions(nomos: dict[str, rocketgram.Nomogram]) -> None:
    """The PDF page's shading is exactly the regions: one filled path per region (its loops,
    Bézier curves, no grid cells) and one thin line per boundary piece; the legend names each."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    nomo = nomos["M1297W"]
    fig = rocketgram.plot.nomogram(nomo)
    ax = fig.axes[0]
    regions = mask_regions(nomo)
    assert {r.mask.name for r in regions} >= {"high_mach", "low_thrust_to_weight"}
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    for r in regions:
        fills = [p for p in ax.patches if p.get_gid() == f"mask:{r.mask.name}"]
        assert len(fills) == 1 and isinstance(fills[0], PathPatch)
        path = fills[0].get_path()
        assert Path.CURVE4 in path.codes
        assert sum(1 for c in path.codes if c == Path.CLOSEPOLY) == len(r.loops)
        edges = [p for p in ax.patches if p.get_gid() == f"mask-edge:{r.mask.name}"]
        assert len(edges) == len(r.boundary)
        assert r.mask.label in legend
        # The drawn path in display space holds the points the region holds.
        q = np.random.default_rng(1).uniform(0.02, 0.98, size=(200, 2))
        drawn = fills[0].get_transform().transform_path(path)
        got = drawn.contains_points(ax.transData.transform(_data(nomo, q)))
        assert np.mean(got == _inside(nomo, r.loops, q)) > 0.97
    # No contourf cells for the masks.
    assert _mask_cells(ax) == []
    import matplotlib.pyplot as plt

    plt.close(fig)


class _Schema1:
    """A nomogram as read from a results file of schema version 1: no limit lines, no
    heaviest liftoff mass, no max-Mach grid (the rest delegated to a real nomogram)."""

    class _Surfaces:
        def __init__(self, s: Any) -> None:
            self._s = s

        max_mach = None

        def __getattr__(self, name: str) -> Any:
            return getattr(self._s, name)

    def __init__(self, nomo: rocketgram.Nomogram) -> None:
        self._n = nomo
        self.surfaces = self._Surfaces(nomo.surfaces)
        self.limit_lines: list[Any] = []
        self.heaviest_liftoff_mass_kg = None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._n, name)


def test_old_results_files_get_grid_cells(nomos: dict[str, rocketgram.Nomogram]) -> None:
    """Without limit lines the page shades the grid flags' cells (contourf), one per flag the
    grid holds, with the same legend entries."""
    import matplotlib.pyplot as plt

    nomo = nomos["M1297W"]
    old: Any = _Schema1(nomo)
    assert not traced(old)
    with pytest.raises(ValueError, match="schema version 1"):
        mask_regions(old)
    fig = rocketgram.plot.nomogram(old)
    ax = fig.axes[0]
    assert not [p for p in ax.patches if (p.get_gid() or "").startswith("mask")]
    s = nomo.surfaces
    flagged = [m for m in MASKS if np.asarray(getattr(s, m.name)).any()]
    assert sorted(_mask_cells(ax)) == sorted(m.color for m in flagged)
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert all(m.label in legend for m in flagged)
    plt.close(fig)
