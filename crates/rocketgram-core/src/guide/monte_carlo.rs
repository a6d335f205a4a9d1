//! Monte Carlo over what the flyer does not know exactly: `Cd`, dry mass, the motor's total
//! impulse, the temperature of the day and the delay charge's burn time. Seeded and
//! reproducible: the same seed gives the same samples on any number of threads.
//!
//! **Model.** Every stated `±` is a bound, and each quantity is drawn uniformly within it,
//! independently: `Cd0 ± dCd` (the whole table scaled), dry mass `± dm`, total impulse `± f`
//! (the thrust curve scaled by `1 + u f`, masses kept), the site temperature `± dT` and the
//! delay `± dt`. The temperature takes [`TEMPERATURE_LEVELS`] evenly spaced values across its
//! range (each flight of a new temperature needs a new density table, 0.2 ms; the levels keep
//! the cost per sample that of one flight). Samples that do not reach an apex are counted and
//! left out of the percentiles.
//!
//! **Results.** The 5th, 50th and 95th percentiles (linear between order statistics, numpy's
//! default) of the apogee, of the apex time and of the time from the apex to the ejection
//! charge (`t_B + delay - t_S`: positive fires after the apex). With only `Cd` and mass varying
//! every sample lies in the corner range of [`super::range`] (test
//! `monte_carlo_is_reproducible_and_inside_the_corner_range` in `tests/it/guide.rs`).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::flight::{Drag, FlightConfig, FlightModel, FlightStatus, LaunchSite};
use crate::motor::Motor;
use crate::rocket::RocketDescription;

/// Total-impulse uncertainty when none is given and the motor's data files do not spread more.
pub const DEFAULT_IMPULSE_FRACTION: f64 = 0.05;
/// Delay-time uncertainty when none is given, s (the order of the manufacturers' tolerance).
pub const DEFAULT_DELAY_TIME_S: f64 = 1.0;
/// Temperatures sampled across the temperature range.
pub const TEMPERATURE_LEVELS: usize = 15;
/// Most samples of one run (per motor): 1e5 samples give the 5th and 95th percentiles to about
/// 0.1 % of the spread, take about 40 bytes each and a few seconds per motor on two cores.
/// Checked by `monte_carlo_samples_are_capped` in `tests/it/cli_limits.rs`.
pub const MAX_SAMPLES: usize = 100_000;

/// What a Monte Carlo run varies, besides the rocket's own `Cd` and mass uncertainties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloOptions {
    /// Samples.
    pub samples: usize,
    /// Seed of the random generator (PCG-64).
    pub seed: u64,
    /// Total-impulse half width as a fraction; `None`: the spread of the motor's data files
    /// (the largest relative deviation of a file's total impulse from the selected one), at
    /// least [`DEFAULT_IMPULSE_FRACTION`].
    pub impulse_fraction: Option<f64>,
    /// Site temperature half width, K.
    pub temperature_k: f64,
    /// Delay-time half width, s.
    pub delay_time_s: f64,
}

impl Default for MonteCarloOptions {
    fn default() -> Self {
        Self {
            samples: 10_000,
            seed: 0,
            impulse_fraction: None,
            temperature_k: 0.0,
            delay_time_s: DEFAULT_DELAY_TIME_S,
        }
    }
}

impl MonteCarloOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless samples are 1 to [`MAX_SAMPLES`], the impulse fraction is
    /// within `0..1`, the temperature within `0..=50` K and the delay time within `0..=10` s.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, allowed| {
            Err(Error::OutOfRange {
                name,
                value,
                allowed,
            })
        };
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return bad("Monte Carlo samples", self.samples as f64, "1 to 100000");
        }
        if let Some(f) = self.impulse_fraction
            && !(f.is_finite() && (0.0..1.0).contains(&f))
        {
            return bad("impulse uncertainty", f, "a fraction, 0 to below 1");
        }
        if !(self.temperature_k.is_finite() && (0.0..=50.0).contains(&self.temperature_k)) {
            return bad("temperature uncertainty", self.temperature_k, "0 to 50 K");
        }
        if !(self.delay_time_s.is_finite() && (0.0..=10.0).contains(&self.delay_time_s)) {
            return bad("delay time uncertainty", self.delay_time_s, "0 to 10 s");
        }
        Ok(())
    }
}

/// The 5th, 50th and 95th percentiles of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
}

impl Percentiles {
    /// The percentiles of `values` (sorted here), linear between order statistics; `None` for
    /// an empty sample.
    #[must_use]
    pub fn of(values: &mut [f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        values.sort_by(f64::total_cmp);
        let at = |p: f64| {
            let x = p * (values.len() - 1) as f64;
            // `x` is within 0..len-1, so the floor converts exactly.
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let i = x.floor() as usize;
            let j = (i + 1).min(values.len() - 1);
            values[i] + (values[j] - values[i]) * (x - i as f64)
        };
        Some(Self {
            p5: at(0.05),
            p50: at(0.5),
            p95: at(0.95),
        })
    }
}

/// Where the impulse uncertainty of a run came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpulseSource {
    /// Given by the user.
    Given,
    /// The spread of the motor's data files.
    DataFiles,
    /// [`DEFAULT_IMPULSE_FRACTION`] (one data file, or files that agree closer).
    Default,
}

crate::named_enum!(ImpulseSource, "impulse uncertainty source", [
    Given => "given": "given by the user",
    DataFiles => "data_files": "the spread of the motor's data files",
    Default => "default": "5 %: one data file, or files that agree closer",
]);

/// The result of a Monte Carlo run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloSummary {
    /// Samples drawn.
    pub samples: usize,
    /// Samples that reached an apex (the percentiles are over these).
    pub flown: usize,
    /// The seed.
    pub seed: u64,
    /// Total-impulse half width used, fraction.
    pub impulse_fraction: f64,
    /// Where it came from.
    pub impulse_source: ImpulseSource,
    /// Temperature half width, K.
    pub temperature_k: f64,
    /// Delay-time half width, s.
    pub delay_time_s: f64,
    /// The delay flown, s (`None`: no delay, no ejection times).
    pub delay_s: Option<f64>,
    /// Apogee, m.
    pub apogee_m: Option<Percentiles>,
    /// Apex time, s.
    pub apex_time_s: Option<Percentiles>,
    /// Ejection charge minus apex time, s (positive: after the apex).
    pub ejection_after_apex_s: Option<Percentiles>,
}

/// The impulse half width of a run: the given one, else the largest relative deviation of the
/// other data files' total impulses from the selected one's, at least the default.
#[must_use]
pub fn impulse_fraction(
    given: Option<f64>,
    selected_ns: f64,
    others_ns: &[f64],
) -> (f64, ImpulseSource) {
    if let Some(f) = given {
        return (f, ImpulseSource::Given);
    }
    let spread = others_ns
        .iter()
        .map(|i| (i / selected_ns - 1.0).abs())
        .fold(0.0, f64::max);
    if spread > DEFAULT_IMPULSE_FRACTION {
        (spread, ImpulseSource::DataFiles)
    } else {
        (DEFAULT_IMPULSE_FRACTION, ImpulseSource::Default)
    }
}

/// The PCG-64 generator's next `u64` mapped to `[-1, 1)`.
fn symmetric(rng: &mut rand_pcg::Pcg64) -> f64 {
    use rand_core::Rng;
    // 53 random bits: a uniform double in [0, 1).
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0);
    2.0 * u - 1.0
}

/// Apogee, apex time and burnout time of a sample that reaches an apex.
type Flown = Option<(f64, f64, f64)>;

/// One sample's draws.
#[derive(Debug, Clone, Copy)]
struct Draw {
    cd: f64,
    dry_mass_kg: f64,
    impulse_scale: f64,
    level: usize,
    delay_offset_s: f64,
}

/// A Monte Carlo run of one rocket on one motor.
#[derive(Debug, Clone, Copy)]
pub struct MonteCarloRun<'a> {
    /// The motor (its selected curve).
    pub motor: &'a Motor,
    /// The rocket, with its `Cd` and mass uncertainties.
    pub rocket: &'a RocketDescription,
    /// The site (its temperature offset is the centre of the temperature range).
    pub site: &'a LaunchSite,
    /// The flight configuration (the rocket's drag shape is set from the rocket).
    pub config: &'a FlightConfig,
    /// The delay flown, s.
    pub delay_s: Option<f64>,
    /// Total-impulse half width, fraction, and where it came from.
    pub impulse: (f64, ImpulseSource),
    /// The other options.
    pub options: &'a MonteCarloOptions,
}

impl MonteCarloRun<'_> {
    /// Runs the samples in parallel.
    ///
    /// # Errors
    /// Invalid options, or the engine's error for a sample (an invalid input, a failed
    /// integration).
    pub fn run(&self) -> Result<MonteCarloSummary> {
        let o = self.options;
        o.validate()?;
        self.rocket.validate()?;
        let (impulse_fraction, impulse_source) = self.impulse;
        let levels = if o.temperature_k > 0.0 {
            TEMPERATURE_LEVELS
        } else {
            1
        };
        let offset_of = |level: usize| {
            if levels == 1 {
                self.site.temperature_offset_k
            } else {
                self.site.temperature_offset_k
                    + o.temperature_k * (2.0 * level as f64 / (levels - 1) as f64 - 1.0)
            }
        };
        let cd0 = self.rocket.drag.cd_low_mach();
        let mut rng = <rand_pcg::Pcg64 as rand_core::SeedableRng>::seed_from_u64(o.seed);
        let draws: Vec<Draw> = (0..o.samples)
            .map(|_| {
                let cd = cd0 + self.rocket.cd_uncertainty * symmetric(&mut rng);
                let dry = self.rocket.dry_mass_kg
                    + self.rocket.dry_mass_uncertainty_kg * symmetric(&mut rng);
                let impulse_scale = 1.0 + impulse_fraction * symmetric(&mut rng);
                let u = 0.5 * (symmetric(&mut rng) + 1.0);
                // `u` is in [0, 1), so the level is within 0..levels.
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let level = ((u * levels as f64) as usize).min(levels - 1);
                let delay_offset_s = o.delay_time_s * symmetric(&mut rng);
                Draw {
                    cd,
                    dry_mass_kg: dry,
                    impulse_scale,
                    level,
                    delay_offset_s,
                }
            })
            .collect();
        let config = self.rocket.flight_config(self.config);
        // Grouped by temperature so that each level's density table is built once.
        let mut order: Vec<usize> = (0..draws.len()).collect();
        order.sort_by_key(|&i| draws[i].level);
        let flown: Vec<(usize, Result<Flown>)> = order
            .par_iter()
            .map(|&i| {
                let d = draws[i];
                let run = || -> Result<Flown> {
                    let motor = self.motor.with_thrust_scaled(d.impulse_scale)?;
                    let site = LaunchSite {
                        temperature_offset_k: offset_of(d.level),
                        ..*self.site
                    };
                    let model = FlightModel::new(&motor, &site, &config)?;
                    let k = model.k_site(&Drag::Body {
                        diameter_m: self.rocket.diameter_m,
                        cd: d.cd,
                    })?;
                    let apex = model.apex(d.dry_mass_kg + motor.loaded_mass_kg, k)?;
                    Ok((apex.status == FlightStatus::Apex)
                        .then_some((apex.h_s, apex.t_s, apex.t_b)))
                };
                (i, run())
            })
            .collect();
        let mut apogee = Vec::with_capacity(draws.len());
        let mut apex_time = Vec::with_capacity(draws.len());
        let mut ejection = Vec::with_capacity(draws.len());
        let mut by_index: Vec<Flown> = vec![None; draws.len()];
        for (i, r) in flown {
            by_index[i] = r?;
        }
        for (d, r) in draws.iter().zip(&by_index) {
            if let Some((h, t_s, t_b)) = *r {
                apogee.push(h);
                apex_time.push(t_s);
                if let Some(delay) = self.delay_s {
                    ejection.push(t_b + delay + d.delay_offset_s - t_s);
                }
            }
        }
        Ok(MonteCarloSummary {
            samples: draws.len(),
            flown: apogee.len(),
            seed: o.seed,
            impulse_fraction,
            impulse_source,
            temperature_k: o.temperature_k,
            delay_time_s: o.delay_time_s,
            delay_s: self.delay_s,
            apogee_m: Percentiles::of(&mut apogee),
            apex_time_s: Percentiles::of(&mut apex_time),
            ejection_after_apex_s: Percentiles::of(&mut ejection),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_as_numpy_computes_them() {
        // numpy.percentile([1..=10], [5, 50, 95]) = 1.45, 5.5, 9.55.
        let mut v: Vec<f64> = (1..=10).rev().map(f64::from).collect();
        let p = Percentiles::of(&mut v).unwrap();
        assert!((p.p5 - 1.45).abs() < 1e-12);
        assert!((p.p50 - 5.5).abs() < 1e-12);
        assert!((p.p95 - 9.55).abs() < 1e-12);
        assert!(Percentiles::of(&mut []).is_none());
    }

    #[test]
    fn impulse_fraction_from_the_data_files() {
        assert_eq!(
            impulse_fraction(Some(0.02), 100.0, &[150.0]),
            (0.02, ImpulseSource::Given)
        );
        let (f, s) = impulse_fraction(None, 100.0, &[92.0, 104.0]);
        assert!((f - 0.08).abs() < 1e-12 && s == ImpulseSource::DataFiles);
        assert_eq!(
            impulse_fraction(None, 100.0, &[101.0]),
            (DEFAULT_IMPULSE_FRACTION, ImpulseSource::Default)
        );
    }

    #[test]
    fn the_generator_is_uniform_on_the_symmetric_interval() {
        let mut rng = <rand_pcg::Pcg64 as rand_core::SeedableRng>::seed_from_u64(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| symmetric(&mut rng)).collect();
        assert!(xs.iter().all(|x| (-1.0..1.0).contains(x)));
        // Uniform on [-1, 1): mean 0, variance 1/3; standard errors 0.0013 and 0.0007.
        let mean = xs.iter().sum::<f64>() / f64::from(n);
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / f64::from(n);
        assert!(mean.abs() < 0.006, "{mean}");
        assert!((var - 1.0 / 3.0).abs() < 0.004, "{var}");
    }
}
