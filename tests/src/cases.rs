//! The rockets the engine is checked on, and the rockets the benches time: every set is built
//! here once, so a bench times exactly what a test checks.

use rocketgram_core::axis::{Axis, Scale};
use rocketgram_core::nomogram::{NomogramOptions, default_ranges};
use rocketgram_core::{
    DragShape, FlightConfig, FlightModel, LaunchSite, Model, Motor, STANDARD_GRAVITY,
    StandardAtmosphere, drag_parameter_kg_m,
};
use rocketgram_io::catalog::Catalog;

use crate::catalog;
use crate::motors;
use crate::reference::RefProblem;

/// One rocket on one motor at one site: what a reference problem and an apex call share.
#[derive(Debug, Clone)]
pub struct Case {
    /// The motor.
    pub motor: Motor,
    /// Liftoff mass, kg.
    pub mass_kg: f64,
    /// Drag parameter `K` at the site, kg/m.
    pub k_kg_m: f64,
    /// Site altitude above sea level (standard day), m.
    pub site_m: f64,
}

impl Case {
    /// A rocket of `diameter_m` and drag coefficient `cd` on `motor`, with the liftoff mass of
    /// thrust-to-weight `F_avg / (m g0) = ttw` but at least `min_mass_factor` times the loaded
    /// motor, at a site `site_m` high (its standard density gives `K`).
    #[must_use]
    pub fn sized(
        motor: &Motor,
        ttw: f64,
        min_mass_factor: f64,
        diameter_m: f64,
        cd: f64,
        site_m: f64,
    ) -> Self {
        let mass = (motor.curve.average_thrust_n() / (ttw * STANDARD_GRAVITY))
            .max(min_mass_factor * motor.loaded_mass_kg);
        let rho = StandardAtmosphere::standard().density(site_m);
        Self {
            motor: motor.clone(),
            mass_kg: mass,
            k_kg_m: drag_parameter_kg_m(rho, diameter_m, cd),
            site_m,
        }
    }

    /// The launch site: `site_m` high, no temperature offset.
    #[must_use]
    pub fn site(&self) -> LaunchSite {
        LaunchSite {
            altitude_m: self.site_m,
            temperature_offset_k: 0.0,
        }
    }

    /// The engine's model of this motor at this site.
    ///
    /// # Errors
    /// The engine's error, with the case.
    pub fn flight_model(&self, config: &FlightConfig) -> Result<FlightModel, String> {
        FlightModel::new(&self.motor, &self.site(), config)
            .map_err(|e| format!("{} under {:?}: {e}", self, config.model))
    }

    /// The reference problem of this case under `config`: [`RefProblem::fm`] for `fm`, else
    /// [`RefProblem::of`].
    #[must_use]
    pub fn reference(&self, config: &FlightConfig) -> RefProblem {
        match config.model {
            Model::Fm => RefProblem::fm(
                &self.motor,
                self.mass_kg,
                self.k_kg_m,
                config.gravity.g0_m_s2,
            ),
            Model::Curve | Model::Atmosphere => {
                RefProblem::of(&self.motor, self.mass_kg, self.k_kg_m, self.site_m, config)
            }
        }
    }
}

impl std::fmt::Display for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} m = {} kg, K = {:e} kg/m at {} m",
            self.motor.manufacturer, self.motor.designation, self.mass_kg, self.k_kg_m, self.site_m
        )
    }
}

/// The synthetic set (9 rockets): [`motors::synthetic_j`] from 0.9 to 14 kg and `K` from 0 to
/// 0.02 kg/m (one at 1500 m), the slow [`motors::ramp`] and the [`motors::two_pulse`] curve,
/// two rockets each.
#[must_use]
pub fn synthetic() -> Vec<Case> {
    let case = |motor: &Motor, mass_kg: f64, k_kg_m: f64, site_m: f64| Case {
        motor: motor.clone(),
        mass_kg,
        k_kg_m,
        site_m,
    };
    let j = motors::synthetic_j();
    let (ramp, two_pulse) = (motors::ramp(), motors::two_pulse());
    vec![
        case(&j, 0.9, 0.0, 0.0),
        case(&j, 1.5, 1e-3, 0.0),
        case(&j, 3.0, 5e-3, 1500.0),
        case(&j, 6.0, 0.02, 0.0),
        case(&j, 14.0, 0.01, 0.0),
        case(&ramp, 0.3, 2e-4, 0.0),
        case(&ramp, 1.2, 1e-3, 0.0),
        case(&two_pulse, 0.6, 1e-3, 0.0),
        case(&two_pulse, 1.5, 4e-3, 0.0),
    ]
}

/// The convergence set (8 rockets): [`synthetic`] without its 14 kg rocket, whose `t_S` error
/// at 8 times [`crate::accuracy::ORDER_BASE`] (9e-12) comes too close to the reference's
/// tolerance. Their fixed-step errors stay far above the reference's at every step count of
/// the order check (1.3e-11 and more) and far below saturation.
#[must_use]
pub fn convergence_set() -> Vec<Case> {
    synthetic()
        .into_iter()
        .filter(|c| c.mass_kg != 14.0)
        .collect()
}

/// The transonic drag shape `Cd(M)/Cd` of the drag-shape check: flat to Mach 0.6, a rise to 2
/// at Mach 1.1, 1.5 at Mach 2.
///
/// # Panics
/// Never (a fixed valid table).
#[must_use]
pub fn transonic_shape() -> DragShape {
    DragShape::new(&[(0.0, 1.0), (0.6, 1.0), (0.9, 1.6), (1.1, 2.0), (2.0, 1.5)])
        .expect("a sorted table")
}

/// Two rockets on [`motors::transonic`] that cross [`transonic_shape`]'s rise: 0.9 kg with
/// `K = 1e-3` (Mach above 1) and 1.5 kg with `K = 4e-3`, at sea level.
#[must_use]
pub fn transonic() -> Vec<Case> {
    let m = motors::transonic();
    [(0.9, 1e-3), (1.5, 4e-3)]
        .map(|(mass_kg, k_kg_m)| Case {
            motor: m.clone(),
            mass_kg,
            k_kg_m,
            site_m: 0.0,
        })
        .to_vec()
}

/// The class set (120 rockets on the 60 motors of [`catalog::class_motors`], classes A–O),
/// the rockets the default steps were chosen on: per motor, thrust-to-weight 8 with 1.25 motor
/// diameters and `Cd = 0.5` at sea level, and thrust-to-weight 5 with 2 motor diameters and
/// `Cd = 0.75` at 1400 m; at least 1.3 times the loaded motor's mass.
///
/// # Panics
/// When the catalogue is missing.
#[must_use]
pub fn class_set() -> Vec<Case> {
    let mut cases = Vec::new();
    for m in catalog::class_motors() {
        for (ttw, diameters, cd, site_m) in [(8.0, 1.25, 0.5, 0.0), (5.0, 2.0, 0.75, 1400.0)] {
            cases.push(Case::sized(
                m,
                ttw,
                1.3,
                diameters * m.diameter_m,
                cd,
                site_m,
            ));
        }
    }
    cases
}

/// The light set: light, fast rockets on the class-J–O motors of [`catalog::class_motors`]
/// (thrust-to-weight 20 at sea level and 40 at 1400 m, at least 1.1 times the loaded motor,
/// one motor diameter, `Cd = 0.3`): Mach 2–4.5, apexes up to 31 km, across the atmosphere's
/// layer boundaries at 11 and 20 km.
///
/// # Panics
/// When the catalogue is missing.
#[must_use]
pub fn light_set() -> Vec<Case> {
    let mut cases = Vec::new();
    for m in catalog::class_motors() {
        if !"JKLMNO".contains(m.curve.impulse_class().to_string().as_str()) {
            continue;
        }
        for (ttw, site_m) in [(20.0, 0.0), (40.0, 1400.0)] {
            cases.push(Case::sized(m, ttw, 1.1, m.diameter_m, 0.3, site_m));
        }
    }
    cases
}

/// A drag table as digitised from a plot of a slender rocket's `Cd(M)` (17 points, factors
/// relative to the low-Mach `Cd`): flat to Mach 0.7, the transonic rise to 1.72 at Mach 1.1,
/// the supersonic decline to 0.95 at Mach 4; every point is a kink of the piecewise linear
/// `Cd(M)`.
#[must_use]
pub fn digitised_drag_table() -> DragShape {
    DragShape::new(&[
        (0.0, 1.0),
        (0.3, 0.98),
        (0.5, 0.97),
        (0.7, 1.0),
        (0.8, 1.05),
        (0.9, 1.2),
        (0.95, 1.45),
        (1.0, 1.6),
        (1.05, 1.7),
        (1.1, 1.72),
        (1.2, 1.68),
        (1.4, 1.58),
        (1.6, 1.48),
        (2.0, 1.33),
        (2.5, 1.18),
        (3.0, 1.08),
        (4.0, 0.95),
    ])
    .expect("a sorted table")
}

/// The drag-table set: rockets on the class-H–M motors of [`catalog::class_motors`] that fly
/// through the [`digitised_drag_table`]'s kinks: thrust-to-weight 10 and 25, one motor
/// diameter, `Cd = 0.4`, at 0 and 1400 m (at least 1.2 times the loaded motor), kept where
/// the flight with that table (default `atmosphere`) goes above Mach 0.9 and stays below Mach 4.
///
/// # Panics
/// When the catalogue is missing.
#[must_use]
pub fn drag_table_set() -> Vec<Case> {
    let config = FlightConfig {
        drag_shape: Some(digitised_drag_table()),
        ..FlightConfig::new(Model::Atmosphere)
    };
    let mut cases = Vec::new();
    for m in catalog::class_motors() {
        if !"HIJKLM".contains(m.curve.impulse_class().to_string().as_str()) {
            continue;
        }
        for (ttw, site_m) in [(10.0, 0.0), (25.0, 1400.0)] {
            let case = Case::sized(m, ttw, 1.2, m.diameter_m, 0.4, site_m);
            let Ok(model) = case.flight_model(&config) else {
                continue;
            };
            if let Ok(a) = model.apex(case.mass_kg, case.k_kg_m)
                && a.status == rocketgram_core::FlightStatus::Apex
                && a.max_mach > 0.9
                && a.max_mach < 4.0
            {
                cases.push(case);
            }
        }
    }
    cases
}

/// The chart-corner set: the lightest, least draggy rockets the charts hold, where the
/// engine's error is largest. On the class-G–O motors of [`catalog::class_motors`] at 0 and
/// 1400 m, rockets of the default chart ranges ([`default_ranges`]) at the lightest mass and
/// 5 and 15 % up the mass axis, with the smallest `K` and 10 % up the (log) `K` axis; and on
/// the synthetic [`motors::sounding`] motor, 1.3 and 1.6 times its loaded mass with `K` from
/// 1e-3 to 4e-3 kg/m. Kept where the flight (default `atmosphere` model) reaches an apex above
/// Mach 1.2, at most Mach 5 and at most 80 km.
///
/// # Panics
/// When the catalogue is missing.
#[must_use]
pub fn chart_corner_set() -> Vec<Case> {
    let config = FlightConfig::new(Model::Atmosphere);
    let keep = |case: Case| -> Option<Case> {
        let a = case
            .flight_model(&config)
            .ok()?
            .apex(case.mass_kg, case.k_kg_m)
            .ok()?;
        let fast = a.status == rocketgram_core::FlightStatus::Apex
            && a.max_mach > 1.2
            && a.max_mach <= 5.0
            && a.h_s <= 80e3;
        fast.then_some(case)
    };
    let mut cases = Vec::new();
    for m in catalog::class_motors() {
        if !"GHIJKLMNO".contains(m.curve.impulse_class().to_string().as_str()) {
            continue;
        }
        for site_m in [0.0, 1400.0] {
            let site = LaunchSite {
                altitude_m: site_m,
                temperature_offset_k: 0.0,
            };
            let Ok(model) = FlightModel::new(m, &site, &config) else {
                continue;
            };
            let ((m_lo, m_hi), (k_lo, k_hi)) = default_ranges(m, &model);
            for (mass_share, k_share) in [(0.0, 0.0), (0.05, 0.0), (0.0, 0.1), (0.15, 0.1)] {
                let case = Case {
                    motor: m.clone(),
                    mass_kg: m_lo + mass_share * (m_hi - m_lo),
                    k_kg_m: k_lo * (k_hi / k_lo).powf(k_share),
                    site_m,
                };
                cases.extend(keep(case));
            }
        }
    }
    let sounding = motors::sounding();
    for site_m in [0.0, 1400.0] {
        for mass_factor in [1.3, 1.6] {
            for k in [1e-3, 2e-3, 4e-3] {
                let case = Case {
                    motor: sounding.clone(),
                    mass_kg: mass_factor * sounding.loaded_mass_kg,
                    k_kg_m: k,
                    site_m,
                };
                cases.extend(keep(case));
            }
        }
    }
    cases
}

/// Manufacturer of every bench motor, and the folder of the `catalogue` bench.
pub const MANUFACTURER: &str = "AeroTech";

/// The medium motor of the `apex` bench and the motor of `surface` and `nomogram`: AeroTech
/// J350W (1.5 s burn).
pub const MEDIUM: &str = "J350W";

/// The short burner of the `apex` bench: AeroTech G339N, 0.35 s burn in the metadata (the
/// shortest AeroTech G).
pub const SHORT: &str = "G339N";

/// The long burner of the `apex` bench: AeroTech K185W, 6.87 s burn in the metadata (a K with
/// a burn of at least 4 s).
pub const LONG: &str = "K185W";

/// Burn-time limits the `apex` bench motors must meet (checked against the catalogue, so an
/// update that changes them is noticed): short below 1 s, long at least 4 s.
pub const SHORT_MAX_BURN_S: f64 = 1.0;
/// See [`SHORT_MAX_BURN_S`].
pub const LONG_MIN_BURN_S: f64 = 4.0;

/// The model levels of the `apex` bench, in its order.
pub const APEX_MODELS: [Model; 3] = [Model::Fm, Model::Curve, Model::Atmosphere];

/// The prepared flight model of `motor` at a sea-level standard site, default configuration of
/// `model`: the setting of every bench.
///
/// # Errors
/// The engine's error for this motor and model.
pub fn bench_model(motor: &Motor, model: Model) -> Result<FlightModel, String> {
    FlightModel::new(motor, &LaunchSite::default(), &FlightConfig::new(model))
        .map_err(|e| format!("{} under {model:?}: {e}", motor.designation))
}

/// The three motors of the `apex` bench, [`SHORT`], [`MEDIUM`], [`LONG`], each with its
/// catalogue burn time.
///
/// # Errors
/// A missing motor, or a burn time outside [`SHORT_MAX_BURN_S`] / [`LONG_MIN_BURN_S`].
pub fn apex_motors(cat: &Catalog) -> Result<[(Motor, f64); 3], String> {
    let short = catalog::motor(cat, MANUFACTURER, SHORT)?;
    let medium = catalog::motor(cat, MANUFACTURER, MEDIUM)?;
    let long = catalog::motor(cat, MANUFACTURER, LONG)?;
    if short.1 >= SHORT_MAX_BURN_S {
        return Err(format!(
            "short motor {SHORT} burns {} s in the catalogue, not under {SHORT_MAX_BURN_S} s",
            short.1
        ));
    }
    if long.1 < LONG_MIN_BURN_S {
        return Err(format!(
            "long motor {LONG} burns {} s in the catalogue, not at least {LONG_MIN_BURN_S} s",
            long.1
        ));
    }
    Ok([short, medium, long])
}

/// A typical rocket for `motor` under `model`: liftoff mass in the middle of the default mass
/// range (linear axis) and `K` in the geometric middle of the default `K` range (log axis),
/// as `(mass_kg, k_kg_m)`.
#[must_use]
pub fn typical_rocket(motor: &Motor, model: &FlightModel) -> (f64, f64) {
    let ((m_lo, m_hi), (k_lo, k_hi)) = default_ranges(motor, model);
    (0.5 * (m_lo + m_hi), (k_lo * k_hi).sqrt())
}

/// One rocket of the `apex` bench.
#[derive(Debug, Clone)]
pub struct ApexCase {
    /// The rocket (at sea level).
    pub case: Case,
    /// The model level.
    pub model: Model,
    /// The engine's model of the motor under `model` ([`bench_model`]).
    pub flight_model: FlightModel,
    /// The motor's catalogue burn time, s.
    pub burn_s: f64,
}

/// The `apex` bench's rockets: the [`typical_rocket`] of each of [`apex_motors`] under each of
/// [`APEX_MODELS`], motor by motor.
///
/// # Errors
/// From [`apex_motors`] and [`bench_model`].
pub fn apex_cases(cat: &Catalog) -> Result<Vec<ApexCase>, String> {
    let mut out = Vec::new();
    for (motor, burn_s) in apex_motors(cat)? {
        for model in APEX_MODELS {
            let flight_model = bench_model(&motor, model)?;
            let (mass_kg, k_kg_m) = typical_rocket(&motor, &flight_model);
            out.push(ApexCase {
                case: Case {
                    motor: motor.clone(),
                    mass_kg,
                    k_kg_m,
                    site_m: 0.0,
                },
                model,
                flight_model,
                burn_s,
            });
        }
    }
    Ok(out)
}

/// The problem of the `surface` bench: [`MEDIUM`]'s surfaces on its default ranges
/// ([`default_ranges`]; mass linear, `K` logarithmic), `n` x `n` points, under `model`.
#[derive(Debug, Clone)]
pub struct SurfaceCase {
    /// The motor.
    pub motor: Motor,
    /// Its flight model ([`bench_model`]).
    pub flight_model: FlightModel,
    /// Liftoff mass axis.
    pub mass: Axis,
    /// `K` axis.
    pub k: Axis,
}

/// The `surface` bench problem of `model` on an `n` x `n` grid.
///
/// # Errors
/// A missing motor, the engine's error, or an invalid grid size.
pub fn surface_case(cat: &Catalog, model: Model, n: usize) -> Result<SurfaceCase, String> {
    let (motor, _) = catalog::motor(cat, MANUFACTURER, MEDIUM)?;
    let flight_model = bench_model(&motor, model)?;
    let ((m_lo, m_hi), (k_lo, k_hi)) = default_ranges(&motor, &flight_model);
    let mass =
        Axis::new("liftoff mass", m_lo, m_hi, n, Scale::Linear).map_err(|e| e.to_string())?;
    let k = Axis::new("K", k_lo, k_hi, n, Scale::Log).map_err(|e| e.to_string())?;
    Ok(SurfaceCase {
        motor,
        flight_model,
        mass,
        k,
    })
}

/// The problem of the `nomogram` bench: [`MEDIUM`]'s full nomogram under `atmosphere` with the
/// default options (`DEFAULT_GRID_POINTS` per axis on the default ranges, default lines).
#[derive(Debug, Clone)]
pub struct NomogramCase {
    /// The motor.
    pub motor: Motor,
    /// Its flight model ([`bench_model`] of `atmosphere`).
    pub flight_model: FlightModel,
    /// The options ([`NomogramOptions::default`]).
    pub options: NomogramOptions,
}

/// The `nomogram` bench problem.
///
/// # Errors
/// A missing motor or the engine's error.
pub fn nomogram_case(cat: &Catalog) -> Result<NomogramCase, String> {
    let (motor, _) = catalog::motor(cat, MANUFACTURER, MEDIUM)?;
    let flight_model = bench_model(&motor, Model::Atmosphere)?;
    Ok(NomogramCase {
        motor,
        flight_model,
        options: NomogramOptions::default(),
    })
}
