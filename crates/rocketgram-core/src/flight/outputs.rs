//! What a flight computation returns: the status, the apex record of a surface grid point,
//! warnings, trajectory samples and the full result of one rocket.

use serde::{Deserialize, Serialize};

/// How the flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightStatus {
    /// Lifted off, still climbing at burnout, apex found.
    Apex,
    /// Thrust never exceeds weight: the rocket stays on the pad. All heights are 0.
    NoLiftoff,
    /// Lifted off but stopped climbing before burnout (back on the pad, or descending at
    /// burnout). `h_s`, `t_s` are then the highest integration node, not a refined apex.
    SinksBeforeBurnout,
}

crate::named_enum!(FlightStatus, "flight status", [
    Apex => "apex": "lifted off, still climbing at burnout, apex found",
    NoLiftoff => "no_liftoff": "thrust never exceeds weight: the rocket stays on the pad",
    SinksBeforeBurnout => "sinks_before_burnout": "lifted off but stopped climbing before burnout",
]);

/// The apex of one flight: the numbers a surface grid needs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Apex {
    /// How the flight ended; the other fields are 0 where they do not apply.
    pub status: FlightStatus,
    /// `t_0`: liftoff time (thrust first exceeds weight), s.
    pub t_0: f64,
    /// `t_B`: burnout time (end of the thrust curve), s.
    pub t_b: f64,
    /// `h_B`: height above the site at burnout, m.
    pub h_b: f64,
    /// `v_B`: velocity at burnout, m/s.
    pub v_b: f64,
    /// `t_S`: time of the apex, s from ignition.
    pub t_s: f64,
    /// `h_S`: apex height above the site, m.
    pub h_s: f64,
    /// Largest velocity at an integration node (at burnout for `fm`), m/s.
    pub max_velocity_m_s: f64,
    /// Largest Mach number at an integration node.
    pub max_mach: f64,
    /// Liftoff thrust-to-weight `F_avg / (m g(site))`.
    pub thrust_to_weight: f64,
}

impl Apex {
    /// The coast time `t_S - t_B`, s: the ideal ejection delay (a motor's delay is counted
    /// from burnout). Negative only for a flight that does not reach an apex
    /// ([`FlightStatus::Apex`]), where callers use 0.
    #[must_use]
    pub fn coast_time_s(&self) -> f64 {
        self.t_s - self.t_b
    }

    /// `h_S` where the flight reaches an apex, else 0, as the surfaces store it: a rocket that
    /// does not fly is below every level (the searches of [`crate::ceiling`] and
    /// [`crate::calibrate`] bracket with it).
    #[must_use]
    pub fn apogee_or_zero(&self) -> f64 {
        if self.status == FlightStatus::Apex {
            self.h_s
        } else {
            0.0
        }
    }

    /// [`Self::coast_time_s`] where the flight reaches an apex, else 0, as the surfaces store it.
    #[must_use]
    pub fn coast_time_or_zero(&self) -> f64 {
        if self.status == FlightStatus::Apex {
            self.coast_time_s()
        } else {
            0.0
        }
    }

    pub(super) fn grounded(status: FlightStatus, t_b: f64, thrust_to_weight: f64) -> Self {
        Self {
            status,
            t_0: 0.0,
            t_b,
            h_b: 0.0,
            v_b: 0.0,
            t_s: 0.0,
            h_s: 0.0,
            max_velocity_m_s: 0.0,
            max_mach: 0.0,
            thrust_to_weight,
        }
    }
}

/// Something about a flight that deserves the flyer's attention.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightWarning {
    /// Liftoff thrust-to-weight below [`MIN_THRUST_TO_WEIGHT`], the usual safety minimum.
    LowThrustToWeight {
        /// `F_avg / (m g)`.
        ratio: f64,
    },
    /// Maximum Mach number above [`MAX_CREDIBLE_MACH`] with a constant `Cd`, which stops being
    /// credible there.
    HighMachConstantDrag {
        /// The maximum Mach number.
        mach: f64,
    },
}

/// One point of a sampled trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time from ignition, s (not the apex time `t_S` of [`Apex::t_s`]).
    pub time_s: f64,
    /// Height above the site, m.
    pub h_m: f64,
    /// Velocity, m/s.
    pub v_m_s: f64,
    /// Acceleration, m/s^2.
    pub a_m_s2: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Mach number.
    pub mach: f64,
}

/// The full result for one rocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// The apex and burnout numbers.
    pub apex: Apex,
    /// Liftoff mass, kg.
    pub liftoff_mass_kg: f64,
    /// `K` at the site, kg/m.
    pub k_site_kg_m: f64,
    /// Ideal ejection delay `t_S - t_B`, s (0 unless the status is [`FlightStatus::Apex`]).
    pub ideal_delay_s: f64,
    /// The nearest delay the motor is sold with, s.
    pub nearest_delay_s: Option<f64>,
    /// `nearest - ideal`, s: positive means the charge fires after the apex.
    pub delay_error_s: Option<f64>,
    /// Warnings.
    pub warnings: Vec<FlightWarning>,
    /// Sampled trajectory (empty unless requested): every integration node, including the pad
    /// phase before liftoff and the final coast to the apex.
    pub trajectory: Vec<Sample>,
}
