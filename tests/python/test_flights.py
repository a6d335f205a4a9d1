"""``rocketgram.flights``, the vectorised flight, against one ``rocketgram.flight`` call per
rocket (the engine's own single flight, bit for bit), with numpy broadcasting, the drag given
both ways, the statuses, and its errors."""

from __future__ import annotations

import numpy as np
import pytest

import rocketgram

FIELDS = [
    "t_0",
    "t_b",
    "h_b",
    "v_b",
    "t_s",
    "h_s",
    "ideal_delay_s",
    "max_velocity_m_s",
    "max_mach",
    "thrust_to_weight",
]


def test_flights_equal_single_flights(j350w: rocketgram.Motor) -> None:
    # A mass column against a K row: a 6 x 5 grid; 60 kg lifts off on the peak thrust and
    # sinks back before burnout, 200 kg stays on the pad.
    masses = np.array([1.8, 2.5, 4.0, 6.0, 60.0, 200.0])[:, None]
    ks = np.geomspace(1e-4, 2e-2, 5)[None, :]
    settings = {"site_altitude": 1400.0, "temperature_offset": 5.0}
    grid = rocketgram.flights(j350w, mass=masses, k=ks, **settings)
    assert grid.h_s.shape == grid.status.shape == (6, 5)
    statuses = set()
    for i in range(6):
        for j in range(5):
            one = rocketgram.flight(j350w, mass=masses[i, 0], k=ks[0, j], **settings)
            statuses.add(one.status)
            assert grid.status[i, j] == one.status
            for name in FIELDS:
                assert getattr(grid, name)[i, j] == getattr(one, name), (name, i, j)
    assert statuses == {"apex", "sinks_before_burnout", "no_liftoff"}
    assert (grid.h_s[:4] > 0).all() and np.isfinite(grid.h_s).all()


def test_flights_from_diameter_and_cd(j350w: rocketgram.Motor) -> None:
    rng = np.random.default_rng(7)
    cd = rng.uniform(0.4, 0.8, 200)
    mass = rng.uniform(2.5, 5.0, 200)
    out = rocketgram.flights(j350w, mass=mass, diameter=0.098, cd=cd, model="curve")
    assert out.h_s.shape == (200,)
    for i in [0, 57, 199]:
        one = rocketgram.flight(j350w, mass=mass[i], diameter=0.098, cd=cd[i], model="curve")
        assert out.h_s[i] == one.h_s and out.t_s[i] == one.t_s
        assert out.k[i] == one.k_site_kg_m


def test_flights_errors(j350w: rocketgram.Motor) -> None:
    with pytest.raises(rocketgram.InvalidValueError, match="do not broadcast") as e:
        rocketgram.flights(j350w, mass=np.ones(3) * 3, k=np.ones(4) * 1e-3)
    assert e.value.parameter == "mass"
    with pytest.raises(rocketgram.InvalidValueError) as e:
        rocketgram.flights(j350w, mass=[3.0, 0.1], k=1e-3)
    assert "mass" in str(e.value)
    with pytest.raises(rocketgram.InvalidValueError, match="not both"):
        rocketgram.flights(j350w, mass=3.0, k=1e-3, diameter=0.1, cd=0.5)
    with pytest.raises(rocketgram.InvalidValueError, match="needs cd"):
        rocketgram.flights(j350w, mass=3.0, diameter=0.1)
    with pytest.raises(TypeError):
        rocketgram.flights(j350w, mass=3.0, k=1e-3, stepz=3)


def test_the_prepared_motor_is_reused_only_for_the_same_settings(
    catalog: rocketgram.Catalog,
) -> None:
    # A motor object keeps the flight model of its last settings; a call with other settings
    # must not get it. Each answer equals that of a fresh motor object (nothing cached).
    motor = catalog.find("J350W")
    calls = [
        {"site_altitude": 0.0},
        {"site_altitude": 1400.0},
        {"site_altitude": 1400.0, "temperature_offset": 10.0},
        {"site_altitude": 1400.0, "model": "curve"},
        {"site_altitude": 0.0},
    ]
    apogees = []
    for settings in calls:
        fresh = catalog.find("J350W")
        cached = rocketgram.flight(motor, mass=3.0, k=1e-3, **settings)
        assert cached.h_s == rocketgram.flight(fresh, mass=3.0, k=1e-3, **settings).h_s
        apogees.append(cached.h_s)
    assert len(set(apogees)) == 4 and apogees[0] == apogees[-1]
