"""``rocketgram.calibrate`` on the real catalogue: the apogee match inverts ``flight``, a
synthetic barometric log (from ``flight``'s trajectory, seeded noise, 1 ft steps) is fitted to
the ``Cd`` it was written with within its stated uncertainty, and bad input raises the
documented errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rocketgram

FOOT = 0.3048


@pytest.fixture(scope="module")
def h128w(catalog: rocketgram.Catalog) -> rocketgram.Motor:
    return catalog.find("H128W", manufacturer="AeroTech")


def test_apogee_match_inverts_flight(h128w: rocketgram.Motor) -> None:
    flown = rocketgram.flight(h128w, mass=1.45, diameter=0.054, cd=0.61, site_altitude=1400.0)
    c = rocketgram.calibrate(
        h128w, mass="1.45kg", apogee=flown.h_s, diameter="54mm", site_altitude=1400.0
    )
    assert c.method == "apogee"
    assert c.cd == pytest.approx(0.61, rel=1e-6)
    assert c.k_site_kg_m == pytest.approx(flown.k_site_kg_m, rel=1e-6)
    assert c.apogee_m == pytest.approx(flown.h_s, rel=1e-6)
    assert c.vacuum_apogee_m is not None and c.vacuum_apogee_m > flown.h_s
    assert c.k_sigma_kg_m is None and c.fit_t_s.shape == (0,)
    # Text with a unit is the same apogee.
    feet = rocketgram.calibrate(
        h128w, mass=1.45, apogee=f"{flown.h_s / FOOT}ft", diameter=0.054, site_altitude=1400.0
    )
    assert feet.cd == pytest.approx(c.cd, rel=1e-9)


def synthetic_log(motor: rocketgram.Motor, cd: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A 20 Hz barometric log of ``flight``'s trajectory: cubic Hermite between the engine's
    nodes, ``t = 0`` at launch detection (3 m), 0.7 m noise, 1 ft steps, a descent after."""
    r = rocketgram.flight(motor, mass=1.45, diameter=0.054, cd=cd, trajectory=True)
    assert r.trajectory is not None
    t, h, v = r.trajectory.t_s, r.trajectory.h_m, r.trajectory.v_m_s
    detect = float(np.interp(3.0, h[t > r.t_0], t[t > r.t_0]))
    times = np.arange(detect - 1.0, r.t_s, 0.05)
    i = np.clip(np.searchsorted(t, times, side="right"), 1, len(t) - 1)
    dt = t[i] - t[i - 1]
    s = (times - t[i - 1]) / dt
    heights = (
        (2 * s**3 - 3 * s**2 + 1) * h[i - 1]
        + (s**3 - 2 * s**2 + s) * dt * v[i - 1]
        + (-2 * s**3 + 3 * s**2) * h[i]
        + (s**3 - s**2) * dt * v[i]
    )
    heights[times < r.t_0] = 0.0
    descent_t = np.arange(times[-1] + 0.05, times[-1] + 4.0, 0.05)
    descent_h = r.h_s - 15.0 * (descent_t - times[-1])
    times = np.concatenate([times, descent_t]) - detect
    rng = np.random.default_rng(seed)
    heights = np.concatenate([heights, descent_h]) + rng.normal(0.0, 0.7, len(times))
    return times, np.round(heights / FOOT) * FOOT


def test_log_fit_recovers_the_cd(h128w: rocketgram.Motor, tmp_path: Path) -> None:
    for seed in (1, 2, 3):
        times, heights = synthetic_log(h128w, 0.52, seed)
        c = rocketgram.calibrate(h128w, mass=1.45, log=(times, heights), diameter=0.054)
        assert c.method == "log" and c.cd is not None and c.cd_sigma is not None
        assert abs(c.cd - 0.52) < 3 * c.cd_sigma, (seed, c.cd, c.cd_sigma)
        assert 0.0 < c.cd_sigma < 0.02
        assert c.rms_m is not None and 0.6 < c.rms_m < 0.85
        assert len(c.fit_t_s) == len(c.fit_model_m) > 100
        residual = c.fit_model_m - c.fit_observed_m
        assert np.sqrt(np.mean(residual**2)) == pytest.approx(c.rms_m, rel=1e-12)
    # The same log as a file in feet without a unit in the header: the unit is an argument.
    path = tmp_path / "log.csv"
    rows = "\n".join(f"{t:.3f},{h / FOOT:.0f}" for t, h in zip(times, heights, strict=True))
    path.write_text("time,alt\n" + rows + "\n")
    with pytest.raises(rocketgram.InvalidValueError) as info:
        rocketgram.calibrate(h128w, mass=1.45, log=path)
    assert info.value.parameter == "log_altitude_unit"
    assert 'log_altitude_unit="ft"' in str(info.value)
    from_file = rocketgram.calibrate(
        h128w, mass=1.45, log=path, diameter=0.054, log_altitude_unit="ft"
    )
    assert from_file.cd is not None and from_file.cd_sigma is not None
    assert abs(from_file.cd - 0.52) < 3 * from_file.cd_sigma


def test_bad_input_raises_documented_errors(h128w: rocketgram.Motor, tmp_path: Path) -> None:
    with pytest.raises(rocketgram.InvalidValueError) as info:
        rocketgram.calibrate(h128w, mass=1.45, apogee="2100")  # feet typed as metres
    assert info.value.parameter == "apogee"
    assert "above the vacuum apogee" in str(info.value)
    with pytest.raises(rocketgram.InvalidValueError) as info:
        rocketgram.calibrate(h128w, mass=1.45)
    assert info.value.parameter == "apogee"
    with pytest.raises(rocketgram.InvalidValueError):
        rocketgram.calibrate(h128w, mass=1.45, apogee=600.0, fit_thrust=True)
    with pytest.raises(rocketgram.InvalidValueError) as info:
        rocketgram.calibrate(h128w, mass=1.45, log=([0.0, 1.0], [0.0, 1.0, 2.0]))
    assert info.value.parameter == "log"
    path = tmp_path / "texty.csv"
    path.write_text("Time (s),Altitude (m)\n0,0\n0.05,ERR\n")
    with pytest.raises(rocketgram.InvalidValueError) as info:
        rocketgram.calibrate(h128w, mass=1.45, log=path)
    assert (info.value.line, info.value.parameter) == (3, "Altitude (m)")
    with pytest.raises(TypeError):
        rocketgram.calibrate(h128w, mass=1.45, apogee=600.0, altitude=3)  # type: ignore[call-arg]
