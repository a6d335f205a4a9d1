"""The plots render with Agg and hold the expected artists."""

from __future__ import annotations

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
    assert "J350W" in fig._suptitle.get_text()  # type: ignore[union-attr]
    assert "m - m_p" in " ".join(a.get_xlabel() for a in fig.axes) + str(
        [c.get_xlabel() for a in fig.axes for c in a.child_axes]
    )
    assert ax.get_legend() is not None
    out = tmp_path / "nomogram.png"
    fig.savefig(out, dpi=60)
    assert out.stat().st_size > 10_000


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
