//! The motor guide on the real catalogue (issue 16), in three groups:
//!
//! - `guide/load`: `Catalog::open` of the whole shared catalogue (1,948 files, 1,075 motors);
//! - `guide/fly`: one rocket on **every** motor of the catalogue, every data file flown
//!   (`rocketgram_core::guide::guide` over `guide_motor` of each motor, fit ignored), with and
//!   without a stated uncertainty (Cd ± 10 %, dry mass ± 5 %: the range of every motor), on
//!   all cores. The target, under 0.5 s on 2 cores, is for this flight work; the load
//!   is measured apart (it is paid once per process, and a guide of one mount flies far fewer
//!   motors);
//! - `monte_carlo`: 10,000 samples of one rocket on J350W (Cd, dry mass, total impulse,
//!   temperature ± 5 K and delay time varying), all cores.
//!
//! The rocket: 2 kg dry, 98 mm body, Cd 0.5 (a rocket that lifts off on most motors of D to O;
//! the light ones are `no_liftoff` entries, which cost almost nothing).
//!
//! Run: `cargo bench -p rocketgram-benches --bench guide`. Quick mode
//! (`ROCKETGRAM_BENCH_QUICK=1`): the AeroTech motors only and 1,000 Monte Carlo samples.

use std::hint::black_box;
use std::time::Instant;

use rocketgram_benches as rb;
use rocketgram_core::guide::monte_carlo::{ImpulseSource, MonteCarloRun};
use rocketgram_core::guide::{GuideMotor, GuideOptions, MonteCarloOptions, guide};
use rocketgram_core::{FlightConfig, LaunchConditions, LaunchSite, RocketDescription};
use rocketgram_io::catalog::Catalog;
use rocketgram_io::guide::guide_motor;
use rocketgram_tests::{cases, catalog};

/// The benchmark rocket, with or without its stated uncertainty.
fn rocket(uncertain: bool) -> RocketDescription {
    let mut r = RocketDescription::new(2.0, 0.098, 0.5, 0.054);
    if uncertain {
        r.cd_uncertainty = 0.05;
        r.dry_mass_uncertainty_kg = 0.1;
    }
    r
}

fn motors(cat: &Catalog) -> Vec<GuideMotor> {
    cat.motors()
        .iter()
        .filter(|m| !rb::quick() || m.has_manufacturer(cases::MANUFACTURER))
        .map(guide_motor)
        .collect()
}

fn main() {
    let dir = rb::or_exit("guide", catalog::dir());
    let mut c = rb::criterion();
    {
        let mut group = c.benchmark_group("guide");
        group.sample_size(10);
        group.bench_function("load", |b| {
            b.iter(|| Catalog::open(black_box(&dir)).map(|c| c.motors().len()));
        });
        let cat = rb::or_exit("guide", catalog::open());
        let start = Instant::now();
        let set = motors(&cat);
        let prepare = start.elapsed();
        let curves: usize = set.iter().map(|m| m.curves.len()).sum();
        let config = FlightConfig::default();
        let launch = LaunchConditions::default();
        for uncertain in [false, true] {
            let r = rocket(uncertain);
            let report = rb::or_exit(
                "guide",
                guide(&set, &r, &launch, &config, &GuideOptions::default())
                    .map_err(|e| e.to_string()),
            );
            let flights: usize = report
                .entries
                .iter()
                .map(|e| e.curves + e.range.map_or(0, |r| r.flights))
                .sum();
            eprintln!(
                "guide: {} motors, {curves} data files (guide_motor of all: {:.1} ms), \
                 uncertainty {uncertain}: {flights} flights, {} ok, {} not lifting off",
                set.len(),
                prepare.as_secs_f64() * 1e3,
                report.ok_count(),
                report
                    .entries
                    .iter()
                    .filter(|e| e.concerns.iter().any(|c| c.name() == "no_liftoff"))
                    .count()
            );
            let id = if uncertain { "fly_range" } else { "fly" };
            group.bench_function(id, |b| {
                b.iter(|| {
                    guide(
                        black_box(&set),
                        &r,
                        &launch,
                        &config,
                        &GuideOptions::default(),
                    )
                });
            });
        }
        group.finish();
    }
    {
        let cat = rb::or_exit("monte_carlo", catalog::open());
        let (motor, _) = rb::or_exit(
            "monte_carlo",
            catalog::motor(&cat, cases::MANUFACTURER, cases::MEDIUM),
        );
        let mut r = rocket(true);
        r.mount_diameter_m = 0.038;
        let samples = if rb::quick() { 1_000 } else { 10_000 };
        let options = MonteCarloOptions {
            samples,
            seed: 1,
            impulse_fraction: None,
            temperature_k: 5.0,
            delay_time_s: 1.0,
        };
        let site = LaunchSite::default();
        let config = FlightConfig::default();
        let run = MonteCarloRun {
            motor: &motor,
            rocket: &r,
            site: &site,
            config: &config,
            delay_s: Some(10.0),
            impulse: (0.05, ImpulseSource::Default),
            options: &options,
        };
        let summary = rb::or_exit("monte_carlo", run.run().map_err(|e| e.to_string()));
        eprintln!(
            "monte_carlo: {samples} samples of J350W, {} flown; apogee 5/50/95 % {:?}",
            summary.flown, summary.apogee_m
        );
        let mut group = c.benchmark_group("monte_carlo");
        group.sample_size(10);
        group.bench_function(format!("{samples}"), |b| b.iter(|| run.run()));
        group.finish();
    }
    c.final_summary();
}
