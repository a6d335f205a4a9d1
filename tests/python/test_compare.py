"""rocketgram against the SciPy reference of ``benches/compare.py`` (``solve_ivp`` DOP853 of the
same physics, with its own U.S. Standard Atmosphere 1976). Skipped where SciPy is not installed
(CI installs only the runtime and plot dependencies; ``pip install ".[compare]"`` adds it)."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from types import ModuleType

import numpy as np
import pytest

import rocketgram
from conftest import REPO, catalog_dir

pytest.importorskip("scipy")


def load_compare() -> ModuleType:
    path = REPO / "benches" / "compare.py"
    spec = importlib.util.spec_from_file_location("rocketgram_compare", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up here
    spec.loader.exec_module(module)
    return module


compare = load_compare()


def test_reference_atmosphere_matches_us76_tables() -> None:
    # US76 published densities at geometric heights (dissertation-digest.md §1.8), 4-5 digits.
    for z_m, rho in [
        (0.0, 1.2250),
        (1000.0, 1.1117),
        (5000.0, 0.73644),
        (10_000.0, 0.41352),
    ]:
        assert compare.us76_density(z_m) == pytest.approx(rho, rel=5e-5)


def test_reference_without_drag_is_the_closed_form() -> None:
    # A constant 100 N for 1 s on 2 kg, no drag, (almost) no propellant: uniform acceleration
    # a = F/m - g, then a ballistic coast, t_S = t_B + v_B/g and h_S = h_B + v_B^2/(2 g).
    # Gravity falls by 3e-5 over the 80 m climb, hence the tolerance.
    t = np.array([0.0, 1e-9, 1.0, 1.0 + 1e-9])
    f = np.array([0.0, 100.0, 100.0, 0.0])
    rocket = compare.Rocket("no drag", 2.0, 0.05, 0.0)
    apex = compare.reference_apex(t, f, 1e-9, rocket)
    a = 100.0 / 2.0 - compare.G0
    v_b, h_b = a * 1.0, 0.5 * a
    assert apex.t_s == pytest.approx(1.0 + v_b / compare.G0, rel=1e-4)
    assert apex.h_s == pytest.approx(h_b + v_b**2 / (2 * compare.G0), rel=1e-4)


def test_rocketgram_agrees_with_the_scipy_reference() -> None:
    # The README rocket on the J350W .eng file, at 1400 m: varying density and gravity.
    case = next(c for c in compare.CASES if c.label == "J350W")
    motor = rocketgram.read_motor_file(catalog_dir() / case.file)
    rocket = case.rockets[0]
    assert rocket.site_altitude_m > 0.0
    ref = compare.reference_apex(motor.time_s, motor.thrust_n, motor.propellant_mass_kg, rocket)
    got = compare.rocketgram_apex(motor, rocket)
    assert math.isfinite(ref.h_s) and ref.h_s > 100.0
    assert abs(got.h_s / ref.h_s - 1.0) <= compare.TOLERANCE
    assert abs(got.t_s / ref.t_s - 1.0) <= compare.TOLERANCE


def test_array_check_is_bit_exact() -> None:
    # The script's flights-vs-flight check on a real array: the rocket itself is sample 0, all
    # masses differ (no lanes), and one ulp changed in a checked apogee is caught.
    case = next(c for c in compare.CASES if c.label == "J350W")
    motor = rocketgram.read_motor_file(catalog_dir() / case.file)
    rocket = case.rockets[0]
    masses, cds = compare.scattered_rockets(rocket)
    assert (masses[0], cds[0]) == (rocket.mass_kg, rocket.cd)
    assert len(np.unique(masses)) == compare.ARRAY_ROCKETS
    assert np.all(np.abs(masses / rocket.mass_kg - 1.0) <= compare.ARRAY_MASS_SPREAD)
    array = compare.rocketgram_array(motor, rocket, masses, cds)
    assert compare.array_equals_single_flights(motor, rocket, masses, cds, array)
    i = compare.ARRAY_CHECKED[-1]
    h_s = array.h_s.copy()
    h_s[i] = np.nextafter(h_s[i], np.inf)
    tampered = dataclasses.replace(array, h_s=h_s)
    assert not compare.array_equals_single_flights(motor, rocket, masses, cds, tampered)
