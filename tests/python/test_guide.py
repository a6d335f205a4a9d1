"""The motor guide from Python (issue 16): the rocket, drag tables, ``guide()`` against single
``flight()`` runs, the ranges, Monte Carlo, the tables in both unit systems, and the errors a
user reads."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import rocketgram
from conftest import REPO

FIXTURES = REPO / "tests" / "it" / "fixtures" / "handmade"
FOOT = 0.3048
POUND = 0.45359237


@pytest.fixture(scope="module")
def rocket() -> rocketgram.Rocket:
    return rocketgram.Rocket(
        dry_mass="1.2kg", diameter="54mm", cd=0.55, mount_diameter="38mm", name="Test 54"
    )


def test_rocket_in_units_and_from_toml() -> None:
    r = rocketgram.Rocket(
        dry_mass="42oz",
        diameter="2.6in",
        cd=0.6,
        mount_diameter=0.038,
        rail_length="6ft",
        cd_uncertainty="10%",
        dry_mass_uncertainty="2oz",
    )
    assert r.dry_mass_kg == pytest.approx(42 * POUND / 16, rel=1e-12)
    assert r.diameter_m == pytest.approx(2.6 * 0.0254, rel=1e-12)
    assert r.rail_length_m == pytest.approx(6 * FOOT, rel=1e-12)
    assert r.cd_uncertainty == pytest.approx(0.06, rel=1e-12)
    assert r.dry_mass_uncertainty_kg == pytest.approx(2 * POUND / 16, rel=1e-12)
    # K = rho pi d^2/4 Cd, and its range from Cd +- 10 %.
    k = 1.225 * math.pi * r.diameter_m**2 / 4 * 0.6
    assert r.k_kg_m(1.225) == pytest.approx(k, rel=1e-14)
    lo, hi = r.k_range_kg_m(1.225)
    assert (lo, hi) == pytest.approx((0.9 * k, 1.1 * k), rel=1e-12)
    t = rocketgram.Rocket.from_toml(FIXTURES / "rocket_digitised.toml", rail_length="2m")
    assert t.name == "Hand-digitised 54"
    assert t.rail_length_m == 2.0
    assert t.cd == pytest.approx(0.48)
    pts = t.cd_points
    assert pts is not None and pts.shape == (8, 2) and np.all(np.diff(pts[:, 0]) > 0)


def test_rocket_errors_name_the_key_and_line() -> None:
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.Rocket.from_toml(FIXTURES / "rocket_typo.toml")
    assert e.value.parameter == "mount_diamter"
    assert e.value.line == 4  # type: ignore[attr-defined]
    assert "did you mean `mount_diameter`" in str(e.value)
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.Rocket(dry_mass="1.2 kgg", diameter="54mm", cd=0.5, mount_diameter="38mm")
    assert e.value.parameter == "dry_mass" and "unknown mass unit `kgg`" in str(e.value)
    with pytest.raises(rocketgram.InvalidValueError, match="mount diameter"):
        rocketgram.Rocket(dry_mass=1.0, diameter="54mm", cd=0.5, mount_diameter="75mm")
    with pytest.raises(rocketgram.InvalidValueError, match="cd"):
        rocketgram.Rocket(dry_mass=1.0, diameter="54mm", mount_diameter="38mm")


def test_drag_tables_of_each_format(tmp_path: Path) -> None:
    ras = rocketgram.read_drag_table(FIXTURES / "drag_rasaero.csv")
    assert ras.format == "rasaero" and ras.points.shape == (14, 2)
    assert ras.cd_at(1.1) == pytest.approx(0.72)
    assert ras.power_on is not None and ras.power_on[0, 1] == pytest.approx(0.46)
    ork = rocketgram.read_drag_table(FIXTURES / "drag_openrocket.csv")
    assert ork.format == "openrocket" and np.all(ork.points[:, 1] < 0.6)
    dig = rocketgram.read_drag_table(FIXTURES / "drag_digitised.csv")
    assert any("merged 2 repeated" in n for n in dig.notes)
    bad = tmp_path / "bad.csv"
    bad.write_text("Mach,Cd\n0.1,0.5\nabc,0.6\n")
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.read_drag_table(bad)
    assert e.value.parameter == "Mach"
    assert e.value.line == 3  # type: ignore[attr-defined]
    assert str(e.value).endswith(":3: column `Mach` (column 1): `abc` is not a number")


def test_guide_entries_are_single_flights(
    catalog: rocketgram.Catalog, rocket: rocketgram.Rocket
) -> None:
    g = rocketgram.guide(catalog, rocket, manufacturer="AeroTech", site_altitude="1400m")
    assert len(g) > 20 and g.site_altitude_m == 1400.0
    apogees = [e.apogee_m for e in g if e.apogee_m is not None]
    assert apogees == sorted(apogees)
    for name in ["J350W", "H130W", "I218R"]:
        e = g.find(name)
        motor = catalog.find(name, manufacturer="AeroTech")
        f = rocketgram.flight(
            motor,
            mass=rocket.dry_mass_kg + motor.loaded_mass_kg,
            diameter=0.054,
            cd=0.55,
            site_altitude=1400.0,
        )
        assert e.liftoff_mass_kg == f.liftoff_mass_kg
        assert (e.apogee_m, e.apex_time_s, e.max_mach) == (f.h_s, f.t_s, f.max_mach)
        assert e.ideal_delay_s == f.ideal_delay_s
        assert e.thrust_to_weight == f.thrust_to_weight
        assert e.status == "ok" if e.ok else e.concerns
        assert e.delays_s == motor.delays_s


def test_ranges_bands_and_tables(catalog: rocketgram.Catalog) -> None:
    r = rocketgram.Rocket(
        dry_mass="1.2kg",
        diameter="54mm",
        cd=0.55,
        mount_diameter="38mm",
        cd_uncertainty="10%",
        dry_mass_uncertainty="100g",
    )
    g = rocketgram.guide(
        catalog,
        r,
        motors=["H130W", "J350W"],
        manufacturer="AeroTech",
        monte_carlo=500,
        seed=3,
        ceiling="2000m",
    )
    again = rocketgram.guide(
        catalog,
        r,
        motors=["H130W", "J350W"],
        manufacturer="AeroTech",
        monte_carlo=500,
        seed=3,
        ceiling="2000m",
    )
    for e, e2 in zip(g, again):
        assert e.mc_apogee_m == e2.mc_apogee_m
        lo, hi, method = e.apogee_range_m or (0.0, 0.0, "")
        assert method in ("corners", "edge_search", "sampled")
        assert e.apogee_m is not None and lo < e.apogee_m < hi
        assert e.mc_samples == (500, 500)
    j = g.find("J350W")
    assert "over_ceiling" in j.status or "may_exceed_ceiling" in j.status
    # Both unit systems from the same flights.
    metric = g.records()
    imperial = g.records(units="imperial")
    for m, i in zip(metric, imperial):
        assert i["apogee_ft"] == pytest.approx(m["apogee_m"] / FOOT, rel=1e-12)  # type: ignore[operator]
        assert i["liftoff_mass_lb"] == pytest.approx(m["liftoff_mass_kg"] / POUND, rel=1e-12)  # type: ignore[operator]
    csv = g.to_csv(units="imperial").splitlines()
    assert csv[0].startswith("manufacturer,designation") and len(csv) == len(g) + 1
    doc = json.loads(g.to_json())
    assert doc["version"] == 1 and len(doc["entries"]) == len(g)
    text = g.table(units="imperial")
    assert "apogee ft" in text and "AeroTech J350W" in text
    assert str(g) == g.table()


def test_to_dataframe(catalog: rocketgram.Catalog, rocket: rocketgram.Rocket) -> None:
    pd = pytest.importorskip("pandas")
    g = rocketgram.guide(catalog, rocket, manufacturer="AeroTech", impulse_class="H")
    df = g.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == len(g)
    assert list(df["designation"]) == [e.designation for e in g]


def test_guide_errors(catalog: rocketgram.Catalog, rocket: rocketgram.Rocket) -> None:
    odd = rocketgram.Rocket(dry_mass=1.0, diameter="54mm", cd=0.5, mount_diameter="41mm")
    with pytest.raises(rocketgram.MotorLookupError, match="nearest mount sizes: 38 mm"):
        rocketgram.guide(catalog, odd)
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.guide(catalog, rocket, sort="height")
    assert e.value.parameter == "sort"
    with pytest.raises(rocketgram.InvalidValueError, match="temperature"):
        rocketgram.guide(catalog, rocket, temperature="30")
    with pytest.raises(rocketgram.MotorLookupError):
        rocketgram.guide(catalog, rocket, motors=["K185W"])


def test_flight_with_a_table_and_ranges(j350w: rocketgram.Motor) -> None:
    f = rocketgram.flight(
        j350w,
        mass=2.0,
        diameter=0.054,
        cd_table=FIXTURES / "drag_rasaero.csv",
        cd_uncertainty="10%",
        mass_uncertainty="100g",
    )
    lo, hi, _ = f.apogee_range_m or (0.0, 0.0, "")
    assert lo < f.h_s < hi
    t_lo, t_hi, _ = f.ideal_delay_range_s or (0.0, 0.0, "")
    assert t_lo < f.ideal_delay_s < t_hi
    plain = rocketgram.flight(j350w, mass=2.0, diameter=0.054, cd=0.52)
    assert plain.apogee_range_m is None
