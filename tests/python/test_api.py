"""The public API against independent sources: the motor files' own data, the closed form of
the ``fm`` model, the US Standard Atmosphere 1976 tables, the CLI's JSON, the engine itself."""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rocketgram
from conftest import catalog_dir, cli_binary

G0 = 9.80665


def test_all_names_exist() -> None:
    for name in rocketgram.__all__:
        assert hasattr(rocketgram, name), name


def test_catalog_find_and_filter(catalog: rocketgram.Catalog) -> None:
    assert len(catalog) > 1000
    j = catalog.find("J350W")
    assert j.designation == "J350W"
    assert j.manufacturer == "AeroTech"
    at_j = catalog.motors(manufacturer="AeroTech", impulse_class="J")
    assert at_j and all(m.impulse_class == "J" and m.manufacturer == "AeroTech" for m in at_j)
    # The class letter bounds the total impulse: J is 640..1280 N s (allowing file slop).
    assert sum(640 < m.total_impulse_ns <= 1280 for m in at_j) >= 0.9 * len(at_j)
    d38 = catalog.motors(diameter_mm=38.0)
    assert d38 and all(abs(m.diameter_m * 1e3 - 38.0) <= 0.6 for m in d38)


def test_motor_data_from_its_curve(j350w: rocketgram.Motor) -> None:
    t, f = j350w.time_s, j350w.thrust_n
    assert t.dtype == np.float64 and t.shape == f.shape and t.ndim == 1
    impulse = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))  # trapezoid
    assert j350w.total_impulse_ns == pytest.approx(impulse, rel=1e-12)
    assert j350w.burn_time_s == t[-1]
    assert j350w.peak_thrust_n == f.max()
    assert j350w.average_thrust_n == pytest.approx(impulse / t[-1], rel=1e-12)
    assert 640 < j350w.total_impulse_ns <= 1280  # a J
    assert j350w.curves[0].selected and j350w.curves[0].path
    assert 0 < j350w.propellant_mass_kg < j350w.loaded_mass_kg


def test_read_motor_file_matches_catalogue(j350w: rocketgram.Motor) -> None:
    curve = j350w.curves[0]
    m = rocketgram.read_motor_file(Path(curve.path))
    np.testing.assert_array_equal(m.time_s, curve.time_s)
    np.testing.assert_array_equal(m.thrust_n, curve.thrust_n)
    assert m.propellant_mass_kg == curve.propellant_mass_kg


def fm_closed_form(motor: rocketgram.Motor, mass: float, k: float) -> tuple[float, float]:
    """physics.md §3, computed here independently of the engine."""
    f, tb, mp = motor.average_thrust_n, motor.burn_time_s, motor.propellant_mass_kg
    m0 = mass - mp
    ms = m0 + mp / 2
    a, b = math.sqrt(k / (2 * ms)), math.sqrt(f / ms - G0)
    vb = b / a * math.tanh(a * b * tb)
    hb = math.log(math.cosh(a * b * tb)) / a**2
    a2, b2 = math.sqrt(k / (2 * m0)), math.sqrt(G0)
    ts = tb + math.atan(a2 * vb / b2) / (a2 * b2)
    hs = hb + m0 / k * math.log1p(k * vb**2 / (2 * m0 * G0))
    return hs, ts


@pytest.mark.parametrize(("mass", "k"), [(4.5, 0.01), (2.0, 0.004), (8.0, 0.05)])
def test_fm_against_closed_form(j350w: rocketgram.Motor, mass: float, k: float) -> None:
    r = rocketgram.flight(j350w, mass=mass, k=k, model="fm")
    hs, ts = fm_closed_form(j350w, mass, k)
    assert r.status == "apex"
    assert r.h_s == pytest.approx(hs, rel=1e-9)
    assert r.t_s == pytest.approx(ts, rel=1e-9)
    assert r.ideal_delay_s == pytest.approx(ts - j350w.burn_time_s, rel=1e-9)
    nearest = min(j350w.delays_s, key=lambda d: abs(d - r.ideal_delay_s))
    assert r.nearest_delay_s == nearest
    assert r.delay_error_s == pytest.approx(nearest - r.ideal_delay_s)


def test_body_drag_uses_site_density(j350w: rocketgram.Motor) -> None:
    r = rocketgram.flight(j350w, mass=4.5, diameter=0.12, cd=0.75)
    area = math.pi * 0.12**2 / 4
    assert r.site_density_kg_m3 == pytest.approx(1.225, rel=1e-4)
    assert r.k_site_kg_m == pytest.approx(r.site_density_kg_m3 * area * 0.75, rel=1e-12)


@pytest.mark.parametrize("model", ["atmosphere", "curve", "fm"])
def test_flight_equals_cli_json(j350w: rocketgram.Motor, model: str) -> None:
    exe = cli_binary()
    if exe is None:
        pytest.skip("rocketgram CLI not built (cargo build -p rocketgram-cli)")
    out = subprocess.run(
        [
            str(exe),
            "--catalog",
            str(catalog_dir()),
            "flight",
            "--motor",
            "J350W",
            "--manufacturer",
            "AeroTech",
            "--mass",
            "4.5kg",
            "--diameter",
            "120mm",
            "--cd",
            "0.75",
            "--site-altitude",
            "1400m",
            "--model",
            model,
            "--json",
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    cli = json.loads(out)
    r = rocketgram.flight(
        j350w, mass=4.5, diameter=0.12, cd=0.75, site_altitude=1400.0, model=model
    )
    apex = cli["apex"]
    for name in (
        "t_0",
        "t_b",
        "h_b",
        "v_b",
        "t_s",
        "h_s",
        "max_velocity_m_s",
        "max_mach",
        "thrust_to_weight",
    ):
        assert getattr(r, name) == apex[name], name
    for name in (
        "liftoff_mass_kg",
        "k_site_kg_m",
        "ideal_delay_s",
        "nearest_delay_s",
        "delay_error_s",
        "site_density_kg_m3",
    ):
        assert getattr(r, name) == cli[name], name
    assert cli["model"] == r.model == model
    assert len(r.warnings) == len(cli["warnings"])


def test_steps_equal_cli_json(j350w: rocketgram.Motor) -> None:
    """The flight settings the two sides share (one settings type in the bindings, one clap
    definition): coarse steps change the result, and identically on both sides."""
    exe = cli_binary()
    if exe is None:
        pytest.skip("rocketgram CLI not built (cargo build -p rocketgram-cli)")
    out = subprocess.run(
        [
            str(exe),
            "--catalog",
            str(catalog_dir()),
            "flight",
            "--motor",
            "J350W",
            "--manufacturer",
            "AeroTech",
            "--mass",
            "4.5kg",
            "--k",
            "0.01",
            "--steps",
            "8",
            "--segment-steps",
            "2",
            "--gravity",
            "constant",
            "--rho",
            "1.1",
            "--json",
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    cli = json.loads(out)
    coarse = rocketgram.flight(
        j350w, mass=4.5, k=0.01, steps=8, segment_steps=2, gravity="constant", rho=1.1
    )
    assert coarse.h_s == cli["apex"]["h_s"] and coarse.t_s == cli["apex"]["t_s"]
    fine = rocketgram.flight(j350w, mass=4.5, k=0.01, gravity="constant", rho=1.1)
    assert coarse.h_s != fine.h_s


def test_settings_keywords_are_checked(j350w: rocketgram.Motor) -> None:
    with pytest.raises(TypeError, match=r"flight\(\) got an unexpected keyword argument 'grid'"):
        rocketgram.flight(j350w, mass=4.5, k=0.01, grid=8)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="site_altitude"):
        rocketgram.flight(j350w, mass=4.5, k=0.01, site_altitude="high")  # type: ignore[arg-type]
    with pytest.raises(rocketgram.InvalidValueError, match="gravity") as e:
        rocketgram.surface(j350w, grid=4, gravity="flat")  # type: ignore[arg-type]
    assert e.value.parameter == "gravity"


def test_surface_axes_are_the_nomogram_axes(j350w: rocketgram.Motor) -> None:
    """surface() and nomogram() build the chart axes in one place (core's nomogram::axes)."""
    kwargs: dict[str, object] = {"grid": (10, 7), "k_scale": "linear", "site_altitude": 900.0}
    s = rocketgram.surface(j350w, **kwargs)  # type: ignore[arg-type]
    n = rocketgram.nomogram(j350w, **kwargs).surfaces  # type: ignore[arg-type]
    np.testing.assert_array_equal(s.mass_kg, n.mass_kg)
    np.testing.assert_array_equal(s.k_kg_m, n.k_kg_m)
    np.testing.assert_array_equal(s.apogee_m, n.apogee_m)
    assert s.k_scale == n.k_scale == "linear"
    # The default mass axis starts at 1.2 times the loaded motor (physics.md §5).
    assert s.mass_kg[0] == pytest.approx(1.2 * j350w.loaded_mass_kg, rel=1e-12)
    with pytest.raises(rocketgram.InvalidValueError, match="K grid points"):
        rocketgram.surface(j350w, grid=(8, 1025))
    with pytest.raises(rocketgram.InvalidValueError, match="extra apogee line"):
        rocketgram.nomogram(j350w, grid=8, extra_apogee=[-3.0])


def test_default_grid_is_the_clis(j350w: rocketgram.Motor) -> None:
    """The default grid has one home (core's nomogram::DEFAULT_GRID_POINTS): surface() uses it
    and the CLI's ``--grid`` shows it as its default."""
    n = rocketgram.DEFAULT_GRID_POINTS
    s = rocketgram.surface(j350w)
    assert s.apogee_m.shape == (n, n) == (len(s.mass_kg), len(s.k_kg_m))
    exe = cli_binary()
    if exe is None:
        pytest.skip("rocketgram CLI not built (cargo build -p rocketgram-cli)")
    out = subprocess.run(
        [str(exe), "nomograms", "--help"], capture_output=True, text=True, check=True
    ).stdout
    grid_help = out[out.index("--grid") :].split("--threads")[0]
    assert f"[default: {n}]" in grid_help


def test_delay_texts(catalog: rocketgram.Catalog, j350w: rocketgram.Motor) -> None:
    # The J350W's catalogue delays are "4,6,8,10,12,14" (ThrustCurve.org metadata).
    assert j350w.delays_s == [4.0, 6.0, 8.0, 10.0, 12.0, 14.0] and not j350w.plugged
    assert j350w.delays_list == "4,6,8,10,12,14"
    assert j350w.delays_text == "4, 6, 8, 10, 12, 14 s"
    # A motor sold plugged as well; one of its data files says plugged only ("P").
    motors = catalog.motors(manufacturer="AeroTech")
    both = next(m for m in motors if m.plugged and m.delays_s)
    assert both.delays_list.endswith(",P") and both.delays_text.endswith(" s, or plugged")


def test_trajectory_arrays(j350w: rocketgram.Motor) -> None:
    r = rocketgram.flight(j350w, mass=4.5, k=0.01, trajectory=True)
    traj = r.trajectory
    assert traj is not None and len(traj) > 10
    t, h, v = traj.t_s, traj.h_m, traj.v_m_s
    assert t.shape == h.shape == v.shape == traj.mass_kg.shape == (len(traj),)
    assert np.all(np.diff(t) >= 0)
    assert h.max() == pytest.approx(r.h_s, rel=1e-6)
    assert traj.mass_kg[0] == pytest.approx(4.5)
    assert traj.mass_kg[-1] == pytest.approx(4.5 - j350w.propellant_mass_kg)
    assert rocketgram.flight(j350w, mass=4.5, k=0.01).trajectory is None


def test_keyword_only(j350w: rocketgram.Motor) -> None:
    with pytest.raises(TypeError):
        rocketgram.flight(j350w, 4.5)  # type: ignore[misc]
    with pytest.raises(TypeError):
        rocketgram.surface(j350w, 16)  # type: ignore[misc]


def test_standard_density_against_us76_table() -> None:
    # U.S. Standard Atmosphere 1976, Table I (geometric altitude): 1.2250, 1.1117, 0.73643.
    rho = rocketgram.standard_density([0.0, 1000.0, 5000.0])
    np.testing.assert_allclose(rho, [1.2250, 1.1117, 0.73643], rtol=2e-4)


def test_surface_shapes_and_monotonic_in_k(j350w: rocketgram.Motor) -> None:
    s = rocketgram.surface(j350w, grid=(12, 9))
    assert s.mass_kg.shape == (12,) and s.k_kg_m.shape == (9,)
    for grid in (s.apogee_m, s.apex_time_s, s.coast_time_s, s.flags, s.no_liftoff):
        assert grid.shape == (9, 12)
    assert s.k_scale == "log"
    ratios = s.k_kg_m[1:] / s.k_kg_m[:-1]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-12)
    flying = ~s.no_liftoff
    for i in range(12):
        col = s.apogee_m[flying[:, i], i]
        assert np.all(np.diff(col) < 0), "h_S falls with K at fixed mass"
        col_t = s.apex_time_s[flying[:, i], i]
        assert np.all(np.diff(col_t) < 0), "t_S falls with K at fixed mass"
    # A grid value is the engine's flight at that point.
    j, i = 4, 6
    r = rocketgram.flight(j350w, mass=float(s.mass_kg[i]), k=float(s.k_kg_m[j]))
    assert s.apogee_m[j, i] == r.h_s
    assert s.apex_time_s[j, i] == r.t_s
    # Flags agree with the flight's own numbers.
    assert bool(s.low_thrust_to_weight[j, i]) == (r.thrust_to_weight < 5)
    assert bool(s.high_mach[j, i]) == (r.max_mach > 0.8)
    assert s.flags.dtype == np.uint8


def test_nomogram_lines_lie_on_the_surface(j350w: rocketgram.Motor) -> None:
    nomo = rocketgram.nomogram(j350w, grid=24)
    assert nomo.apogee_lines and nomo.apex_time_lines
    assert len(nomo.delay_lines) == len(j350w.delays_s)
    assert nomo.motor.designation == "J350W"
    line = next(ln for ln in nomo.apogee_lines if ln.pieces)
    assert line.quantity == "apogee" and line.unit == "m"
    piece = line.pieces[0]
    control, support = piece.control, piece.support
    assert control.ndim == 3 and control.shape[1:] == (4, 2)
    assert support.shape == (control.shape[0] + 1, 2)
    np.testing.assert_array_equal(control[1:, 0], control[:-1, 3])  # continuous
    np.testing.assert_allclose(control[:, 0], support[:-1], rtol=1e-12)
    for m, k in support[:: max(1, len(support) // 5)]:
        r = rocketgram.flight(j350w, mass=float(m), k=float(k))
        assert r.h_s == pytest.approx(line.target, rel=1e-7)
    assert line.max_rel_deviation < 1e-3
    t_line = next(ln for ln in nomo.apex_time_lines if ln.pieces)
    m, k = t_line.pieces[0].support[0]
    assert rocketgram.flight(j350w, mass=float(m), k=float(k)).t_s == pytest.approx(
        t_line.target, rel=1e-7
    )
    d = nomo.delay_lines[0]
    assert d.center.target == d.delay_s
    assert d.early_edge.target == d.delay_s - d.tolerance_s
    best = nomo.best_mass_apogee
    assert best.k_kg_m.shape == best.mass_kg.shape == best.value.shape
