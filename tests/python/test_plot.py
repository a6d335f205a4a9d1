"""The plots render with Agg and hold the expected artists."""

from __future__ import annotations

import math

import pytest

import rocketgram
import rocketgram.plot


@pytest.fixture(scope="module")
def nomo(j350w: rocketgram.Motor) -> rocketgram.Nomogram:
    return rocketgram.nomogram(j350w, grid=24)


def test_nomogram_plot_artists(nomo: rocketgram.Nomogram, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    fig = rocketgram.plot.nomogram(nomo)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log" and ax.get_xscale() == "linear"
    patches = [p for p in ax.patches if isinstance(p, PathPatch)]
    for quantity, lines in (("apogee", nomo.apogee_lines), ("apex_time", nomo.apex_time_lines)):
        drawn = [p for p in patches if (p.get_gid() or "").startswith(f"level:{quantity}:")]
        assert len(drawn) == sum(len(ln.pieces) for ln in lines)
        # Drawn exactly from the control points: MOVETO then CURVE4 triples.
        path = drawn[0].get_path()
        assert path.codes[0] == Path.MOVETO and set(path.codes[1:]) == {Path.CURVE4}
        labels = [t for t in ax.texts if (t.get_gid() or "").startswith(f"label:{quantity}:")]
        assert len(labels) == sum(1 for ln in lines if ln.pieces)
    texts = " ".join(t.get_text() for t in ax.texts)
    assert " m" in texts and " s" in texts
    centre = [p for p in patches if (p.get_gid() or "").startswith("level:coast_time:")]
    assert centre, "delay lines drawn"
    fig_texts = " ".join(t.get_text() for t in fig.texts)
    assert "AeroTech J350W" in fig_texts
    assert f"total impulse {nomo.motor.total_impulse_ns:.1f} N·s" in fig_texts
    assert "m₀ = m − mₚ" in " ".join(c.get_xlabel() for a in fig.axes for c in a.child_axes)
    # Every panel's axes say what they show, with units.
    units = [a.get_xlabel() + " " + a.get_ylabel() for a in fig.axes]
    for unit in ("(kg)", "(kg/m)", "(mm)", "(kg/m³)", "(km)"):
        assert any(unit in u for u in units), unit
    # The legend (above the panel) explains the line families and every shaded region.
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert "apogee" in legend and "delay" in legend
    s = nomo.surfaces
    assert ("thrust/weight" in legend) == bool(s.low_thrust_to_weight.any())
    assert ("Mach" in legend) == bool(s.high_mach.any())
    out = tmp_path / "nomogram.png"
    fig.savefig(out, dpi=60)
    assert out.stat().st_size > 10_000
    # K ticks: plain round numbers on the main panel, none on the density panel beside it.
    ticks = [t.get_text() for t in ax.get_yticklabels() if t.get_visible() and t.get_text()]
    assert len(ticks) >= 3
    for t in ticks:
        assert float(t) > 0 and "$" not in t
        assert float(t) / 10 ** math.floor(math.log10(float(t))) in (1.0, 2.0, 5.0)
    rho_ax = fig.axes[1]
    assert rho_ax.get_ylabel() == ""
    assert not any(t.get_visible() and t.get_text() for t in rho_ax.get_yticklabels())


def label_boxes(fig):  # type: ignore[no-untyped-def]
    """Each level label's background box as a display-space polygon (rotated with the text)."""
    from matplotlib.path import Path

    boxes = []
    for t in fig.axes[0].texts:
        if (t.get_gid() or "").startswith("label:"):
            patch = t.get_bbox_patch()
            polygon = patch.get_path().transformed(patch.get_transform()).vertices
            boxes.append((t.get_gid(), Path(polygon), polygon.mean(axis=0)))
    return boxes


@pytest.mark.parametrize("name", ["J350W", "H128W", "L400W"])
def test_level_labels_do_not_overlap(catalog: rocketgram.Catalog, name: str) -> None:
    """Labels spread along their lines: no two labels overlap, and they are not all in one
    corner of the panel (the old placement crowded them at low mass and low K)."""
    nomo = rocketgram.nomogram(catalog.find(name, manufacturer="AeroTech"), grid=24)
    fig = rocketgram.plot.nomogram(nomo)
    fig.canvas.draw()
    boxes = label_boxes(fig)
    assert len(boxes) == sum(
        1 for ln in [*nomo.apogee_lines, *nomo.apex_time_lines] if ln.pieces
    ) + sum(1 for d in nomo.delay_lines if d.center.pieces)
    overlaps = [
        (ga, gb)
        for i, (ga, a, _) in enumerate(boxes)
        for gb, b, _ in boxes[i + 1 :]
        if a.intersects_path(b, filled=True)
    ]
    assert not overlaps
    # Each shaded region is explained (L400W also has a region where it reaches no apex: its
    # rockets sink back before burnout).
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    s = nomo.surfaces
    assert ("no apex" in legend) == bool(s.no_liftoff.any())
    assert ("thrust/weight" in legend) == bool(s.low_thrust_to_weight.any())
    panel = fig.axes[0].get_window_extent()
    xs = [c[0] for _, _, c in boxes]
    assert max(xs) - min(xs) > 0.3 * panel.width


def test_flight_plot(j350w: rocketgram.Motor) -> None:
    r = rocketgram.flight(j350w, mass=4.5, diameter=0.12, cd=0.75, trajectory=True)
    fig = rocketgram.plot.flight(r, motor=j350w)
    assert len(fig.axes) == 3
    for ax in fig.axes:
        assert ax.lines and ax.get_ylabel()
    texts = " ".join(t.get_text() for t in fig.axes[0].texts)
    assert "burnout" in texts and "apex" in texts and "delay" in texts
    with pytest.raises(ValueError, match="trajectory"):
        rocketgram.plot.flight(rocketgram.flight(j350w, mass=4.5, k=0.01))
