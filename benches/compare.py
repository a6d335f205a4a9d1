#!/usr/bin/env python3
"""rocketgram side by side with a SciPy reference and RocketPy, in one run (issue 6).

For the same vertical flights of real ThrustCurve.org motors this computes the apogee height
and the time to apogee with

1. rocketgram's Python API (``rocketgram.flight``, ``atmosphere`` model), timed per call and,
   for its batch throughput, over a 64 x 64 ``rocketgram.surface``;
2. a straightforward SciPy reference written here from ``physics.md`` alone: ``solve_ivp``
   (DOP853, rtol 1e-10) over every linear thrust segment, mass in proportion to the delivered
   impulse, the U.S. Standard Atmosphere 1976 (density written out below, not rocketgram's),
   inverse-square gravity, a terminal event at ``v = 0``;
3. RocketPy from PyPI, with the standard atmosphere, a ``SolidMotor`` from the same ``.eng`` file,
   a rocket with a constant drag coefficient and no aerodynamic surfaces, a vertical rail and
   ``terminate_on_apogee=True``, in its "3 DOF" (point mass) and default "6 DOF" modes.

It prints one table and exits with status 1 if rocketgram and the reference disagree by more
than 1e-6 relative in either number. ``benches/COMPARE.md`` lists the modelling differences to
RocketPy that cannot be removed. Run from the repository root::

    pip install ".[compare]"      # SciPy and RocketPy (development dependencies)
    python3 benches/compare.py    # or --quick: one motor, one rocket

The catalogue comes from ``$ROCKETGRAM_CATALOG``, else ``../shared/catalog/thrustcurve.org``
beside the repository.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

import rocketgram

REPO = Path(__file__).resolve().parents[1]

#: Relative agreement required between rocketgram and the SciPy reference.
TOLERANCE = 1e-6

# ---------------------------------------------------------------------------------------------
# U.S. Standard Atmosphere 1976 and gravity, from dissertation-digest.md §1.2-1.6 and §1.3
# (signed lapse rates; R* = 8.31432 as the 1976 tables need). Written independently of
# rocketgram's Rust code so the reference checks it.
# ---------------------------------------------------------------------------------------------

G0 = 9.80665  # m/s^2, g0 of the 1976 standard
R_EARTH = 6_356_766.0  # m, radius of the geopotential conversion
R_GAS = 8.31432  # J/(mol K)
M_AIR = 0.0289644  # kg/mol
P0 = 101_325.0  # Pa
#: (base geopotential height m, lapse rate K/m) of the seven layers up to 84 852 m.
LAYERS = (
    (0.0, -0.0065),
    (11_000.0, 0.0),
    (20_000.0, 0.001),
    (32_000.0, 0.0028),
    (47_000.0, 0.0),
    (51_000.0, -0.0028),
    (71_000.0, -0.002),
)
TOP_GEOPOTENTIAL = 84_852.0


def _layer_pressure(p_b: float, t_b: float, lapse: float, dh: float) -> float:
    """Hydrostatic pressure ``dh`` above a layer base (digest §1.5, general form)."""
    if lapse == 0.0:
        return p_b * math.exp(-G0 * M_AIR * dh / (R_GAS * t_b))
    return p_b * math.pow(t_b / (t_b + lapse * dh), G0 * M_AIR / (R_GAS * lapse))


def _layer_bases() -> list[tuple[float, float, float, float]]:
    """(H_b, L_b, T_b, p_b) per layer, chained from sea level."""
    bases = []
    t_b, p_b = 288.15, P0
    for i, (h_b, lapse) in enumerate(LAYERS):
        bases.append((h_b, lapse, t_b, p_b))
        top = LAYERS[i + 1][0] if i + 1 < len(LAYERS) else TOP_GEOPOTENTIAL
        p_b = _layer_pressure(p_b, t_b, lapse, top - h_b)
        t_b += lapse * (top - h_b)
    return bases


_BASES = _layer_bases()


def us76_density(z_m: float) -> float:
    """Density at geometric height ``z_m`` above sea level, kg/m^3 (0 to 86 km)."""
    h = R_EARTH * z_m / (R_EARTH + z_m)
    if not -5000.0 <= h <= TOP_GEOPOTENTIAL:
        raise ValueError(f"height {z_m} m is outside the 1976 standard's 7 layers")
    h_b, lapse, t_b, p_b = next(b for b in reversed(_BASES) if b[0] <= h or b is _BASES[0])
    t = t_b + lapse * (h - h_b)
    return _layer_pressure(p_b, t_b, lapse, h - h_b) * M_AIR / (R_GAS * t)


def gravity(z_m: float) -> float:
    """Inverse-square gravity at geometric height ``z_m`` above sea level (rocketgram's
    ``atmosphere`` model), m/s^2."""
    r = R_EARTH / (R_EARTH + z_m)
    return G0 * r * r


# ---------------------------------------------------------------------------------------------
# The SciPy reference (physics.md §3)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Rocket:
    """A rocket: liftoff mass (motor loaded), body diameter, drag coefficient, launch site."""

    name: str
    mass_kg: float
    diameter_m: float
    cd: float
    site_altitude_m: float = 0.0

    @property
    def area_m2(self) -> float:
        return math.pi * self.diameter_m**2 / 4.0


@dataclass(frozen=True)
class Apex:
    """Apogee above the site and its time from ignition."""

    h_s: float
    t_s: float


def reference_apex(
    time_s: npt.NDArray[np.float64],
    thrust_n: npt.NDArray[np.float64],
    propellant_mass_kg: float,
    rocket: Rocket,
    *,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> Apex:
    """``m dv/dt = F - rho(z) A c_w v|v|/2 - m g(z)``, ``dh/dt = v``, integrated with DOP853.

    The thrust is linear between the curve's points; ``m(t) = m - m_p I(t)/I_tot``. The rocket
    waits on the pad until ``F = m g`` (found with ``brentq``); each thrust segment is its own
    ``solve_ivp`` call, so no step crosses a kink; the coast ends at the event ``v = 0``.
    """
    from scipy.integrate import solve_ivp  # type: ignore[import-untyped]
    from scipy.optimize import brentq  # type: ignore[import-untyped]

    t = [float(x) for x in time_s]
    f = [float(x) for x in thrust_n]
    impulse = [0.0]
    for i in range(len(t) - 1):
        impulse.append(impulse[-1] + 0.5 * (f[i] + f[i + 1]) * (t[i + 1] - t[i]))
    per_impulse = propellant_mass_kg / impulse[-1]
    z_site = rocket.site_altitude_m
    drag = 0.5 * rocket.area_m2 * rocket.cd
    m_liftoff = rocket.mass_kg

    def segment_state(i: int, tt: float) -> tuple[float, float]:
        """Thrust and mass at time ``tt`` on segment ``i``."""
        tau = tt - t[i]
        slope = (f[i + 1] - f[i]) / (t[i + 1] - t[i])
        delivered = impulse[i] + tau * (f[i] + 0.5 * slope * tau)
        return f[i] + slope * tau, m_liftoff - per_impulse * delivered

    def rhs(
        thrust_mass: Callable[[float], tuple[float, float]],
    ) -> Callable[..., list[float]]:
        def fun(tt: float, y: npt.NDArray[np.float64]) -> list[float]:
            h, v = float(y[0]), float(y[1])
            thrust, mass = thrust_mass(tt)
            z = z_site + h
            acc = thrust / mass - gravity(z) - drag * us76_density(z) * v * abs(v) / mass
            return [v, acc]

        return fun

    # Liftoff: the first time thrust exceeds weight; each segment is sampled, then brentq.
    segments = [i for i in range(len(t) - 1) if t[i + 1] > t[i]]
    g_pad = gravity(z_site)

    def excess(i: int) -> Callable[[float], float]:
        def fn(tt: float) -> float:
            thrust, mass = segment_state(i, tt)
            return thrust - mass * g_pad

        return fn

    start: tuple[int, float] | None = None
    for i in segments:
        ts = np.linspace(t[i], t[i + 1], 65)
        values = [excess(i)(float(x)) for x in ts]
        k = next((k for k, val in enumerate(values) if val > 0.0), None)
        if k is None:
            continue
        t0 = float(ts[0]) if k == 0 else float(brentq(excess(i), ts[k - 1], ts[k], xtol=1e-15))
        start = (i, t0)
        break
    if start is None:
        raise ValueError(f"{rocket.name}: thrust never exceeds weight")

    y = np.array([0.0, 0.0])
    first, t0 = start
    for i in segments[segments.index(first) :]:
        lo = t0 if i == first else t[i]
        if t[i + 1] <= lo:
            continue
        sol = solve_ivp(
            rhs(partial(segment_state, i)),
            (lo, t[i + 1]),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
        )
        if not sol.success:
            raise RuntimeError(f"{rocket.name}: burn segment {i}: {sol.message}")
        y = sol.y[:, -1]
    if y[1] <= 0.0:
        raise ValueError(f"{rocket.name}: not climbing at burnout")
    m0 = m_liftoff - propellant_mass_kg

    def apex_event(_tt: float, yy: npt.NDArray[np.float64]) -> float:
        return float(yy[1])

    apex_event.terminal = True  # type: ignore[attr-defined]
    apex_event.direction = -1.0  # type: ignore[attr-defined]
    t_b = t[-1]
    sol = solve_ivp(
        rhs(lambda _tt: (0.0, m0)),
        (t_b, t_b + 3600.0),
        y,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        events=apex_event,
    )
    if not sol.success or len(sol.t_events[0]) != 1:
        raise RuntimeError(f"{rocket.name}: coast: no apex ({sol.message})")
    return Apex(h_s=float(sol.y_events[0][0][0]), t_s=float(sol.t_events[0][0]))


# ---------------------------------------------------------------------------------------------
# RocketPy
# ---------------------------------------------------------------------------------------------


class RocketPyRunner:
    """RocketPy objects for one motor file, and flights with them.

    Every mass point (rocket, motor case, grain) and the nozzle sit at one point, so that
    RocketPy's 6 DOF equations (written about the centre of dry mass, with terms in the moving
    centre of mass and the nozzle distance) reduce to the point-mass equations on a vertical
    flight; RocketPy's inertia values then play no part.
    """

    def __init__(self, path: Path, motor: rocketgram.Motor) -> None:
        import rocketpy  # type: ignore[import-untyped]

        self.rp = rocketpy
        self.motor_data = motor
        d, length = motor.diameter_m, motor.length_m
        # SolidMotor takes its propellant mass from the grain geometry: one grain of a plausible
        # shape gets the density that makes it weigh the file's propellant mass. (The mass then
        # falls with the delivered impulse, as in rocketgram: constant exhaust velocity.)
        r_out, r_in, height = 0.4 * d, 0.15 * d, 0.8 * length
        volume = math.pi * (r_out**2 - r_in**2) * height
        self.motor = rocketpy.SolidMotor(
            thrust_source=str(path),
            dry_mass=motor.loaded_mass_kg - motor.propellant_mass_kg,
            dry_inertia=(1e-3, 1e-3, 1e-4),
            nozzle_radius=0.3 * d,
            grain_number=1,
            grain_density=motor.propellant_mass_kg / volume,
            grain_outer_radius=r_out,
            grain_initial_inner_radius=r_in,
            grain_initial_height=height,
            grain_separation=0.0,
            grains_center_of_mass_position=0.0,
            center_of_dry_mass_position=0.0,
            nozzle_position=0.0,
            throat_radius=0.15 * d,
            interpolation_method="linear",
            coordinate_system_orientation="nozzle_to_combustion_chamber",
        )
        src = np.asarray(self.motor.thrust.source)
        if src.shape[0] != len(motor.time_s) or not (
            np.allclose(src[:, 0], motor.time_s, rtol=0, atol=1e-12)
            and np.allclose(src[:, 1], motor.thrust_n, rtol=0, atol=1e-9)
        ):
            raise RuntimeError(f"{path}: RocketPy reads another thrust curve than rocketgram")
        self._environments: dict[float, Any] = {}

    def environment(self, site_altitude_m: float) -> Any:
        """RocketPy's standard atmosphere, no wind, rocketgram's inverse-square gravity."""
        env = self._environments.get(site_altitude_m)
        if env is None:
            # Latitude 90: the Earth's rotation is parallel to the flight (no Coriolis in 6 DOF).
            env = self.rp.Environment(latitude=90.0, elevation=site_altitude_m, gravity=gravity)
            self._environments[site_altitude_m] = env
        return env

    def rocket(self, rocket: Rocket) -> Any:
        """A body of the rocket's diameter and constant drag coefficient, no aerodynamic
        surfaces, motor mass included (RocketPy's ``mass`` is without the motor)."""
        rp_rocket = self.rp.Rocket(
            radius=rocket.diameter_m / 2,
            mass=rocket.mass_kg - self.motor_data.loaded_mass_kg,
            inertia=(1.0, 1.0, 0.01),
            power_off_drag=rocket.cd,
            power_on_drag=rocket.cd,
            center_of_mass_without_motor=0.0,
            coordinate_system_orientation="tail_to_nose",
        )
        rp_rocket.add_motor(self.motor, position=0.0)
        return rp_rocket

    def fly(
        self,
        rp_rocket: Any,
        rocket: Rocket,
        mode: str,
        rtol: float | None = None,
        max_step_s: float | None = None,
    ) -> Apex:
        """One vertical flight to the apogee; ``None``: RocketPy's default tolerances, steps."""
        tolerances: dict[str, Any] = {}
        if rtol is not None:
            tolerances = {"rtol": rtol, "atol": [rtol * 10.0] * 13}
        if max_step_s is not None:
            tolerances["max_time_step"] = max_step_s
        flight = self.rp.Flight(
            rocket=rp_rocket,
            environment=self.environment(rocket.site_altitude_m),
            rail_length=1.0,
            inclination=90.0,
            heading=0.0,
            terminate_on_apogee=True,
            simulation_mode=mode,
            **tolerances,
        )
        return Apex(
            h_s=float(flight.apogee) - rocket.site_altitude_m,
            t_s=float(flight.apogee_time),
        )


# ---------------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One motor file and the rockets flown on it."""

    label: str
    file: str
    rockets: tuple[Rocket, ...]


CASES = (
    Case(
        "G339N",
        "AeroTech/G339_5f4294d20002e9000000028e.eng",
        (
            Rocket("41mm 0.55kg .45", 0.55, 0.041, 0.45),
            Rocket("56mm 1.1kg .6", 1.1, 0.056, 0.6),
        ),
    ),
    Case(
        "J350W",
        "AeroTech/J350_5f4294d20002e900000002a9.eng",
        (
            Rocket("120mm 4.5kg .75 @1400m", 4.5, 0.12, 0.75, 1400.0),
            Rocket("56mm 2.2kg .5", 2.2, 0.056, 0.5),
            Rocket("98mm 3.5kg .6", 3.5, 0.098, 0.6),
        ),
    ),
    Case(
        "K250W",
        "AeroTech/K250_5f4294d20002e9000000006b.eng",
        (
            Rocket("75mm 4.5kg .5", 4.5, 0.075, 0.5),
            Rocket("100mm 5.5kg .6 @1400m", 5.5, 0.1, 0.6, 1400.0),
        ),
    ),
    Case(
        "Estes C6",
        "Estes Industries/C6_5f4294d20002e900000004e7.eng",
        (
            Rocket("25mm 60g .45", 0.06, 0.0248, 0.45),
            Rocket("42mm 90g .6", 0.09, 0.0416, 0.6),
        ),
    ),
)


def catalog_dir() -> Path:
    """``$ROCKETGRAM_CATALOG``, else ``../shared/catalog/thrustcurve.org`` beside the repo."""
    env = os.environ.get("ROCKETGRAM_CATALOG")
    path = Path(env) if env else REPO.parent / "shared" / "catalog" / "thrustcurve.org"
    if not path.is_dir():
        raise SystemExit(f"compare.py: no catalogue at {path}; set ROCKETGRAM_CATALOG")
    return path


def median_seconds(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``repeats`` calls, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def rocketgram_apex(motor: rocketgram.Motor, rocket: Rocket) -> Apex:
    """rocketgram's ``atmosphere`` model, one call of the public API."""
    r = rocketgram.flight(
        motor,
        mass=rocket.mass_kg,
        diameter=rocket.diameter_m,
        cd=rocket.cd,
        site_altitude=rocket.site_altitude_m,
        model="atmosphere",
    )
    if r.status != "apex":
        raise RuntimeError(f"{rocket.name}: rocketgram status {r.status}")
    return Apex(h_s=r.h_s, t_s=r.t_s)


def rel(a: float, ref: float) -> float:
    return (a - ref) / ref


def fmt_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f}us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.1f}ms"
    return f"{seconds:.2f}s"


def fmt_ratio(ratio: float) -> str:
    return f"{ratio:,.0f}x" if ratio >= 10 else f"{ratio:.1f}x"


@dataclass
class Result:
    """Everything measured for one flight; ``None`` where a tool was not run."""

    motor: str
    rocket: str
    ref: Apex
    rg: Apex
    rp: Apex | None
    rp_tight: Apex | None
    rg_s: float
    surface_s: float | None
    ref_s: float
    rp_s: float | None
    rp6_s: float | None
    #: RocketPy needed a limited step (see ``measure``): default-tolerance run, rtol 1e-10 run.
    limited: tuple[bool, bool] = (False, False)

    def cells(self) -> list[str]:
        def d(a: Apex | None, which: str) -> str:
            if a is None:
                return "-"
            return f"{rel(getattr(a, which), getattr(self.ref, which)):+.1e}"

        def opt(x: float | None, f: Callable[[float], str]) -> str:
            return "-" if x is None else f(x)

        return [
            self.motor,
            self.rocket,
            f"{self.ref.h_s:.3f}",
            f"{self.ref.t_s:.4f}",
            f"{self.rg.h_s:.3f}",
            f"{self.rg.t_s:.4f}",
            "-" if self.rp is None else f"{self.rp.h_s:.2f}" + ("!" if self.limited[0] else ""),
            "-" if self.rp is None else f"{self.rp.t_s:.3f}",
            d(self.rg, "h_s"),
            d(self.rg, "t_s"),
            d(self.rp, "h_s"),
            d(self.rp, "t_s"),
            d(self.rp_tight, "h_s") + ("!" if self.limited[1] else ""),
            d(self.rp_tight, "t_s"),
            fmt_time(self.rg_s),
            opt(self.surface_s, fmt_time),
            fmt_time(self.ref_s),
            opt(self.rp_s, fmt_time),
            opt(self.rp6_s, fmt_time),
            fmt_ratio(self.ref_s / self.rg_s),
            opt(self.rp_s, lambda x: fmt_ratio(x / self.rg_s)),
            opt(self.rp6_s, lambda x: fmt_ratio(x / self.rg_s)),
        ]


HEADER = [
    "motor",
    "rocket",
    "SciPy h m",
    "SciPy t s",
    "rg h m",
    "rg t s",
    "RP h m",
    "RP t s",
    "rg dh",
    "rg dt",
    "RP dh",
    "RP dt",
    "RP* dh",
    "RP* dt",
    "rg/flight",
    "rg/apex batch",
    "SciPy/flight",
    "RP/flight",
    "RP6/flight",
    "SciPy/rg",
    "RP/rg",
    "RP6/rg",
]

LEGEND = """\
rg = rocketgram.flight (atmosphere model); rg/apex batch = rocketgram.surface 64x64 over the
motor's default (m, K) ranges, wall time per apex on all cores. SciPy = the reference
(solve_ivp DOP853, rtol 1e-10). RP = RocketPy 3 DOF at its default tolerances (LSODA, rtol
1e-6), RP* = the same at rtol 1e-10, RP6 = RocketPy's default 6 DOF mode (same apogee as 3 DOF
here). dh, dt: relative to SciPy. Times: median wall time of one call ({rg} repeats for
rocketgram, {ref} for SciPy, {rp} for RocketPy's Flight(); RocketPy's Motor/Rocket setup is not
counted). x/rg: time per flight over rocketgram's. !: with its default steps RocketPy never
left the rail (its first step passed over the burn); that run limits max_time_step to t_B/10.
The SciPy reference steps onto every thrust point instead; rocketgram's fixed steps do too."""


def print_table(results: Sequence[Result]) -> None:
    table = [HEADER] + [r.cells() for r in results]
    widths = [max(len(line[i]) for line in table) for i in range(len(HEADER))]

    def line(cells: Sequence[str]) -> str:
        padded = (
            c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths))
        )
        return "| " + " | ".join(padded) + " |"

    print(line(HEADER))
    print(
        "|"
        + "|".join("-" * (w + 2) if i < 2 else "-" * (w + 1) + ":" for i, w in enumerate(widths))
        + "|"
    )
    for cells in table[1:]:
        print(line(cells))


def geometric_mean(values: Sequence[float]) -> float:
    return math.exp(statistics.fmean(math.log(v) for v in values))


@dataclass(frozen=True)
class Repeats:
    """How many timed calls per tool."""

    rocketgram: int
    reference: int
    rocketpy: int


def measure(
    case: Case,
    motor: rocketgram.Motor,
    rocket: Rocket,
    runner: RocketPyRunner | None,
    repeats: Repeats,
    with_surface: bool,
) -> tuple[Result, float]:
    """Every tool on one flight; also the reference's own rtol 1e-10 vs 1e-12 deviation."""
    rg = rocketgram_apex(motor, rocket)
    rg_s = median_seconds(lambda: rocketgram_apex(motor, rocket), repeats.rocketgram)
    curve = (motor.time_s, motor.thrust_n, motor.propellant_mass_kg)
    ref = reference_apex(*curve, rocket)
    ref_s = median_seconds(lambda: reference_apex(*curve, rocket), repeats.reference)
    finer = reference_apex(*curve, rocket, rtol=1e-12, atol=1e-14)
    self_check = max(abs(rel(finer.h_s, ref.h_s)), abs(rel(finer.t_s, ref.t_s)))
    surface_s = None
    if with_surface:

        def grid() -> object:
            return rocketgram.surface(
                motor, grid=64, site_altitude=rocket.site_altitude_m, model="atmosphere"
            )

        surface_s = median_seconds(grid, 5) / (64 * 64)
    rp = rp_tight = rp_s = rp6_s = None
    limited = (False, False)
    if runner is not None:
        body = runner.rocket(rocket)

        def fly(mode: str, rtol: float | None = None) -> tuple[Apex, float | None]:
            """RocketPy at its default steps, or, if it never left the rail (at t = 0 the
            thrust is 0, the acceleration is clamped to 0, and LSODA's first step can pass
            over a short burn), with ``max_time_step = t_B/10``."""
            apex = runner.fly(body, rocket, mode, rtol=rtol)
            if apex.h_s > 0.0:
                return apex, None
            max_step = motor.burn_time_s / 10.0
            return runner.fly(body, rocket, mode, rtol=rtol, max_step_s=max_step), max_step

        rp, max_step = fly("3 DOF")
        rp_s = median_seconds(
            lambda: runner.fly(body, rocket, "3 DOF", max_step_s=max_step), repeats.rocketpy
        )
        rp6, max_step6 = fly("6 DOF")
        rp6_s = median_seconds(
            lambda: runner.fly(body, rocket, "6 DOF", max_step_s=max_step6), repeats.rocketpy
        )
        if max(abs(rel(rp6.h_s, rp.h_s)), abs(rel(rp6.t_s, rp.t_s))) > 1e-6:
            print(f"note: {case.label} {rocket.name}: RocketPy 6 DOF {rp6} vs 3 DOF {rp}")
        rp_tight, max_step_tight = fly("3 DOF", rtol=1e-10)
        limited = (max_step is not None, max_step_tight is not None)
    result = Result(
        case.label,
        rocket.name,
        ref,
        rg,
        rp,
        rp_tight,
        rg_s,
        surface_s,
        ref_s,
        rp_s,
        rp6_s,
        limited,
    )
    return result, self_check


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="rocketgram vs SciPy vs RocketPy (issue 6)")
    parser.add_argument("--quick", action="store_true", help="one motor (J350W), one rocket")
    parser.add_argument("--no-rocketpy", action="store_true", help="skip RocketPy")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")  # RocketPy's UTM and static-margin warnings

    catalog = catalog_dir()
    cases: tuple[Case, ...] = CASES
    if args.quick:
        j350 = next(c for c in CASES if c.label == "J350W")
        cases = (Case(j350.label, j350.file, j350.rockets[:1]),)
    repeats = Repeats(200, 1, 1) if args.quick else Repeats(2000, 3, 3)

    packages = ["rocketgram", "scipy", "numpy"] + ([] if args.no_rocketpy else ["rocketpy"])
    print(
        ", ".join(f"{p} {version(p)}" for p in packages)
        + f", Python {sys.version.split()[0]}, {os.cpu_count()} CPUs; catalogue {catalog}"
    )
    results: list[Result] = []
    self_check = 0.0
    overhead_s = 0.0
    for case in cases:
        path = catalog / case.file
        motor = rocketgram.read_motor_file(path)
        runner = None if args.no_rocketpy else RocketPyRunner(path, motor)
        for k, rocket in enumerate(case.rockets):
            result, check = measure(case, motor, rocket, runner, repeats, with_surface=k == 0)
            results.append(result)
            self_check = max(self_check, check)
        if not overhead_s:
            first = case.rockets[0]

            closed_form = partial(
                rocketgram.flight,
                motor,
                mass=first.mass_kg,
                diameter=first.diameter_m,
                cd=first.cd,
                model="fm",
            )
            overhead_s = median_seconds(closed_form, repeats.rocketgram)
    print()
    print_table(results)
    print()
    print(LEGEND.format(rg=repeats.rocketgram, ref=repeats.reference, rp=repeats.rocketpy))
    means = [f"SciPy/rg {fmt_ratio(geometric_mean([r.ref_s / r.rg_s for r in results]))}"]
    if not args.no_rocketpy:
        means.append(
            f"RP/rg {fmt_ratio(geometric_mean([r.rp_s / r.rg_s for r in results if r.rp_s]))}"
        )
        means.append(
            f"RP6/rg {fmt_ratio(geometric_mean([r.rp6_s / r.rg_s for r in results if r.rp6_s]))}"
        )
    batch = {r.motor: r.surface_s for r in results if r.surface_s}
    means.append(
        f"SciPy/rg batch {fmt_ratio(geometric_mean([r.ref_s / batch[r.motor] for r in results]))}"
    )
    if not args.no_rocketpy:
        means.append(
            f"RP/rg batch {fmt_ratio(geometric_mean([r.rp_s / batch[r.motor] for r in results if r.rp_s]))}"
        )
    print(f"Geometric means over {len(results)} flights: {', '.join(means)}.")
    rates = ", ".join(f"{motor} {1 / per_apex:,.0f}" for motor, per_apex in batch.items())
    print(f"rocketgram.surface 64x64 throughput, apex evaluations per second: {rates}.")
    print(
        f"rocketgram.flight with the closed-form fm model (the per-call cost without "
        f"integration): {fmt_time(overhead_s)}. SciPy reference rtol 1e-10 vs 1e-12: "
        f"{self_check:.1e} relative at worst."
    )
    worst = max(max(abs(rel(r.rg.h_s, r.ref.h_s)), abs(rel(r.rg.t_s, r.ref.t_s))) for r in results)
    ok = worst <= TOLERANCE
    verdict = "OK" if ok else "FAIL"
    print(f"{verdict}: worst |rocketgram - SciPy| relative {worst:.2e} (limit {TOLERANCE:.0e})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
