"""The rocket on its nomograms (issue 16, "On the charts"): the marker, its Cd segment and
readout against the engine and ``rocketgram flight``, the delay bands, imperial labels, the
guide page, and ``render --rocket --units`` from the command line."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rocketgram
import rocketgram.plot
import rocketgram.render
import rocketgram.units
from conftest import REPO, catalog_dir

FOOT = 0.3048  # m, the international foot
POUND = 0.45359237  # kg, the avoirdupois pound
FIXTURES = REPO / "tests" / "it" / "fixtures" / "handmade"
SITE = 1400.0  # m


@pytest.fixture(scope="module")
def rocket() -> rocketgram.Rocket:
    return rocketgram.Rocket(
        dry_mass="3kg",
        diameter="75mm",
        cd=0.55,
        mount_diameter="38mm",
        cd_uncertainty="10%",
        name="Test 75",
    )


@pytest.fixture(scope="module")
def nomo(j350w: rocketgram.Motor) -> rocketgram.Nomogram:
    return rocketgram.nomogram(j350w, grid=24, site_altitude=SITE, extra_apogee=[1000 * FOOT])


def artist(fig: Any, gid: str) -> Any:
    found = [a for a in [*fig.axes[0].lines, *fig.axes[0].texts] if a.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def test_marker_sits_at_the_rocket_and_reads_the_engine(
    nomo: rocketgram.Nomogram, rocket: rocketgram.Rocket, j350w: rocketgram.Motor
) -> None:
    fig = rocketgram.plot.nomogram(nomo, rocket=rocket)
    mass = 3.0 + j350w.loaded_mass_kg
    # K = rho A Cd with A = pi d^2 / 4, at the chart's site density.
    k = nomo.site_density_kg_m3 * math.pi / 4 * 0.075**2 * 0.55
    marker = artist(fig, "rocket:point")
    assert marker.get_xdata()[0] == pytest.approx(mass, rel=1e-12)
    assert marker.get_ydata()[0] == pytest.approx(k, rel=1e-12)
    # The Cd segment: K from Cd 0.55 ± 10 % at the same mass.
    seg = artist(fig, "rocket:cd_range")
    np.testing.assert_allclose(seg.get_xdata(), [mass, mass], rtol=1e-12)
    np.testing.assert_allclose(sorted(seg.get_ydata()), [k * 0.9, k * 1.1], rtol=1e-12)
    # The readout is one engine flight of that rocket at the chart's site.
    f = rocketgram.flight(j350w, mass=mass, diameter=0.075, cd=0.55, site_altitude=SITE)
    point = rocketgram.plot.rocket_point(nomo, rocket)
    assert (point.apogee_m, point.apex_time_s, point.ideal_delay_s) == (
        f.h_s,
        f.t_s,
        f.ideal_delay_s,
    )
    text = artist(fig, "rocket:readout").get_text()
    assert f"apogee {f.h_s:.0f} m" in text
    assert f"ideal delay {f.ideal_delay_s:.1f} s" in text
    assert f"nearest {f.nearest_delay_s:g} s" in text
    # ... and sits where the chart's surface says: in the grid cell around the marker, the
    # engine's apogee lies between the cell's corner values.
    s = nomo.surfaces
    i = int(np.searchsorted(s.mass_kg, mass)) - 1
    j = int(np.searchsorted(s.k_kg_m, k)) - 1
    corners = s.apogee_m[j : j + 2, i : i + 2]
    assert corners.min() < f.h_s < corners.max()


def test_marker_apogee_is_what_rocketgram_flight_prints(
    nomo: rocketgram.Nomogram, rocket: rocketgram.Rocket, j350w: rocketgram.Motor
) -> None:
    mass = 3.0 + j350w.loaded_mass_kg
    done = subprocess.run(
        [sys.executable, "-m", "rocketgram", "--catalog", str(catalog_dir()), "flight",
         "--motor", "J350W", "--manufacturer", "AeroTech", "--mass", repr(mass),
         "--diameter", "75mm", "--cd", "0.55", "--site-altitude", f"{SITE}m", "--json"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    point = rocketgram.plot.rocket_point(nomo, rocket)
    assert point.apogee_m == printed["apex"]["h_s"]
    assert point.apex_time_s == printed["apex"]["t_s"]
    assert point.ideal_delay_s == printed["ideal_delay_s"]


def test_mass_uncertainty_draws_a_box(nomo: rocketgram.Nomogram, j350w: rocketgram.Motor) -> None:
    r = rocketgram.Rocket(
        dry_mass="3kg", diameter="75mm", cd=0.55, mount_diameter="38mm",
        cd_uncertainty=0.05, dry_mass_uncertainty="100g",
    )  # fmt: skip
    fig = rocketgram.plot.nomogram(nomo, rocket=r)
    box = [p for p in fig.axes[0].patches if p.get_gid() == "rocket:box"]
    assert len(box) == 1
    mass = 3.0 + j350w.loaded_mass_kg
    k = nomo.site_density_kg_m3 * math.pi / 4 * 0.075**2
    x0, y0 = box[0].get_xy()
    assert (x0, x0 + box[0].get_width()) == pytest.approx((mass - 0.1, mass + 0.1), rel=1e-12)
    assert (y0, y0 + box[0].get_height()) == pytest.approx((k * 0.50, k * 0.60), rel=1e-12)
    # The flight's range over the same uncertainty is in the readout.
    f = rocketgram.flight(
        j350w, mass=mass, diameter=0.075, cd=0.55, site_altitude=SITE,
        cd_uncertainty=0.05, mass_uncertainty=0.1,
    )  # fmt: skip
    lo, hi, _ = f.apogee_range_m or (0.0, 0.0, "")
    assert f"({lo:.0f} to {hi:.0f})" in artist(fig, "rocket:readout").get_text()


def test_delay_bands_are_readable(
    nomo: rocketgram.Nomogram, rocket: rocketgram.Rocket, catalog: rocketgram.Catalog
) -> None:
    delays = sorted(d.delay_s for d in nomo.delay_lines)
    # ThrustCurve lists J350W (sold S/M/L = 6/10/14 s) with its drilled delays (guide notes).
    assert delays == [4.0, 6.0, 8.0, 10.0, 12.0, 14.0]
    # Without a rocket, the ±1 s bands of delays 2 s apart touch: every other one is shaded.
    assert rocketgram.plot._shaded_delays(nomo, None) == {4.0, 8.0, 12.0}
    # With a rocket, only the bands holding its ideal delay (else the nearest one).
    point = rocketgram.plot.rocket_point(nomo, rocket)
    want = {d for d in delays if abs(d - point.ideal_delay_s) <= 1.0} or {
        min(delays, key=lambda d: abs(d - point.ideal_delay_s))
    }
    assert rocketgram.plot._shaded_delays(nomo, point) == want
    legend = " ".join(t.get_text() for lg in fig_legend(nomo, point) for t in lg.get_texts())
    assert "candidate delays" in legend and "may be drilled" in legend
    # With the guide's entry, drilled delays are drawn and labelled apart from the sold ones:
    # exactly those the guide does not list as sold (I161W: ThrustCurve's 6 to 14 s, sold
    # 6, 10, 14 s per its data file).
    i161 = catalog.find("I161W", manufacturer="AeroTech")
    entry = rocketgram.guide(
        catalog, rocket, motors=["I161W"], manufacturer="AeroTech", site_altitude=SITE
    ).find("I161W")
    assert entry.sold_delays_s is not None
    drilled = [d for d in i161.delays_s if d not in entry.sold_delays_s]
    assert drilled and entry.delays_s == i161.delays_s
    chart = rocketgram.nomogram(i161, grid=12, site_altitude=SITE)
    fig = rocketgram.plot.nomogram(chart, rocket=rocket, guide=entry)
    labels = {t.get_text() for t in fig.axes[0].texts if (t.get_gid() or "").startswith("label:")}
    assert {f"{d:g} s drilled" for d in drilled} <= labels
    assert {f"delay {d:g} s" for d in entry.sold_delays_s} <= labels
    assert not {f"{d:g} s drilled" for d in entry.sold_delays_s} & labels
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert "drilled delay" in legend and "sold delay" in legend


def fig_legend(nomo: rocketgram.Nomogram, point: Any) -> Any:
    return rocketgram.plot.nomogram(nomo, rocket=point).legends


def test_unit_factors_are_the_unit_definitions() -> None:
    u = rocketgram.units.units("imperial")
    assert u.height == (pytest.approx(1 / FOOT, rel=1e-15), "ft")
    assert u.mass == (pytest.approx(1 / POUND, rel=1e-15), "lb")
    assert u.small_mass == (pytest.approx(16 / POUND, rel=1e-15), "oz")
    assert u.diameter == (pytest.approx(1 / 0.0254, rel=1e-15), "in")
    assert rocketgram.units.units("metric").height == (1.0, "m")
    with pytest.raises(ValueError, match="'metric', 'imperial'"):
        rocketgram.units.units("furlongs")


def test_imperial_labels_are_the_metric_values_converted(nomo: rocketgram.Nomogram) -> None:
    metric = rocketgram.plot.nomogram(nomo)
    imperial = rocketgram.plot.nomogram(nomo, units="imperial")

    def labels(fig: Any) -> dict[str, str]:
        return {
            t.get_gid(): t.get_text()
            for t in fig.axes[0].texts
            if (t.get_gid() or "").startswith("label:apogee:")
        }

    m, i = labels(metric), labels(imperial)
    assert m.keys() == i.keys() and m
    assert i[f"label:apogee:{1000 * FOOT:g}"] == "1000 ft"
    assert m[f"label:apogee:{1000 * FOOT:g}"] == "304.8 m"
    for gid, text in i.items():
        target = float(gid.rsplit(":", 1)[1])
        assert text == f"{round(target / FOOT)} ft"
    # The mass axis: round pounds at their places in kg.
    ax = imperial.axes[0]
    imperial.canvas.draw()
    assert "(lb)" in ax.get_xlabel()
    ticks = [(t.get_position()[0], t.get_text()) for t in ax.get_xticklabels() if t.get_text()]
    assert len(ticks) >= 3
    for kg, text in ticks:
        assert float(text) == pytest.approx(kg / POUND, rel=1e-9)
    data = " ".join(t.get_text() for t in imperial.texts)
    assert f"site altitude {SITE / FOOT:.0f} ft" in data
    assert "(in)" in imperial.axes[2].get_ylabel()


def test_guide_page_lists_the_motors_that_fit(
    catalog: rocketgram.Catalog, rocket: rocketgram.Rocket, tmp_path: Path
) -> None:
    pypdf = pytest.importorskip("pypdf")
    names = ["J350W", "H128W", "I218R"]
    nomos = [
        rocketgram.nomogram(catalog.find(n, manufacturer="AeroTech"), grid=10, site_altitude=SITE)
        for n in names
    ]
    report = rocketgram.render.render_pdf(
        nomos, tmp_path / "g.pdf", progress=False, rocket=rocket, units="imperial",
        catalog=catalog,
    )  # fmt: skip
    g = rocketgram.guide(catalog, rocket, manufacturer="AeroTech", site_altitude=SITE)
    fit = [f"AeroTech {e.designation}" for e in g if e.designation in names]
    assert fit and len(fit) < len(names)  # H128W (29 mm) does not fit the 38 mm mount
    assert list(report.fitting) == fit
    assert report.guide_pages == 1 and report.pages == 1 + 1 + len(names)
    text = pypdf.PdfReader(str(tmp_path / "g.pdf")).pages[0].extract_text()
    assert "Motor guide: Test 75" in text and "apogee (ft)" in text
    for name in fit:
        e = g.find(name.split()[-1])
        assert e.apogee_m is not None
        row = re.search(rf"{name.split()[-1]}\s+(\d+)", text)
        assert row is not None and int(row.group(1)) == round(e.apogee_m / FOOT)
    assert "H128W" not in text


def test_render_with_a_rocket_from_the_command_line(tmp_path: Path) -> None:
    results = tmp_path / "few.mcap"
    rocketgram.write_nomograms(
        rocketgram.Catalog.open(catalog_dir()), results, motors=["J350W", "H128W"],
        manufacturer="AeroTech", grid=10,
    )  # fmt: skip
    toml = tmp_path / "rocket.toml"
    toml.write_text(
        'name = "CLI 3in"\ndry_mass = "6.6lb"\ndiameter = "3in"\ncd = 0.55\n'
        'mount_diameter = "38mm"\ncd_uncertainty = "10%"\n'
    )
    base = [sys.executable, "-m", "rocketgram", "--catalog", str(catalog_dir()), "render",
            str(results)]  # fmt: skip
    pdf = tmp_path / "out" / "r.pdf"
    done = subprocess.run(
        [*base, "-o", str(pdf), "--rocket", str(toml), "--units", "imperial",
         "--png", str(tmp_path / "png"), "--no-progress", "--jobs", "1"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "4 pages: 1 guide, 1 contents, 2 motors" in done.stdout
    assert "1 of 2 motors fit the rocket: AeroTech J350W" in done.stdout
    assert sorted(p.name for p in (tmp_path / "png").iterdir()) == [
        "003-AeroTech-H128W.png",
        "004-AeroTech-J350W.png",
    ]
    # A bad rocket file: one clear line naming the file, line and key; exit 1; nothing written.
    bad = tmp_path / "bad.pdf"
    done = subprocess.run(
        [*base, "-o", str(bad), "--rocket", str(FIXTURES / "rocket_typo.toml")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "rocket_typo.toml" in lines[0] and "mount_diamter" in lines[0]
    assert not bad.exists()
    # A unit system clap does not know is a usage error.
    done = subprocess.run(
        [*base, "-o", str(bad), "--units", "furlongs"], capture_output=True, text=True,
        check=False,
    )  # fmt: skip
    assert done.returncode == 2 and "furlongs" in done.stderr


def test_a_rocket_off_the_chart_says_so(nomo: rocketgram.Nomogram) -> None:
    heavy = rocketgram.Rocket(dry_mass="40kg", diameter="75mm", cd=0.55, mount_diameter="38mm")
    fig = rocketgram.plot.nomogram(nomo, rocket=heavy)
    assert heavy.dry_mass_kg + nomo.motor.loaded_mass_kg > nomo.surfaces.mass_kg[-1]
    text = artist(fig, "rocket:readout").get_text()
    assert "outside this chart" in text
    # The readout stays inside the main panel.
    fig.canvas.draw()
    box = artist(fig, "rocket:readout").get_window_extent()
    panel = fig.axes[0].get_window_extent()
    assert panel.x0 <= box.x0 and box.x1 <= panel.x1 and panel.y0 <= box.y0 <= box.y1 <= panel.y1
