//! Synthetic motors: hand-drawn thrust curves that are not catalogue data, for shapes the
//! catalogue does not isolate (a slow ramp, two pulses, a sustain below weight).

use rocketgram_core::{Delays, Motor, ThrustCurve};

/// A 38 mm, 0.3 m motor named `TEST` from hand-written points `(t, F)`, its propellant and
/// loaded mass (kg) and delays (s).
///
/// # Panics
/// When the points are not a valid thrust curve (a programming error in a test).
#[must_use]
pub fn motor(points: &[(f64, f64)], propellant_kg: f64, loaded_kg: f64, delays: &[f64]) -> Motor {
    Motor {
        designation: "TEST".to_owned(),
        manufacturer: "Test".to_owned(),
        diameter_m: 0.038,
        length_m: 0.3,
        propellant_mass_kg: propellant_kg,
        loaded_mass_kg: loaded_kg,
        delays: Delays {
            seconds: delays.to_vec(),
            plugged: false,
        },
        curve: ThrustCurve::new(points).expect("valid test curve"),
        mass_curve: None,
    }
}

/// A hand-drawn 38 mm J-class curve with an ignition spike and a long tail (J350W-like shape;
/// not the catalogue data): 2.0 s burn, 376 g propellant, 651 g loaded, delays 6-10-14.
#[must_use]
pub fn synthetic_j() -> Motor {
    motor(
        &[
            (0.0, 0.0),
            (0.04, 700.0),
            (0.4, 515.0),
            (0.8, 415.0),
            (1.2, 345.0),
            (1.4, 300.0),
            (1.5, 180.0),
            (1.7, 80.0),
            (1.9, 25.0),
            (2.0, 0.0),
        ],
        0.376,
        0.651,
        &[6.0, 10.0, 14.0],
    )
}

/// A slow ramp to 30 N in 0.5 s, then down to 10 N at 3 s: the liftoff lies well inside the
/// first segment; 30 g propellant, 60 g loaded.
#[must_use]
pub fn ramp() -> Motor {
    motor(
        &[(0.0, 0.0), (0.5, 30.0), (3.0, 10.0), (3.2, 0.0)],
        0.03,
        0.06,
        &[],
    )
}

/// Two pulses with 2 s without thrust between them (the gap must get burn steps too); 60 g
/// propellant, 120 g loaded.
#[must_use]
pub fn two_pulse() -> Motor {
    motor(
        &[
            (0.0, 0.0),
            (0.05, 60.0),
            (1.0, 40.0),
            (1.05, 0.0),
            (3.0, 0.0),
            (3.05, 50.0),
            (4.0, 30.0),
            (4.05, 0.0),
        ],
        0.06,
        0.12,
        &[],
    )
}

/// A sounding-rocket motor: 4.5 kN falling to 3.5 kN over 8 s (about 32 kN s, an O), 16 kg
/// propellant, 22 kg loaded: light rockets on it reach Mach 4–5 and apexes of 50–80 km, the
/// top of what the charts' atmosphere (86 km) holds.
#[must_use]
pub fn sounding() -> Motor {
    motor(
        &[(0.0, 0.0), (0.1, 4500.0), (8.0, 3500.0), (8.3, 0.0)],
        16.0,
        22.0,
        &[],
    )
}

/// A 100 N spike for 0.1 s, then a 1 N sustain until 5 s: a 1 kg rocket lifts off and falls
/// back while still burning; 10 g propellant, 50 g loaded.
#[must_use]
pub fn sinking_spike() -> Motor {
    motor(
        &[
            (0.0, 0.0),
            (0.05, 100.0),
            (0.1, 100.0),
            (0.15, 1.0),
            (5.0, 1.0),
            (5.01, 0.0),
        ],
        0.01,
        0.05,
        &[],
    )
}

/// A hard 0.9 s burn (900 N peak, 700 N at 0.8 s) that takes a light rocket past Mach 1; 300 g
/// propellant, 600 g loaded.
#[must_use]
pub fn transonic() -> Motor {
    motor(
        &[(0.0, 0.0), (0.02, 900.0), (0.8, 700.0), (0.9, 0.0)],
        0.3,
        0.6,
        &[],
    )
}
