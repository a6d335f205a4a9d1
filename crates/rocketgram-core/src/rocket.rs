//! The flyer's rocket: what it weighs without a motor, its body, its drag (a constant `Cd` or a
//! `Cd(Mach)` table), its motor mount, the rail it leaves from, and how sure the flyer is of the
//! drag and the mass; plus the day's launch conditions.
//!
//! A [`RocketDescription`] meets a motor as a [`crate::Rocket`] of the flight engine: liftoff mass
//! = dry mass + the motor's loaded mass, `K = rho(site) pi d^2/4 Cd0` with `Cd0` the drag
//! coefficient at low Mach ([`RocketDrag::cd_low_mach`]). `K` stays the chart axis; a table adds
//! the drag shape `Cd(M)/Cd0` ([`crate::DragShape`]) on top of it, so a `Cd` uncertainty scales
//! the whole table.
//!
//! Real drag tables are often digitised plots: [`CdTable::from_points`] sorts them by Mach and
//! merges repeated Mach numbers (mean of their values), and says what it did
//! ([`TableCleanup`]); beyond its ends a table holds its end values (the guide warns when a
//! flight goes faster than the table's last Mach number).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::flight::{Drag, DragShape, FlightConfig, LaunchSite, Rocket, drag_parameter_kg_m};

/// Rail (or rod) length when none is given, m: ThrustCurve.org's Motor Guide uses 1 m (3 ft).
pub const DEFAULT_RAIL_LENGTH_M: f64 = 1.0;

/// Largest Mach number a drag table may hold.
pub const MAX_TABLE_MACH: f64 = 50.0;

/// Largest drag coefficient accepted anywhere (ThrustCurve.org's guide accepts 0.1 to 5).
pub const MAX_CD: f64 = 5.0;

/// A drag coefficient table `Cd(M)`: strictly increasing Mach numbers, one `Cd` each, linear in
/// between and constant beyond the ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CdTable {
    mach: Vec<f64>,
    cd: Vec<f64>,
}

/// A Mach number that appeared more than once in a table, and the values merged there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MergedMach {
    /// The Mach number.
    pub mach: f64,
    /// How many points had it.
    pub count: usize,
    /// Smallest and largest of their `Cd` values (the table keeps their mean).
    pub cd_min: f64,
    /// See `cd_min`.
    pub cd_max: f64,
}

/// What [`CdTable::from_points`] did to the points it was given.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TableCleanup {
    /// Points given.
    pub points_given: usize,
    /// Points whose Mach number was below that of the point before them (the table was sorted).
    pub out_of_order: usize,
    /// Repeated Mach numbers, merged into one point each (their mean `Cd`).
    pub merged: Vec<MergedMach>,
}

impl TableCleanup {
    /// Whether the points were used as given.
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.out_of_order == 0 && self.merged.is_empty()
    }

    /// One sentence saying what was done, or `None` for a clean table.
    #[must_use]
    pub fn describe(&self) -> Option<String> {
        if self.is_clean() {
            return None;
        }
        let mut parts = Vec::new();
        if self.out_of_order > 0 {
            parts.push(format!(
                "sorted by Mach ({} of {} points were out of order)",
                self.out_of_order, self.points_given
            ));
        }
        if !self.merged.is_empty() {
            let shown: Vec<String> = self
                .merged
                .iter()
                .take(4)
                .map(|m| {
                    format!(
                        "Mach {} ({} values, Cd {}..{})",
                        m.mach, m.count, m.cd_min, m.cd_max
                    )
                })
                .collect();
            let more = self.merged.len().saturating_sub(4);
            parts.push(format!(
                "merged {} repeated Mach number{} into their mean Cd: {}{}",
                self.merged.len(),
                if self.merged.len() == 1 { "" } else { "s" },
                shown.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            ));
        }
        Some(parts.join("; "))
    }
}

impl CdTable {
    /// Builds a table from `(Mach, Cd)` points in any order: sorts them by Mach (stable, so
    /// equal Mach numbers keep their order) and merges points of equal Mach into one with their
    /// mean `Cd`.
    ///
    /// # Errors
    /// [`Error::InvalidDragTable`] naming the point (its index in `points`) unless there is at
    /// least one point, every Mach number is finite and within `0..=MAX_TABLE_MACH` and every
    /// `Cd` finite and within `(0, MAX_CD]`.
    pub fn from_points(points: &[(f64, f64)]) -> Result<(Self, TableCleanup)> {
        let bad = |index: usize, reason: String| Err(Error::InvalidDragTable { index, reason });
        if points.is_empty() {
            return bad(0, "the table has no points".to_owned());
        }
        for (i, &(m, cd)) in points.iter().enumerate() {
            if !(m.is_finite() && (0.0..=MAX_TABLE_MACH).contains(&m)) {
                return bad(
                    i,
                    format!("Mach number {m} must be finite and within 0 to {MAX_TABLE_MACH}"),
                );
            }
            if !(cd.is_finite() && cd > 0.0 && cd <= MAX_CD) {
                return bad(
                    i,
                    format!("Cd {cd} must be finite, above 0 and at most {MAX_CD}"),
                );
            }
        }
        let out_of_order = points.windows(2).filter(|w| w[1].0 < w[0].0).count();
        let mut sorted = points.to_vec();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut mach = Vec::with_capacity(sorted.len());
        let mut cd = Vec::with_capacity(sorted.len());
        let mut merged = Vec::new();
        let mut i = 0;
        while i < sorted.len() {
            let m = sorted[i].0;
            let j = i + sorted[i..].iter().take_while(|p| p.0 == m).count();
            let group = &sorted[i..j];
            let sum: f64 = group.iter().map(|p| p.1).sum();
            mach.push(m);
            cd.push(sum / group.len() as f64);
            if group.len() > 1 {
                let (lo, hi) = group
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        (lo.min(p.1), hi.max(p.1))
                    });
                merged.push(MergedMach {
                    mach: m,
                    count: group.len(),
                    cd_min: lo,
                    cd_max: hi,
                });
            }
            i = j;
        }
        let cleanup = TableCleanup {
            points_given: points.len(),
            out_of_order,
            merged,
        };
        Ok((Self { mach, cd }, cleanup))
    }

    /// The `(Mach, Cd)` points, sorted, one per Mach number.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.mach.iter().copied().zip(self.cd.iter().copied())
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.mach.len()
    }

    /// Whether the table is empty (never, once built).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.mach.is_empty()
    }

    /// `Cd` at low Mach: the value the table holds below its first Mach number (its first
    /// point). `K` is built from it.
    #[must_use]
    pub fn cd_low_mach(&self) -> f64 {
        self.cd[0]
    }

    /// The last Mach number of the table; beyond it the table holds its last value.
    #[must_use]
    pub fn end_mach(&self) -> f64 {
        self.mach[self.mach.len() - 1]
    }

    /// `Cd(M)`: linear between points, constant beyond the ends.
    #[must_use]
    pub fn cd_at(&self, mach: f64) -> f64 {
        self.cd_low_mach() * self.shape_unchecked().factor_at(mach)
    }

    fn shape_unchecked(&self) -> DragShape {
        let c0 = self.cd_low_mach();
        let points: Vec<(f64, f64)> = self.points().map(|(m, c)| (m, c / c0)).collect();
        // Sorted, strictly increasing, finite and positive by construction.
        DragShape::new(&points).unwrap_or_else(|_| unreachable!("a CdTable is a valid shape"))
    }

    /// The drag shape `Cd(M)/Cd0` of the flight engine.
    #[must_use]
    pub fn shape(&self) -> DragShape {
        self.shape_unchecked()
    }
}

/// How the rocket's drag coefficient is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RocketDrag {
    /// A constant `Cd` (credible below about Mach 0.8: see [`crate::flight::MAX_CREDIBLE_MACH`]).
    Constant {
        /// The drag coefficient.
        cd: f64,
    },
    /// `Cd(Mach)` tables.
    Table {
        /// Power-off (coasting) drag: flown for the whole flight.
        power_off: CdTable,
        /// Power-on (thrusting) drag, when the source has one. Read and reported; the engine
        /// flies `power_off` in the burn too (it has one drag shape per flight).
        power_on: Option<CdTable>,
    },
}

impl RocketDrag {
    /// `Cd` at low Mach: the constant, or the table's first value. `K` uses it.
    #[must_use]
    pub fn cd_low_mach(&self) -> f64 {
        match self {
            Self::Constant { cd } => *cd,
            Self::Table { power_off, .. } => power_off.cd_low_mach(),
        }
    }

    /// The engine's drag shape: `None` for a constant `Cd`.
    #[must_use]
    pub fn shape(&self) -> Option<DragShape> {
        match self {
            Self::Constant { .. } => None,
            Self::Table { power_off, .. } => Some(power_off.shape()),
        }
    }

    /// The last Mach number of the flown table (`None` for a constant `Cd`).
    #[must_use]
    pub fn table_end_mach(&self) -> Option<f64> {
        match self {
            Self::Constant { .. } => None,
            Self::Table { power_off, .. } => Some(power_off.end_mach()),
        }
    }
}

/// A rocket as its flyer knows it, without a motor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RocketDescription {
    /// A name for reports.
    pub name: Option<String>,
    /// Mass ready to fly without the motor, kg.
    pub dry_mass_kg: f64,
    /// Body (reference) diameter, m: `A = pi d^2 / 4`.
    pub diameter_m: f64,
    /// Drag coefficient.
    pub drag: RocketDrag,
    /// Motor mount (tube) diameter, m: motors of this diameter fit.
    pub mount_diameter_m: f64,
    /// Longest motor the mount takes, m (`None`: any length).
    pub max_motor_length_m: Option<f64>,
    /// Usable length of the launch rail or rod, m.
    pub rail_length_m: f64,
    /// Half width of the `Cd` uncertainty, absolute, on the low-Mach `Cd` (a table is scaled
    /// as a whole): `Cd0 ± cd_uncertainty`. 0: none stated.
    pub cd_uncertainty: f64,
    /// Half width of the dry-mass uncertainty, kg. 0: none stated.
    pub dry_mass_uncertainty_kg: f64,
}

fn out_of_range(name: &'static str, value: f64, allowed: &'static str) -> Error {
    Error::OutOfRange {
        name,
        value,
        allowed,
    }
}

impl RocketDescription {
    /// A rocket with a constant `Cd`, the default rail and no stated uncertainty.
    #[must_use]
    pub fn new(dry_mass_kg: f64, diameter_m: f64, cd: f64, mount_diameter_m: f64) -> Self {
        Self {
            name: None,
            dry_mass_kg,
            diameter_m,
            drag: RocketDrag::Constant { cd },
            mount_diameter_m,
            max_motor_length_m: None,
            rail_length_m: DEFAULT_RAIL_LENGTH_M,
            cd_uncertainty: 0.0,
            dry_mass_uncertainty_kg: 0.0,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the field: dry mass finite and within `(0, 10000]` kg;
    /// diameter within `(0, 10]` m; constant `Cd` within `(0, MAX_CD]`; mount diameter within
    /// `(0, 10]` m and not above the body diameter; maximum motor length `> 0` and at most
    /// 100 m; rail length within `0..=100` m; `Cd` uncertainty `>= 0` and below the low-Mach
    /// `Cd`; dry-mass uncertainty `>= 0` and below the dry mass.
    pub fn validate(&self) -> Result<()> {
        let finite_in = |v: f64, lo: f64, hi: f64| v.is_finite() && v > lo && v <= hi;
        if !finite_in(self.dry_mass_kg, 0.0, 10_000.0) {
            return Err(out_of_range(
                "dry mass",
                self.dry_mass_kg,
                "finite, above 0 and at most 10000 kg",
            ));
        }
        if !finite_in(self.diameter_m, 0.0, 10.0) {
            return Err(out_of_range(
                "diameter",
                self.diameter_m,
                "finite, above 0 and at most 10 m",
            ));
        }
        if let RocketDrag::Constant { cd } = self.drag
            && !finite_in(cd, 0.0, MAX_CD)
        {
            return Err(out_of_range("Cd", cd, "finite, above 0 and at most 5"));
        }
        if !finite_in(self.mount_diameter_m, 0.0, 10.0) {
            return Err(out_of_range(
                "mount diameter",
                self.mount_diameter_m,
                "finite, above 0 and at most 10 m",
            ));
        }
        if self.mount_diameter_m > self.diameter_m {
            return Err(out_of_range(
                "mount diameter",
                self.mount_diameter_m,
                "not above the body diameter",
            ));
        }
        if let Some(l) = self.max_motor_length_m
            && !finite_in(l, 0.0, 100.0)
        {
            return Err(out_of_range(
                "max motor length",
                l,
                "finite, above 0 and at most 100 m",
            ));
        }
        if !(self.rail_length_m.is_finite() && (0.0..=100.0).contains(&self.rail_length_m)) {
            return Err(out_of_range(
                "rail length",
                self.rail_length_m,
                "finite, 0 to 100 m",
            ));
        }
        let cd0 = self.drag.cd_low_mach();
        if !(self.cd_uncertainty.is_finite()
            && self.cd_uncertainty >= 0.0
            && self.cd_uncertainty < cd0)
        {
            return Err(out_of_range(
                "Cd uncertainty",
                self.cd_uncertainty,
                "finite, >= 0 and below the (low-Mach) Cd",
            ));
        }
        if !(self.dry_mass_uncertainty_kg.is_finite()
            && self.dry_mass_uncertainty_kg >= 0.0
            && self.dry_mass_uncertainty_kg < self.dry_mass_kg)
        {
            return Err(out_of_range(
                "dry mass uncertainty",
                self.dry_mass_uncertainty_kg,
                "finite, >= 0 and below the dry mass",
            ));
        }
        Ok(())
    }

    /// Whether any uncertainty is stated.
    #[must_use]
    pub fn has_uncertainty(&self) -> bool {
        self.cd_uncertainty > 0.0 || self.dry_mass_uncertainty_kg > 0.0
    }

    /// Liftoff mass with a motor of loaded mass `motor_loaded_kg`, kg.
    #[must_use]
    pub fn liftoff_mass_kg(&self, motor_loaded_kg: f64) -> f64 {
        self.dry_mass_kg + motor_loaded_kg
    }

    /// The lowest and highest liftoff mass the stated dry-mass uncertainty allows, kg.
    #[must_use]
    pub fn liftoff_mass_range_kg(&self, motor_loaded_kg: f64) -> (f64, f64) {
        let m = self.liftoff_mass_kg(motor_loaded_kg);
        (
            m - self.dry_mass_uncertainty_kg,
            m + self.dry_mass_uncertainty_kg,
        )
    }

    /// `K = rho A Cd0` at a site of density `density_kg_m3`, kg/m.
    #[must_use]
    pub fn k_kg_m(&self, density_kg_m3: f64) -> f64 {
        drag_parameter_kg_m(density_kg_m3, self.diameter_m, self.drag.cd_low_mach())
    }

    /// The lowest and highest `K` the stated `Cd` uncertainty allows, kg/m.
    #[must_use]
    pub fn k_range_kg_m(&self, density_kg_m3: f64) -> (f64, f64) {
        let cd0 = self.drag.cd_low_mach();
        let k = |cd: f64| drag_parameter_kg_m(density_kg_m3, self.diameter_m, cd);
        (k(cd0 - self.cd_uncertainty), k(cd0 + self.cd_uncertainty))
    }

    /// The engine's rocket on a motor of loaded mass `motor_loaded_kg`.
    #[must_use]
    pub fn flight_rocket(&self, motor_loaded_kg: f64) -> Rocket {
        Rocket {
            liftoff_mass_kg: self.liftoff_mass_kg(motor_loaded_kg),
            drag: Drag::Body {
                diameter_m: self.diameter_m,
                cd: self.drag.cd_low_mach(),
            },
        }
    }

    /// `base` with this rocket's drag shape (a table), or without one (a constant `Cd`).
    #[must_use]
    pub fn flight_config(&self, base: &FlightConfig) -> FlightConfig {
        FlightConfig {
            drag_shape: self.drag.shape(),
            ..base.clone()
        }
    }
}

/// The day's launch conditions.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LaunchConditions {
    /// Site altitude and temperature of the day.
    pub site: LaunchSite,
    /// Ceiling (waiver) height above the site (ground level), m.
    pub ceiling_agl_m: Option<f64>,
}

impl LaunchConditions {
    /// Checks the site and the ceiling.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for the site (see [`LaunchSite::validate`]) or a ceiling that is
    /// not finite and above 0 m.
    pub fn validate(&self) -> Result<()> {
        self.site.validate()?;
        if let Some(c) = self.ceiling_agl_m
            && !(c.is_finite() && c > 0.0)
        {
            return Err(out_of_range("ceiling", c, "finite and above 0 m"));
        }
        Ok(())
    }
}

/// The temperature offset from the standard day at `altitude_m` that makes the air there
/// `temperature_k`, K: the engine's [`LaunchSite::temperature_offset_k`] from a thermometer
/// reading at the pad.
#[must_use]
pub fn temperature_offset_for(altitude_m: f64, temperature_k: f64) -> f64 {
    let standard = crate::atmosphere::StandardAtmosphere::standard().at(altitude_m);
    temperature_k - standard.temperature_k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_sorted_and_repeated_mach_numbers_merged() {
        // A digitised plot: out of order, Mach 0.8 twice, Mach 1.0 three times.
        let pts = [
            (0.8, 0.50),
            (0.1, 0.40),
            (1.0, 0.70),
            (0.5, 0.42),
            (0.8, 0.54),
            (1.0, 0.74),
            (1.0, 0.72),
        ];
        let (t, c) = CdTable::from_points(&pts).unwrap();
        let got: Vec<(f64, f64)> = t.points().collect();
        assert_eq!(got.len(), 4);
        assert_eq!(got[0], (0.1, 0.40));
        assert_eq!(got[1], (0.5, 0.42));
        assert_eq!(got[2].0, 0.8);
        assert!((got[2].1 - 0.52).abs() < 1e-15);
        assert!((got[3].1 - 0.72).abs() < 1e-15);
        // Points 1 (0.1 after 0.8) and 3 (0.5 after 1.0) were out of order.
        assert_eq!(c.out_of_order, 2);
        assert_eq!(c.merged.len(), 2);
        assert_eq!((c.merged[1].count, c.merged[1].cd_min), (3, 0.70));
        let text = c.describe().unwrap();
        assert!(
            text.contains("sorted by Mach") && text.contains("Mach 1 (3 values"),
            "{text}"
        );
        // K uses the low-Mach value; the shape is relative to it and held beyond the ends.
        assert_eq!(t.cd_low_mach(), 0.40);
        assert!((t.cd_at(0.0) - 0.40).abs() < 1e-15);
        assert!((t.cd_at(0.3) - 0.41).abs() < 1e-15);
        assert!((t.cd_at(3.0) - 0.72).abs() < 1e-15);
        assert_eq!(t.end_mach(), 1.0);
    }

    #[test]
    fn bad_tables_name_the_point() {
        let e = CdTable::from_points(&[(0.1, 0.5), (0.2, f64::NAN)]).unwrap_err();
        assert!(matches!(e, Error::InvalidDragTable { index: 1, .. }), "{e}");
        let e = CdTable::from_points(&[(-0.1, 0.5)]).unwrap_err();
        assert!(e.to_string().contains("Mach number -0.1"), "{e}");
        assert!(CdTable::from_points(&[]).is_err());
        assert!(CdTable::from_points(&[(0.5, 0.0)]).is_err());
    }

    #[test]
    fn validation_names_the_field() {
        let ok = RocketDescription::new(1.2, 0.054, 0.55, 0.038);
        ok.validate().unwrap();
        let mut r = ok.clone();
        r.mount_diameter_m = 0.075;
        assert!(
            r.validate()
                .unwrap_err()
                .to_string()
                .contains("mount diameter")
        );
        let mut r = ok.clone();
        r.cd_uncertainty = 0.6;
        assert!(
            r.validate()
                .unwrap_err()
                .to_string()
                .contains("Cd uncertainty")
        );
        let mut r = ok.clone();
        r.dry_mass_kg = f64::NAN;
        assert!(r.validate().unwrap_err().to_string().contains("dry mass"));
        let mut r = ok;
        r.dry_mass_uncertainty_kg = 1.2;
        assert!(
            r.validate()
                .unwrap_err()
                .to_string()
                .contains("dry mass uncertainty")
        );
    }

    #[test]
    fn masses_and_k_from_their_definitions() {
        let mut r = RocketDescription::new(1.2, 0.054, 0.5, 0.038);
        r.cd_uncertainty = 0.05;
        r.dry_mass_uncertainty_kg = 0.1;
        assert_eq!(r.liftoff_mass_kg(0.3), 1.5);
        assert_eq!(r.liftoff_mass_range_kg(0.3), (1.4, 1.6));
        let area = std::f64::consts::PI * 0.054 * 0.054 / 4.0;
        assert!((r.k_kg_m(1.225) - 1.225 * area * 0.5).abs() < 1e-16);
        let (lo, hi) = r.k_range_kg_m(1.225);
        assert!((lo - 1.225 * area * 0.45).abs() < 1e-16);
        assert!((hi - 1.225 * area * 0.55).abs() < 1e-16);
    }

    #[test]
    fn temperature_offset_from_a_reading() {
        // US76: 288.15 K at sea level, lapse 6.5 K/km: 275.15 K at 2000 m geopotential.
        assert!((temperature_offset_for(0.0, 303.15) - 15.0).abs() < 1e-12);
        let z = crate::atmosphere::geometric_height_m(2000.0);
        assert!((temperature_offset_for(z, 275.15)).abs() < 1e-9);
    }
}
