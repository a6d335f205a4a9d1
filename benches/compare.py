#!/usr/bin/env python3
"""rocketgram side by side with a SciPy reference and RocketPy, in one run (issues 6 and 15).

For the same vertical flights of real ThrustCurve.org motors this computes the apogee height
and the time to apogee with

1. rocketgram's Python API, ``atmosphere`` model, timed three ways: ``rocketgram.flight`` per
   call; ``rocketgram.flights`` over an array of 10,000 rockets scattered around the rocket, per
   rocket; ``rocketgram.surface`` over its 64 x 64 grid, per apex;
2. a straightforward SciPy reference written here from ``physics.md`` alone: ``solve_ivp``
   (DOP853, rtol 1e-10) over every linear thrust segment, mass in proportion to the delivered
   impulse, the U.S. Standard Atmosphere 1976 (density written out below, not rocketgram's),
   inverse-square gravity, a terminal event at ``v = 0``;
3. RocketPy from PyPI, with the standard atmosphere, a ``SolidMotor`` from the same ``.eng`` file,
   a rocket with a constant drag coefficient and no aerodynamic surfaces, a vertical rail and
   ``terminate_on_apogee=True``, in its "3 DOF" (point mass) and default "6 DOF" modes.

It prints the date, the machine and its load average before and after, an agreement table and
a timing table with the ratios to each of rocketgram's three times, and exits with status 1 if
rocketgram and the reference disagree by more than 1e-6 relative in either number, or if
``rocketgram.flights`` differs in any bit from ``rocketgram.flight`` for the same rocket.
``benches/COMPARE.md`` lists the modelling differences to RocketPy that cannot be removed. Run
from the repository root::

    pip install ".[compare]"      # SciPy and RocketPy (development dependencies)
    python3 benches/compare.py    # or --quick: one motor, one rocket

The catalogue comes from ``$ROCKETGRAM_CATALOG``, else ``../shared/catalog/thrustcurve.org``
beside the repository.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import textwrap
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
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
#: Width of the printed paragraphs.
WIDTH = 96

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
    return median_wall_and_cpu(fn, repeats)[0]


def median_wall_and_cpu(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median wall time and median CPU time (all of the process's threads) of ``repeats`` calls,
    s."""
    walls, cpus = [], []
    for _ in range(repeats):
        cpu = time.process_time()
        start = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    return statistics.median(walls), statistics.median(cpus)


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


#: Rockets in the ``rocketgram.flights`` array flown around each rocket.
ARRAY_ROCKETS = 10_000
#: Their scatter: liftoff mass uniform within +-5 %, Cd within +-10 % of the rocket's.
ARRAY_MASS_SPREAD, ARRAY_CD_SPREAD = 0.05, 0.10
#: Indices of the array, besides the rocket itself at 0, that are checked against single calls.
ARRAY_CHECKED = (1, ARRAY_ROCKETS // 2, ARRAY_ROCKETS - 1)


def scattered_rockets(rocket: Rocket) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Masses and drag coefficients of ``ARRAY_ROCKETS`` rockets scattered around ``rocket`` (as
    Monte Carlo samples are; a fixed seed), the rocket itself first. All masses differ:
    ``rocketgram.flights`` flies them in lockstep lanes of four neighbouring masses."""
    rng = np.random.default_rng(15)
    masses = rocket.mass_kg * rng.uniform(
        1 - ARRAY_MASS_SPREAD, 1 + ARRAY_MASS_SPREAD, ARRAY_ROCKETS
    )
    cds = rocket.cd * rng.uniform(1 - ARRAY_CD_SPREAD, 1 + ARRAY_CD_SPREAD, ARRAY_ROCKETS)
    masses[0], cds[0] = rocket.mass_kg, rocket.cd
    return masses, cds


def rocketgram_array(
    motor: rocketgram.Motor,
    rocket: Rocket,
    masses: npt.NDArray[np.float64],
    cds: npt.NDArray[np.float64],
) -> rocketgram.Flights:
    """``rocketgram.flights`` of the rockets ``(masses[i], cds[i])`` of the rocket's diameter
    at its site, ``atmosphere`` model: one call of the public API."""
    return rocketgram.flights(
        motor,
        mass=masses,
        diameter=rocket.diameter_m,
        cd=cds,
        site_altitude=rocket.site_altitude_m,
        model="atmosphere",
    )


def array_equals_single_flights(
    motor: rocketgram.Motor,
    rocket: Rocket,
    masses: npt.NDArray[np.float64],
    cds: npt.NDArray[np.float64],
    array: rocketgram.Flights,
) -> bool:
    """Whether the array's apogee and time to apogee equal, bit for bit, ``rocketgram.flight`` of
    the same rocket at index 0 (the rocket itself) and at ``ARRAY_CHECKED``."""
    for i in (0, *ARRAY_CHECKED):
        single = rocketgram_apex(
            motor,
            Rocket(
                rocket.name,
                float(masses[i]),
                rocket.diameter_m,
                float(cds[i]),
                rocket.site_altitude_m,
            ),
        )
        if (float(array.h_s[i]), float(array.t_s[i])) != (single.h_s, single.t_s):
            return False
    return True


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
    """Everything measured for one flight; ``None`` where a tool was not run. Times are s per
    flight (per rocket of the array, per apex of the surface)."""

    motor: str
    rocket: str
    ref: Apex
    rg: Apex
    rp: Apex | None
    rp_tight: Apex | None
    #: ``rocketgram.flight``, repeated on one motor object (its prepared model cached).
    rg_s: float
    #: ``rocketgram.flight`` right after a call at another site, so it prepares the flight
    #: model (the density table is shared, see ``CallCosts.new_offset_s``).
    rg_cold_s: float
    #: ``rocketgram.flights`` over the scattered array: wall time and CPU time of all threads.
    array_s: float
    array_cpu_s: float
    #: The array's values equal ``rocketgram.flight``'s bit for bit.
    array_equal: bool
    #: ``rocketgram.surface`` 64 x 64 at the rocket's site: wall time and CPU time.
    surface_s: float
    surface_cpu_s: float
    ref_s: float
    rp_s: float | None
    rp6_s: float | None
    #: RocketPy needed a limited step (see ``measure``): default-tolerance run, rtol 1e-10 run.
    limited: tuple[bool, bool] = (False, False)

    def rocketgram_times(self) -> tuple[float, float, float]:
        """rocketgram's three times: single flight, array per rocket, surface per apex."""
        return self.rg_s, self.array_s, self.surface_s

    def agreement_cells(self) -> list[str]:
        def d(a: Apex | None, which: str) -> str:
            if a is None:
                return "-"
            return f"{rel(getattr(a, which), getattr(self.ref, which)):+.1e}"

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
        ]

    def timing_cells(self) -> list[str]:
        def opt(x: float | None) -> str:
            return "-" if x is None else fmt_time(x)

        ratios = [
            "-" if other is None else fmt_ratio(other / rg)
            for other in (self.ref_s, self.rp_s, self.rp6_s)
            for rg in self.rocketgram_times()
        ]
        return [
            self.motor,
            self.rocket,
            fmt_time(self.rg_s),
            fmt_time(self.array_s),
            fmt_time(self.surface_s),
            fmt_time(self.ref_s),
            opt(self.rp_s),
            opt(self.rp6_s),
            *ratios,
        ]


AGREEMENT_HEADER = [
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
]

#: rocketgram's three times, in the order of ``Result.rocketgram_times``.
RG_TIMES = ("F", "A", "G")

TIMING_HEADER = [
    "motor",
    "rocket",
    "F",
    "A",
    "G",
    "SciPy",
    "RP",
    "RP6",
    *(f"{tool}/{rg}" for tool in ("SciPy", "RP", "RP6") for rg in RG_TIMES),
]

AGREEMENT_LEGEND = """\
rg = rocketgram.flight (atmosphere model); SciPy = the reference (solve_ivp DOP853, rtol
1e-10); RP = RocketPy 3 DOF at its default tolerances (LSODA, rtol 1e-6), RP* = the same at
rtol 1e-10. dh, dt: relative to SciPy. !: with its default steps RocketPy never left the rail
(its first step passed over the burn); that run limits max_time_step to t_B/10. The SciPy
reference steps onto every thrust point instead; rocketgram's fixed steps do too."""

TIMING_LEGEND = """\
Wall time per flight. F = rocketgram.flight, median of {rg} calls on one Motor object (the
flight model prepared for the site is cached after the first call); A = rocketgram.flights over
{n:,} rockets scattered around the rocket (mass +-{dm:.0%}, Cd +-{dcd:.0%}, uniform, all masses
distinct, flown in lanes of four neighbouring masses), the call's median over {arr} calls divided by {n:,} (the
arrays are made before; the call's conversions are timed); G = rocketgram.surface 64x64 over the
motor's default (m, K) ranges at the rocket's site (each mass's 64 values of K flown in lockstep
lanes), the call's median over 5 calls divided by 4,096. A and G use every core ({cpus}), F and
the others on one. SciPy = the reference (median of {ref}); RP, RP6 = RocketPy's Flight() in 3
DOF and its default 6 DOF mode (same apogee as 3 DOF here), median of {rp}, its Motor and Rocket
setup not counted. X/F, X/A, X/G: time per flight of X over rocketgram's."""


def print_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    table = [list(header)] + [list(r) for r in rows]
    widths = [max(len(line[i]) for line in table) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        padded = (
            c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths))
        )
        return "| " + " | ".join(padded) + " |"

    print(line(header))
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
    cold: int
    array: int
    reference: int
    rocketpy: int


def measure(
    case: Case,
    motor: rocketgram.Motor,
    rocket: Rocket,
    runner: RocketPyRunner | None,
    repeats: Repeats,
) -> tuple[Result, float]:
    """Every tool on one flight; also the reference's own rtol 1e-10 vs 1e-12 deviation."""
    rg = rocketgram_apex(motor, rocket)
    rg_s = median_seconds(lambda: rocketgram_apex(motor, rocket), repeats.rocketgram)
    elsewhere = Rocket(
        rocket.name, rocket.mass_kg, rocket.diameter_m, rocket.cd, rocket.site_altitude_m + 1.0
    )
    cold = []
    for _ in range(repeats.cold):
        rocketgram_apex(motor, elsewhere)
        cold.append(median_seconds(lambda: rocketgram_apex(motor, rocket), 1))
    rg_cold_s = statistics.median(cold)

    masses, cds = scattered_rockets(rocket)
    array = rocketgram_array(motor, rocket, masses, cds)
    array_equal = array_equals_single_flights(motor, rocket, masses, cds, array)
    array_s, array_cpu_s = (
        t / ARRAY_ROCKETS
        for t in median_wall_and_cpu(
            lambda: rocketgram_array(motor, rocket, masses, cds), repeats.array
        )
    )

    def grid() -> object:
        return rocketgram.surface(
            motor, grid=64, site_altitude=rocket.site_altitude_m, model="atmosphere"
        )

    surface_s, surface_cpu_s = (t / (64 * 64) for t in median_wall_and_cpu(grid, 5))

    curve = (motor.time_s, motor.thrust_n, motor.propellant_mass_kg)
    ref = reference_apex(*curve, rocket)
    ref_s = median_seconds(lambda: reference_apex(*curve, rocket), repeats.reference)
    finer = reference_apex(*curve, rocket, rtol=1e-12, atol=1e-14)
    self_check = max(abs(rel(finer.h_s, ref.h_s)), abs(rel(finer.t_s, ref.t_s)))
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
        motor=case.label,
        rocket=rocket.name,
        ref=ref,
        rg=rg,
        rp=rp,
        rp_tight=rp_tight,
        rg_s=rg_s,
        rg_cold_s=rg_cold_s,
        array_s=array_s,
        array_cpu_s=array_cpu_s,
        array_equal=array_equal,
        surface_s=surface_s,
        surface_cpu_s=surface_cpu_s,
        ref_s=ref_s,
        rp_s=rp_s,
        rp6_s=rp6_s,
        limited=limited,
    )
    return result, self_check


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (Linux), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                return value.strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def load_average() -> str:
    """The 1, 5 and 15 minute load averages, or ``unknown`` where the system has none."""
    try:
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


@dataclass(frozen=True)
class CallCosts:
    """What one ``rocketgram.flight`` call costs besides the integration, s."""

    #: The closed-form ``fm`` model: the call and its conversions, no integration.
    closed_form_s: float
    #: An ``atmosphere`` call at a temperature offset not met before: it also fits the density
    #: table (shared by every model of that offset afterwards).
    new_offset_s: float


def new_offset_seconds(motor: rocketgram.Motor, rocket: Rocket, calls: int) -> float:
    """Median time of ``rocketgram.flight`` of ``rocket`` at ``calls`` temperature offsets not
    used before in this process: 1e-9 K apart, which moves the J350W apogee by about 1e-12
    relative per step, but each offset is a new key of the density-table cache."""
    times = []
    for i in range(calls):

        def call(offset: float = (i + 1) * 1e-9) -> object:
            return rocketgram.flight(
                motor,
                mass=rocket.mass_kg,
                diameter=rocket.diameter_m,
                cd=rocket.cd,
                site_altitude=rocket.site_altitude_m,
                temperature_offset=offset,
                model="atmosphere",
            )

        times.append(median_seconds(call, 1))
    return statistics.median(times)


def print_summary(results: Sequence[Result], costs: CallCosts, self_check: float) -> None:
    """Geometric means of the ratios, throughputs, per-call costs, the reference's check."""
    tools: list[tuple[str, Callable[[Result], float | None]]] = [
        ("SciPy", lambda r: r.ref_s),
        ("RP", lambda r: r.rp_s),
        ("RP6", lambda r: r.rp6_s),
    ]
    means = []
    for name, time_of in tools:
        per_rg = []
        for k, rg in enumerate(RG_TIMES):
            ratios = [t / r.rocketgram_times()[k] for r in results if (t := time_of(r))]
            if ratios:
                per_rg.append(f"{name}/{rg} {fmt_ratio(geometric_mean(ratios))}")
        if per_rg:
            means.append(", ".join(per_rg))

    def span(values: Sequence[float], f: Callable[[float], str] = fmt_time) -> str:
        lo, hi = f(min(values)), f(max(values))
        return lo if lo == hi else f"{lo} to {hi}"

    paragraphs = [
        f"Geometric means over {len(results)} flights: {'; '.join(means)}.",
        (
            f"rocketgram per flight: F {span([r.rg_s for r in results])}; "
            f"A {span([r.array_s for r in results])} "
            f"(CPU time of all threads {span([r.array_cpu_s for r in results])}); "
            f"G {span([r.surface_s for r in results])} "
            f"(CPU {span([r.surface_cpu_s for r in results])}). Flights per second: "
            f"A {span([1 / r.array_s for r in results], lambda x: f'{x:,.0f}')}, "
            f"G {span([1 / r.surface_s for r in results], lambda x: f'{x:,.0f}')}."
        ),
        (
            "rocketgram.flight besides the integration: the closed-form fm model (the call alone) "
            f"{fmt_time(costs.closed_form_s)}; a call at another site than the last (prepares "
            f"the flight model) {span([r.rg_cold_s for r in results])}; a call at a temperature "
            f"offset not met before (also fits the density table) {fmt_time(costs.new_offset_s)}."
        ),
        f"SciPy reference rtol 1e-10 vs 1e-12: {self_check:.1e} relative at worst.",
    ]
    for text in paragraphs:
        print(textwrap.fill(text, WIDTH))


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
    repeats = Repeats(200, 20, 2, 1, 1) if args.quick else Repeats(2000, 200, 5, 3, 3)

    packages = ["rocketgram", "scipy", "numpy"] + ([] if args.no_rocketpy else ["rocketpy"])
    print(datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))
    print(
        f"Machine: {cpu_model()}, {os.cpu_count()} CPUs, {platform.system()} "
        f"{platform.release()}; load average before (1, 5, 15 min): {load_average()}"
    )
    print(
        ", ".join(f"{p} {version(p)}" for p in packages)
        + f", Python {sys.version.split()[0]}; catalogue {catalog}"
    )
    results: list[Result] = []
    self_check = 0.0
    costs: CallCosts | None = None
    for case in cases:
        path = catalog / case.file
        motor = rocketgram.read_motor_file(path)
        runner = None if args.no_rocketpy else RocketPyRunner(path, motor)
        for rocket in case.rockets:
            result, check = measure(case, motor, rocket, runner, repeats)
            results.append(result)
            self_check = max(self_check, check)
        if costs is None:
            first = case.rockets[0]
            closed_form = partial(
                rocketgram.flight,
                motor,
                mass=first.mass_kg,
                diameter=first.diameter_m,
                cd=first.cd,
                model="fm",
            )
            costs = CallCosts(
                closed_form_s=median_seconds(closed_form, repeats.rocketgram),
                new_offset_s=new_offset_seconds(motor, first, repeats.cold),
            )
    print()
    print_table(AGREEMENT_HEADER, [r.agreement_cells() for r in results])
    print()
    print(AGREEMENT_LEGEND)
    print()
    print_table(TIMING_HEADER, [r.timing_cells() for r in results])
    print()
    legend = TIMING_LEGEND.format(
        rg=repeats.rocketgram,
        n=ARRAY_ROCKETS,
        dm=ARRAY_MASS_SPREAD,
        dcd=ARRAY_CD_SPREAD,
        arr=repeats.array,
        cpus=os.cpu_count(),
        ref=repeats.reference,
        rp=repeats.rocketpy,
    )
    print(textwrap.fill(" ".join(legend.split()), WIDTH))
    print()
    assert costs is not None
    print_summary(results, costs, self_check)
    print(f"Load average after (1, 5, 15 min): {load_average()}")
    worst = max(max(abs(rel(r.rg.h_s, r.ref.h_s)), abs(rel(r.rg.t_s, r.ref.t_s))) for r in results)
    agree = worst <= TOLERANCE
    print(
        f"{'OK' if agree else 'FAIL'}: worst |rocketgram - SciPy| relative {worst:.2e} "
        f"(limit {TOLERANCE:.0e})"
    )
    same = all(r.array_equal for r in results)
    checked = 1 + len(ARRAY_CHECKED)
    print(
        f"{'OK' if same else 'FAIL'}: rocketgram.flights equals rocketgram.flight bit for bit "
        f"(h_S and t_S of the rocket itself and {checked - 1} more of each array)"
        + (
            ""
            if same
            else ": "
            + ", ".join(f"{r.motor} {r.rocket}" for r in results if not r.array_equal)
            + " differ"
        )
    )
    return 0 if agree and same else 1


if __name__ == "__main__":
    sys.exit(main())
