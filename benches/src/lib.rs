//! Shared set-up of the criterion benches: the real catalogue, the benchmark motors, a typical
//! rocket per motor, the quick (CI-sized) mode.
//!
//! Benches never fall back to made-up data: a number measured on a synthetic curve would not
//! say how fast the real catalogue runs. When the catalogue is missing they stop with a message
//! naming where they looked ([`or_exit`]).

use std::path::PathBuf;
use std::time::Duration;

use criterion::Criterion;
use rocketgram_core::nomogram::default_ranges;
use rocketgram_core::{FlightConfig, FlightModel, LaunchSite, Model, Motor};
use rocketgram_io::catalog::Catalog;

/// Environment variable that selects the quick (CI-sized) run of every group.
pub const QUICK_ENV: &str = "ROCKETGRAM_BENCH_QUICK";

/// Manufacturer of every benchmark motor, and the folder of the `catalogue` group.
pub const MANUFACTURER: &str = "AeroTech";

/// The medium motor of the `apex` group and the motor of `surface` and `nomogram`.
pub const MEDIUM: &str = "J350W";

/// A short burner: AeroTech G339N, 0.35 s burn in the metadata (the shortest AeroTech G).
pub const SHORT: &str = "G339N";

/// A long burner: AeroTech K185W, 6.87 s burn in the metadata (a K with a burn of at least 4 s).
pub const LONG: &str = "K185W";

/// Burn-time limits the apex motors must meet (checked against the catalogue, so a catalogue
/// update that changes them is noticed): short below 1 s, long at least 4 s.
const SHORT_MAX_BURN_S: f64 = 1.0;
const LONG_MIN_BURN_S: f64 = 4.0;

/// Whether `ROCKETGRAM_BENCH_QUICK` asks for the quick run (set and not `0` or empty).
#[must_use]
pub fn quick() -> bool {
    std::env::var_os(QUICK_ENV).is_some_and(|v| !v.is_empty() && v != "0")
}

/// Criterion configured for the mode: the defaults, or in quick mode 0.1 s warm-up, 0.3 s
/// measurement and 10 samples, compared with and saved as the baseline `quick` (so that quick
/// and full runs are not compared with each other); command-line options
/// (`cargo bench -- ...`) override both.
#[must_use]
pub fn criterion() -> Criterion {
    let c = Criterion::default();
    let c = if quick() {
        c.warm_up_time(Duration::from_millis(100))
            .measurement_time(Duration::from_millis(300))
            .sample_size(10)
            .save_baseline("quick".to_owned())
    } else {
        c
    };
    c.configure_from_args()
}

/// The catalogue folder: `$ROCKETGRAM_CATALOG`, else `../shared/catalog/thrustcurve.org` beside
/// the repository (as the tests find it).
///
/// # Errors
/// When the folder has no `AeroTech` folder, naming the path and how to set it.
pub fn catalog_dir() -> Result<PathBuf, String> {
    let dir = std::env::var_os("ROCKETGRAM_CATALOG").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/catalog/thrustcurve.org"),
        PathBuf::from,
    );
    if dir.join(MANUFACTURER).is_dir() {
        Ok(dir)
    } else {
        Err(format!(
            "the real ThrustCurve.org catalogue is not at {} (no {MANUFACTURER} folder); set \
             ROCKETGRAM_CATALOG to it",
            dir.display()
        ))
    }
}

/// Opens the whole catalogue at [`catalog_dir`].
///
/// # Errors
/// A missing folder, or the catalogue's own error.
pub fn open_catalog() -> Result<Catalog, String> {
    let dir = catalog_dir()?;
    Catalog::open(&dir).map_err(|e| format!("cannot open the catalogue at {}: {e}", dir.display()))
}

/// One AeroTech motor of `cat` by designation, with its catalogue burn time in s (metadata
/// `burnTimeS`, else the selected curve's).
///
/// # Errors
/// When the catalogue has no such motor.
pub fn motor(cat: &Catalog, designation: &str) -> Result<(Motor, f64), String> {
    let m = cat
        .find_in(designation, Some(MANUFACTURER))
        .map_err(|e| format!("benchmark motor {MANUFACTURER} {designation}: {e}"))?;
    let motor = m.to_motor();
    let burn_s = m
        .metadata
        .as_ref()
        .map_or_else(|| motor.curve.burn_time_s(), |meta| meta.burn_time_s);
    Ok((motor, burn_s))
}

/// The three motors of the `apex` group, short, medium, long, each with its burn time; the
/// short one must burn under 1 s and the long one at least 4 s.
///
/// # Errors
/// A missing motor, or a burn time outside those limits.
pub fn apex_motors(cat: &Catalog) -> Result<[(Motor, f64); 3], String> {
    let short = motor(cat, SHORT)?;
    let medium = motor(cat, MEDIUM)?;
    let long = motor(cat, LONG)?;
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

/// The prepared flight model of `motor` at a sea-level standard site.
///
/// # Errors
/// The engine's error for this motor and model.
pub fn flight_model(motor: &Motor, model: Model) -> Result<FlightModel, String> {
    FlightModel::new(motor, &LaunchSite::default(), &FlightConfig::new(model))
        .map_err(|e| format!("{} under {model:?}: {e}", motor.designation))
}

/// The value, or print the message as `<bench>: <message>` and exit with status 2.
pub fn or_exit<T>(bench: &str, result: Result<T, String>) -> T {
    match result {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{bench}: {e}");
            std::process::exit(2);
        }
    }
}

/// Peak resident set size of this process (`VmHWM` of `/proc/self/status`), bytes; `None`
/// where that file is missing (not Linux).
#[must_use]
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// Parallel efficiency `t1 / (n tn)` from the time on one thread and on `n` threads.
#[must_use]
pub fn parallel_efficiency(t1_s: f64, tn_s: f64, n: usize) -> f64 {
    t1_s / (n as f64 * tn_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn efficiency_is_one_for_perfect_speed_up_and_half_for_none() {
        // Perfect: n threads take 1/n of the time. None: the same time on 2 threads.
        assert!((parallel_efficiency(8.0, 4.0, 2) - 1.0).abs() < 1e-15);
        assert!((parallel_efficiency(8.0, 8.0, 2) - 0.5).abs() < 1e-15);
    }
}
