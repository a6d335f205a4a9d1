"""The web site in a real headless Chromium (Selenium; Debian's chromium and chromium-driver).

A small results file of a few AeroTech motors is computed in the session; its site is opened
from disk (``file://``). The readouts and the guide column are compared with the engine
(``rocketgram.flight`` at the point the page reports, ``rocketgram.surface`` at cell centres)
within ``rocketgram.site.INTERPOLATION_BOUND``; the page's unit parser with
``rocketgram.parse_mass``/``parse_diameter``. Screenshots at 1440 x 900 and 390 x 844 go to
``$ROCKETGRAM_TEST_OUTPUT`` (default ``target/test-output/site``).

Without a browser the tests skip with a message, except where ``ROCKETGRAM_REQUIRE_BROWSER=1``
or ``CI`` is set (as in ``.ci/run``): there they fail.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import rocketgram
from conftest import REPO
from rocketgram.site import INTERPOLATION_BOUND, write_site
from rocketgram.site.check import BrowserNotFound, browser, measure, open_index

MOTORS = ["C3.4T", "H128W", "J350W", "J825R", "K185W", "L400W"]
FT = 0.3048
BOUND_H = INTERPOLATION_BOUND["apogee_rel"]
BOUND_T = INTERPOLATION_BOUND["apex_time_s"]
ENGINE = ("site_altitude", "model", "temperature_offset", "g0", "gravity", "rho")


def _out_dir() -> Path:
    out = Path(os.environ.get("ROCKETGRAM_TEST_OUTPUT", REPO / "target" / "test-output" / "site"))
    out.mkdir(parents=True, exist_ok=True)
    return out


def _start(width: int, height: int, mobile: bool = False) -> Any:
    try:
        return browser(width, height, mobile=mobile)
    except BrowserNotFound as e:
        if os.environ.get("ROCKETGRAM_REQUIRE_BROWSER") == "1" or os.environ.get("CI"):
            pytest.fail(f"no browser for the site tests (required here): {e}")
        pytest.skip(f"no browser for the site tests: {e}")


@pytest.fixture(scope="module")
def results(catalog: rocketgram.Catalog, tmp_path_factory: pytest.TempPathFactory) -> Any:
    path = tmp_path_factory.mktemp("site-results") / "few.mcap"
    report = rocketgram.write_nomograms(catalog, path, motors=MOTORS, manufacturer="AeroTech")
    assert report.done == len(MOTORS), report.failed
    return rocketgram.open_results(path)


@pytest.fixture(scope="module")
def site(results: Any, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("site") / "site"
    write_site(results, path)
    return path


@pytest.fixture(scope="module")
def desktop() -> Iterator[Any]:
    d = _start(1440, 900)
    yield d
    d.quit()


@pytest.fixture(scope="module")
def phone() -> Iterator[Any]:
    d = _start(390, 844, mobile=True)
    yield d
    d.quit()


def _errors(driver: Any) -> list[str]:
    """Console errors since the last call (the browser log is read once)."""
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def _open(driver: Any, url: str) -> None:
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(url)
    WebDriverWait(driver, 20).until(
        lambda d: d.execute_script("return document.body.getAttribute('data-ready') === '1'")
    )


def _index(site: Path, query: str = "") -> str:
    return (site / "index.html").as_uri() + query


def _chart(site: Path, slug: str, query: str = "") -> str:
    return (site / "motors" / f"{slug}.html").as_uri() + query


def _rows(driver: Any) -> list[Any]:
    from selenium.webdriver.common.by import By

    return driver.find_elements(By.CSS_SELECTOR, "#motors tbody tr")


def _flight(record: Any, mass: float, k: float) -> Any:
    kw = record.nomogram_kwargs()
    return rocketgram.flight(record.motor, mass=mass, k=k, **{key: kw[key] for key in ENGINE})


def test_index_from_disk_sorts_and_filters(desktop: Any, site: Path, results: Any) -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    _errors(desktop)
    _open(desktop, _index(site))
    slugs = [r.get_attribute("data-slug") for r in _rows(desktop)]
    assert len(slugs) == len(MOTORS)
    impulse = {f"AeroTech-{r.designation}": r.motor.total_impulse_ns for r in results}
    burn = {f"AeroTech-{r.designation}": r.motor.burn_time_s for r in results}

    def click(key: str) -> list[str]:
        desktop.find_element(By.CSS_SELECTOR, f"th button[data-key='{key}']").click()
        return [r.get_attribute("data-slug") for r in _rows(desktop)]

    assert click("total_impulse_ns") == sorted(impulse, key=impulse.__getitem__)
    assert click("total_impulse_ns") == sorted(impulse, key=impulse.__getitem__, reverse=True)
    assert click("burn_time_s") == sorted(burn, key=burn.__getitem__)
    head = desktop.find_element(By.CSS_SELECTOR, "th.col-burn_time_s")
    assert head.get_attribute("aria-sort") == "ascending"

    search = desktop.find_element(By.ID, "search")
    search.send_keys("j3")
    assert [r.get_attribute("data-slug") for r in _rows(desktop)] == ["AeroTech-J350W"]
    search.clear()
    d38 = sorted(
        f"AeroTech-{r.designation}" for r in results if round(r.motor.diameter_m * 1e3) == 38
    )
    search.send_keys("38 mm")  # diameters are searched too
    assert sorted(r.get_attribute("data-slug") for r in _rows(desktop)) == d38
    search.clear()
    search.send_keys(" ")
    Select(desktop.find_element(By.ID, "filter-class")).select_by_value("K")
    assert [r.get_attribute("data-slug") for r in _rows(desktop)] == ["AeroTech-K185W"]
    Select(desktop.find_element(By.ID, "filter-class")).select_by_value("")
    option = next(
        o
        for o in Select(desktop.find_element(By.ID, "filter-diameter")).options
        if o.text == "38 mm"
    )
    option.click()
    assert sorted(r.get_attribute("data-slug") for r in _rows(desktop)) == d38
    assert "of 6 motors" in desktop.find_element(By.ID, "count").text

    # Every row links to its chart, which opens.
    link = _rows(desktop)[0].find_element(By.CSS_SELECTOR, "a.motor-link")
    link.click()
    desktop.find_element(By.ID, "chart-hit")
    assert desktop.current_url.endswith(".html")
    assert _errors(desktop) == []


def _hover(driver: Any, m: float, k: float) -> dict[str, float]:
    """Moves the mouse to (m, K) on the chart; returns the readout's numbers."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    svg = driver.find_element(By.CSS_SELECTOR, "#chart svg")
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", svg)
    p = driver.execute_script("return RG.chart.toPixel(arguments[0], arguments[1])", m, k)
    size = svg.size
    ActionChains(driver).move_to_element_with_offset(
        svg, round(p["x"] - size["width"] / 2), round(p["y"] - size["height"] / 2)
    ).perform()
    ro = driver.find_element(By.ID, "readout")
    assert ro.get_attribute("data-source") == "pointer"
    out = {"status": ro.get_attribute("data-status"), "text": ro.text}
    for key in ("m", "k", "apogee", "apex-time", "ideal-delay", "nearest-delay"):
        v = ro.get_attribute(f"data-{key}")
        out[key] = float(v) if v is not None else math.nan
    return out  # type: ignore[return-value]


@pytest.mark.parametrize(
    ("designation", "points"),
    [
        ("J350W", [(0.1, 0.5), (0.3, 0.2), (0.55, 0.8)]),
        ("K185W", [(0.2, 0.3), (0.5, 0.9)]),
        ("H128W", [(0.05, 0.05), (0.4, 0.6)]),
    ],
)
def test_hover_readout_matches_the_engine(
    desktop: Any, site: Path, results: Any, designation: str, points: list[tuple[float, float]]
) -> None:
    """Points given as fractions of the chart's mass and (log) K ranges."""
    record = results.find(designation)
    s = record.nomogram.surfaces
    _errors(desktop)
    _open(desktop, _chart(site, f"AeroTech-{designation}"))
    for fm, fk in points:
        m = s.mass_kg[0] + fm * (s.mass_kg[-1] - s.mass_kg[0])
        k = s.k_kg_m[0] * (s.k_kg_m[-1] / s.k_kg_m[0]) ** fk
        got = _hover(desktop, m, k)
        # The pointer lands on a whole pixel: within a pixel of the point asked for.
        span = s.mass_kg[-1] - s.mass_kg[0]
        assert got["m"] == pytest.approx(m, abs=span / 500)
        assert got["k"] == pytest.approx(k, rel=0.01)
        assert got["status"] == "ok"
        ref = _flight(record, got["m"], got["k"])
        assert got["apogee"] == pytest.approx(ref.h_s, rel=BOUND_H)
        assert got["apex-time"] == pytest.approx(ref.t_s, abs=BOUND_T)
        assert got["ideal-delay"] == pytest.approx(ref.ideal_delay_s, abs=BOUND_T)
        delays = sorted(record.motor.delays_s)
        mids = [(a + b) / 2 for a, b in itertools.pairwise(delays)]
        if ref.nearest_delay_s is not None and all(
            abs(ref.ideal_delay_s - c) > BOUND_T for c in mids
        ):
            assert got["nearest-delay"] == ref.nearest_delay_s
        assert f"{got['apogee']:.0f} m" in got["text"]
    assert _errors(desktop) == []


def test_readout_within_stated_error(desktop: Any, site: Path, results: Any) -> None:
    """The page's own interpolation (run in the browser) against the engine at every cell
    centre of the flying region, the worst place between nodes, for motors including the
    catalogue's worst (J825R, benches/site_interpolation.py) and one with a no-liftoff
    region (L400W)."""
    open_index(desktop, site)
    records = list(results)
    errors = measure(desktop, records, list(range(len(records))))
    cells = {
        r.designation: (len(r.nomogram.surfaces.mass_kg) - 1)
        * (len(r.nomogram.surfaces.k_kg_m) - 1)
        for r in records
    }
    for e in errors:
        # Measured over most of the chart: more centres than half the cells of the record's
        # grid (the edge cells are halved; no-liftoff regions have no centres).
        assert e.points > cells[e.designation] / 2, e
        assert e.apogee_rel < BOUND_H, e
        assert e.apex_time_s < BOUND_T, e
    l400 = next(e for e in errors if e.designation == "L400W")
    # Next to the no-liftoff region the page gives no reading rather than a wrong one.
    assert l400.unread > 0
    assert l400.unread < 0.05 * l400.points
    assert _errors(desktop) == []


def _engine_flags(record: Any, m: float, k: float) -> int:
    r = _flight(record, m, k)
    flags = 0
    if r.status != "apex":
        flags |= rocketgram.FLAG_NO_LIFTOFF
    if r.thrust_to_weight < 5.0:
        flags |= rocketgram.FLAG_LOW_THRUST_TO_WEIGHT
    if r.status == "apex" and r.max_mach > 0.8:
        flags |= rocketgram.FLAG_HIGH_MACH
    return flags


@pytest.mark.parametrize("designation", ["J350W", "K185W", "L400W"])
def test_masks_follow_the_engine(desktop: Any, site: Path, results: Any, designation: str) -> None:
    """Points 0.3 % of the chart to either side of each traced mask boundary (a fifth of a
    grid cell: the grid flags alone could not tell them apart): the page's readout flags and
    its drawn mask paths (SVG isPointInFill) agree with the engine there; and inside L400W's
    cells of rockets that sink back before burnout the readout says no liftoff."""
    import numpy as np

    from rocketgram.masks import mask_regions

    record = results.find(designation)
    nomo = record.nomogram
    s = nomo.surfaces
    lk0, lk1 = np.log10(s.k_kg_m[0]), np.log10(s.k_kg_m[-1])
    m0, m1 = s.mass_kg[0], s.mass_kg[-1]

    def unit(p: Any) -> Any:
        return np.column_stack(
            [(p[:, 0] - m0) / (m1 - m0), (np.log10(p[:, 1]) - lk0) / (lk1 - lk0)]
        )

    points: list[tuple[str, int, float, float]] = []
    for region in mask_regions(nomo):
        for piece in region.boundary:
            u = unit(piece.reshape(-1, 2)).reshape(-1, 4, 2)
            mid = 0.125 * (u[:, 0] + 3 * u[:, 1] + 3 * u[:, 2] + u[:, 3])
            tangent = u[:, 3] + u[:, 2] - u[:, 1] - u[:, 0]
            normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
            normal /= np.hypot(normal[:, 0], normal[:, 1])[:, None]
            for c, n in zip(mid[::3], normal[::3]):
                for side in (1.0, -1.0):
                    q = c + side * 0.003 * n
                    if np.all((q > 0.005) & (q < 0.995)):
                        m = m0 + q[0] * (m1 - m0)
                        k = 10.0 ** (lk0 + q[1] * (lk1 - lk0))
                        points.append((region.mask.name, region.mask.bit, m, k))
    assert len(points) >= 10
    _errors(desktop)
    _open(desktop, _chart(site, f"AeroTech-{designation}"))
    got = desktop.execute_script(
        """
        var f = RG.chart.frame(), s = RG.chart.surface;
        return arguments[0].map(function (p) {
          var paths = document.querySelectorAll('#chart path.mask[data-mask="' + p[0] + '"]');
          var fill = false, pt = new DOMPoint(f.x(p[2]), f.y(p[3]));
          paths.forEach(function (e) { fill = fill || e.isPointInFill(pt); });
          return [RG.surface.readout(s, p[2], p[3]).flags, fill];
        });
        """,
        points,
    )
    for (name, bit, m, k), (flags, fill) in zip(points, got):
        want = bool(_engine_flags(record, m, k) & bit)
        assert bool(flags & bit) == want, (name, m, k)
        assert fill == want, (name, m, k)
    if designation == "L400W":
        cells = s.no_liftoff.copy()
        inner = cells[1:-1, 1:-1] & cells[:-2, 1:-1] & cells[2:, 1:-1]
        inner &= cells[1:-1, :-2] & cells[1:-1, 2:]
        jj, ii = np.nonzero(inner)
        assert len(jj) > 10
        probe = [
            [float(s.mass_kg[i + 1]), float(s.k_kg_m[j + 1])] for j, i in zip(jj[::7], ii[::7])
        ]
        flags = desktop.execute_script(
            "return arguments[0].map(function (p) {"
            " return RG.surface.readout(RG.chart.surface, p[0], p[1]).flags; });",
            probe,
        )
        assert all(f & rocketgram.FLAG_NO_LIFTOFF for f in flags)
    assert _errors(desktop) == []


def _enter(driver: Any, mass: str, diameter: str, cd: str, units: str = "metric") -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    box = driver.find_element(By.ID, "rocket-box")
    if box.get_attribute("open") is None:  # folded to its summary once a rocket is given
        box.find_element(By.TAG_NAME, "summary").click()
    form = driver.find_element(By.ID, "rocket-form")
    Select(form.find_element(By.NAME, "units")).select_by_value(units)
    for name, value in (("mass", mass), ("diameter", diameter), ("cd", cd)):
        field = form.find_element(By.NAME, name)
        field.clear()
        field.send_keys(value)
    form.find_element(By.CSS_SELECTOR, "button[type=submit]").click()


def _guide(driver: Any) -> dict[str, dict[str, Any]]:
    from selenium.webdriver.support.ui import WebDriverWait

    WebDriverWait(driver, 20).until(
        lambda d: d.execute_script("return document.body.getAttribute('data-guide') === 'ready'")
    )
    out = {}
    for row in _rows(driver):
        cells = {"status": row.get_attribute("data-status"), "text": row.text}
        for key in ("apogee", "apex-time", "ideal-delay", "flags"):
            v = row.get_attribute(f"data-{key}")
            cells[key] = float(v) if v is not None else None
        out[row.get_attribute("data-slug")] = cells
    return out


def test_rocket_fills_the_guide_column(desktop: Any, site: Path, results: Any) -> None:
    _errors(desktop)
    _open(desktop, _index(site))
    desktop.execute_script("localStorage.clear()")
    _open(desktop, _index(site))
    _enter(desktop, "1200 g", "54", "0.55")
    guide = _guide(desktop)
    dry, d, cd = 1.2, 0.054, 0.55
    checked = 0
    for record in results:
        row = guide[f"AeroTech-{record.designation}"]
        s = record.nomogram.surfaces
        m = dry + record.motor.loaded_mass_kg
        k = record.site_density_kg_m3 * math.pi * d * d / 4 * cd
        inside = s.mass_kg[0] <= m <= s.mass_kg[-1] and s.k_kg_m[0] <= k <= s.k_kg_m[-1]
        if not inside:
            assert row["status"] == "off_chart", (record.designation, row)
            continue
        ref = rocketgram.flight(
            record.motor, mass=dry + record.motor.loaded_mass_kg, diameter=d, cd=cd
        )
        assert ref.k_site_kg_m == pytest.approx(k, rel=1e-12)
        assert row["status"] == "ok", (record.designation, row)
        assert row["apogee"] == pytest.approx(ref.h_s, rel=BOUND_H)
        assert row["apex-time"] == pytest.approx(ref.t_s, abs=BOUND_T)
        assert row["ideal-delay"] == pytest.approx(ref.ideal_delay_s, abs=BOUND_T)
        # The flags come from the traced regions: right up to the boundary.
        if ref.thrust_to_weight < 4.99:
            assert "T/W < 5" in row["text"]
        elif ref.thrust_to_weight > 5.01:
            assert "T/W < 5" not in row["text"]
        checked += 1
    assert checked >= 3

    # The URL carries the rocket: a fresh page (no storage) shows the same guide.
    url = desktop.current_url
    assert "mass=1.2kg" in url and "diameter=54mm" in url and "cd=0.55" in url
    desktop.execute_script("localStorage.clear()")
    _open(desktop, url)
    again = _guide(desktop)
    assert {s: g["apogee"] for s, g in again.items()} == {s: g["apogee"] for s, g in guide.items()}
    # Storage remembers the last rocket: the bare index shows it too.
    _open(desktop, _index(site))
    assert _guide(desktop)["AeroTech-J350W"]["apogee"] == guide["AeroTech-J350W"]["apogee"]

    # Imperial units: the same rocket in lb and in, heights in feet.
    _enter(desktop, "2.6455", "2.126", "0.55", units="imperial")
    imperial = _guide(desktop)
    j350 = imperial["AeroTech-J350W"]
    assert j350["apogee"] == pytest.approx(guide["AeroTech-J350W"]["apogee"], rel=1e-4)
    assert f"{j350['apogee'] / FT:.0f} ft" in j350["text"]
    assert _errors(desktop) == []


def test_rocket_is_marked_on_the_chart(desktop: Any, site: Path, results: Any) -> None:
    from selenium.webdriver.common.by import By

    record = results.find("J350W")
    _errors(desktop)
    _open(desktop, _chart(site, "AeroTech-J350W", "?mass=2.5kg&diameter=98mm&cd=0.6"))
    ro = desktop.find_element(By.ID, "readout")
    assert ro.get_attribute("data-source") == "rocket"
    m = 2.5 + record.motor.loaded_mass_kg
    assert float(ro.get_attribute("data-m")) == pytest.approx(m, rel=1e-12)
    ref = rocketgram.flight(record.motor, mass=m, diameter=0.098, cd=0.6)
    assert float(ro.get_attribute("data-apogee")) == pytest.approx(ref.h_s, rel=BOUND_H)
    dot = desktop.find_element(By.CSS_SELECTOR, "#chart .rocket-dot")
    p = desktop.execute_script(
        "return RG.chart.toPixel(arguments[0], arguments[1])", m, ref.k_site_kg_m
    )
    assert float(dot.get_attribute("cx")) == pytest.approx(p["x"], abs=0.01)
    assert float(dot.get_attribute("cy")) == pytest.approx(p["y"], abs=0.01)
    # The helper marks the same rocket's diameter and Cd.
    assert len(desktop.find_elements(By.CSS_SELECTOR, "#helper .rocket-dot")) == 2
    assert _errors(desktop) == []


def test_unit_parser_agrees_with_rocketgram(desktop: Any, site: Path) -> None:
    _open(desktop, _index(site))
    masses = ["1.5kg", "850 g", "12oz", "3.2 lb", "2lbs", "1e3g", " 4.5 kg ", "0.75"]
    diameters = ["54", "54mm", "2.1in", "5.4 cm", "0.054m", '3"', "1.5 inch"]
    got = desktop.execute_script(
        "return [arguments[0].map(function (t) { return RG.units.parseMass(t, 'metric'); }),"
        " arguments[1].map(function (t) { return RG.units.parseDiameter(t, 'metric'); })]",
        masses,
        diameters,
    )
    assert got[0] == pytest.approx([rocketgram.parse_mass(t) for t in masses], rel=1e-15)
    assert got[1] == pytest.approx([rocketgram.parse_diameter(t) for t in diameters], rel=1e-15)
    for bad in ("12 parsec", "kg", ""):
        message = desktop.execute_script(
            "try { RG.units.parseMass(arguments[0], 'metric'); return null; }"
            " catch (e) { return e.message; }",
            bad,
        )
        assert message, bad
        with pytest.raises(ValueError):
            rocketgram.parse_mass(bad)
    # Imperial: a bare number is lb and in.
    lb = desktop.execute_script("return RG.units.parseMass('2', 'imperial')")
    inch = desktop.execute_script("return RG.units.parseDiameter('3', 'imperial')")
    assert lb == pytest.approx(rocketgram.parse_mass("2 lb"), rel=1e-15)
    assert inch == pytest.approx(rocketgram.parse_diameter("3 in"), rel=1e-15)


def test_phone_and_desktop_layouts(desktop: Any, phone: Any, site: Path, results: Any) -> None:
    """Both sizes: nothing wider than the screen but the table (which scrolls in its box),
    the chart within the screen, a tap gives a readout; screenshots for a person to look at."""
    from selenium.webdriver.common.by import By

    out = _out_dir()
    query = "?mass=1.2kg&diameter=54mm&cd=0.55"
    for name, driver, width in (("1440x900", desktop, 1440), ("390x844", phone, 390)):
        _errors(driver)
        _open(driver, _index(site))
        driver.execute_script("localStorage.clear()")
        _open(driver, _index(site))
        assert driver.execute_script("return document.documentElement.scrollWidth") <= width
        driver.save_screenshot(str(out / f"index-{name}.png"))
        _open(driver, _index(site, query))
        _guide(driver)
        assert driver.execute_script("return document.documentElement.scrollWidth") <= width
        driver.save_screenshot(str(out / f"index-rocket-{name}.png"))

        _open(driver, _chart(site, "AeroTech-J350W"))
        svg = driver.find_element(By.CSS_SELECTOR, "#chart svg")
        assert svg.size["width"] <= width
        assert driver.execute_script("return document.documentElement.scrollWidth") <= width
        p = driver.execute_script("return RG.chart.toPixel(3.0, 0.002)")
        driver.execute_script("arguments[0].scrollIntoView({block: 'end'})", svg)
        if driver is phone:
            # A tap: the touch pointer's click pins the crosshair.
            from selenium.webdriver.common.actions.action_builder import ActionBuilder
            from selenium.webdriver.common.actions.interaction import POINTER_TOUCH
            from selenium.webdriver.common.actions.pointer_input import PointerInput

            rect = driver.execute_script(
                "var r = arguments[0].getBoundingClientRect(); return [r.left, r.top];", svg
            )
            touch = PointerInput(POINTER_TOUCH, "finger")
            actions = ActionBuilder(driver, mouse=touch)
            actions.pointer_action.move_to_location(int(rect[0] + p["x"]), int(rect[1] + p["y"]))
            actions.pointer_action.pointer_down().pointer_up()
            actions.perform()
        else:
            _hover(driver, 3.0, 0.002)
        ro = driver.find_element(By.ID, "readout")
        assert ro.get_attribute("data-source") == "pointer"
        assert float(ro.get_attribute("data-m")) == pytest.approx(3.0, abs=0.1)
        driver.save_screenshot(str(out / f"chart-readout-{name}.png"))

        _open(driver, _chart(site, "AeroTech-J350W", query))
        assert driver.find_element(By.ID, "readout").get_attribute("data-source") == "rocket"
        driver.save_screenshot(str(out / f"chart-rocket-{name}.png"))
        assert _errors(driver) == []
    assert len(list(out.glob("*.png"))) >= 8
