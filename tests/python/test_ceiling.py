"""Safety limits under a ceiling from Python (issue 17): ``limits()`` against single
``flight()`` runs on both sides of each edge, the same numbers as ``rocketgram limits --json``,
and the errors a user reads."""

from __future__ import annotations

import json
import subprocess

import pytest

import rocketgram
from conftest import catalog_dir, cli_binary

SIDE = 1e-3


@pytest.fixture(scope="module")
def h128w(catalog: rocketgram.Catalog) -> rocketgram.Motor:
    return catalog.find("H128W", manufacturer="AeroTech")


def apogee(motor: rocketgram.Motor, mass: float, k: float) -> float:
    r = rocketgram.flight(motor, mass=mass, k=k)
    return r.h_s if r.status == "apex" else 0.0


def test_lightest_safe_mass_is_the_crossing_of_single_flights(j350w: rocketgram.Motor) -> None:
    lim = rocketgram.limits(j350w, ceiling="1500m")
    assert lim.ceiling_m == 1500.0 and lim.diameter_m is None
    crossings = 0
    for row in lim.table:
        assert row.cd is None
        if row.every_mass_under:
            assert apogee(j350w, lim.mass_range_kg[0], row.k_kg_m) < 1500.0
        elif row.lightest_kg is not None:
            m = row.lightest_kg
            assert apogee(j350w, m, row.k_kg_m) == pytest.approx(1500.0, rel=1e-8)
            assert apogee(j350w, m * (1 - SIDE), row.k_kg_m) > 1500.0
            assert apogee(j350w, m * (1 + SIDE), row.k_kg_m) < 1500.0
            crossings += 1
    assert crossings >= 3
    # The ceiling's line: Bezier pieces whose support points are flights at the ceiling.
    line = lim.line
    assert line.quantity == "apogee" and line.target == 1500.0 and line.pieces
    for mass, k in line.pieces[0].support[::5]:
        assert apogee(j350w, mass, k) == pytest.approx(1500.0, rel=1e-8)
    assert line.pieces[0].control.shape[1:] == (4, 2)


def test_cd_margin_and_delay_band(h128w: rocketgram.Motor) -> None:
    rocket = rocketgram.Rocket(dry_mass="1.2kg", diameter="54mm", cd=0.55, mount_diameter="38mm")
    lim = rocketgram.limits(h128w, ceiling=500.0, rocket=rocket, delay="6s")
    r = lim.rocket
    assert r is not None and r.over and r.cd == 0.55
    assert r.cd_at_ceiling is not None and r.relative_error is not None
    mass = 1.2 + h128w.loaded_mass_kg
    fly = rocketgram.flight(h128w, mass=mass, diameter=0.054, cd=r.cd_at_ceiling)
    assert fly.h_s == pytest.approx(500.0, rel=1e-8)
    assert rocketgram.flight(h128w, mass=mass, diameter=0.054, cd=0.55).h_s == r.apogee_m
    assert r.relative_error == pytest.approx(r.cd_at_ceiling / 0.55 - 1, rel=1e-12)
    # The table is by Cd at the rocket's diameter, its own Cd among the rows.
    assert lim.diameter_m == pytest.approx(0.054)
    assert 0.55 in [row.cd for row in lim.table]
    # The delay band: window edges are flights coasting delay -/+ 1 s.
    assert lim.delay is not None and lim.delay.tolerance_s == 1.0
    edges = 0
    for row in lim.table:
        for lo, hi in row.delay_window_kg:
            for edge in (lo, hi):
                if edge in lim.mass_range_kg:
                    continue
                f = rocketgram.flight(h128w, mass=edge, k=row.k_kg_m)
                assert abs(f.ideal_delay_s - 6.0) == pytest.approx(1.0, abs=1e-7)
                edges += 1
    assert edges >= 8


def test_the_same_numbers_as_the_cli(h128w: rocketgram.Motor) -> None:
    binary = cli_binary()
    if binary is None:
        pytest.skip("no rocketgram binary (cargo build -p rocketgram-cli)")
    args = ["--ceiling", "500m", "--mass", "1.5kg", "--k", "0.002", "--site-altitude", "1400m"]
    out = subprocess.run(
        [str(binary), "--catalog", str(catalog_dir()), "limits", "--motor", "H128W", *args]
        + ["--manufacturer", "AeroTech", "--json"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    cli = json.loads(out)
    lim = rocketgram.limits(h128w, ceiling="500m", mass=1.5, k=0.002, site_altitude="1400m")
    assert lim.rocket is not None
    assert cli["rocket"]["cd_at_ceiling"] is None
    assert cli["rocket"]["k_at_ceiling_kg_m"] == lim.rocket.k_at_ceiling_kg_m
    assert [r["lightest_kg"] for r in cli["table"]] == [r.lightest_kg for r in lim.table]


def test_errors_name_the_parameter(j350w: rocketgram.Motor) -> None:
    for bad in (-100.0, 0.0, float("nan"), "-5m"):
        with pytest.raises(rocketgram.InvalidValueError) as e:
            rocketgram.limits(j350w, ceiling=bad)
        assert e.value.parameter == "ceiling"
        assert "above 0 m" in str(e.value) or "not a finite number" in str(e.value)
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.limits(j350w)
    assert e.value.parameter == "ceiling" and "no ceiling" in str(e.value)
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.limits(j350w, ceiling=1000.0, mass=60.0, k=0.001)
    assert e.value.parameter == "mass"
    assert str(e.value).startswith("the motor cannot fly a liftoff mass of 60 kg")
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.limits(j350w, ceiling=1000.0, delay=0.0)
    assert e.value.parameter == "delay"
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.limits(j350w, ceiling=1000.0, k_values=[0.001] * 101)
    assert "at most 100" in str(e.value)
