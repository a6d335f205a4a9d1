//! Calibration from a flight (`rocketgram_core::calibrate`, `rocketgram_io::altimeter_log`):
//! the apogee match against the adaptive reference on real catalogue motors, its errors at both
//! ends of the `K` range (flights on both sides of each bound), the log fit on noisy synthetic
//! barometric logs written from the reference, and the log reader.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use rocketgram_core::calibrate::{
    CalibrationError, LogFitOptions, MAX_K_KG_M, calibrate_apogee, calibrate_log,
};
use rocketgram_core::{Error, FlightConfig, FlightModel, LaunchSite, Motor, drag_parameter_kg_m};
use rocketgram_io::altimeter_log::{
    HeightUnit, LogFormat, MAX_LOG_BYTES, TimeUnit, parse_altimeter_log, read_altimeter_log,
};
use rocketgram_tests::catalog;
use rocketgram_tests::reference::{RefProblem, solve, states_at};

fn aerotech(designation: &str) -> Motor {
    catalog::motor(catalog::shared(), "AeroTech", designation)
        .unwrap()
        .0
}

fn reference_apogee(
    motor: &Motor,
    mass: f64,
    k: f64,
    site: &LaunchSite,
    config: &FlightConfig,
) -> f64 {
    solve(&RefProblem::of(motor, mass, k, site.altitude_m, config))
        .unwrap()
        .h_s
}

/// Fly at a known `K` (the adaptive reference, independent of the engine), calibrate from its
/// apogee, compare: the engine is within 1e-7 of the reference in `h_S`, and `h_S` changes by a
/// tenth of `K`'s relative change or more, so `K` comes back within 1e-5 (and `Cd` with it).
#[test]
fn apogee_calibration_recovers_k() {
    let config = FlightConfig::default();
    for (designation, mass, diameter, cd, altitude) in [
        ("H128W", 1.45, 0.054, 0.52, 0.0),
        ("J350W", 4.5, 0.12, 0.75, 1400.0),
        ("F40W", 0.45, 0.041, 0.6, 0.0),
    ] {
        let motor = aerotech(designation);
        let site = LaunchSite {
            altitude_m: altitude,
            temperature_offset_k: 0.0,
        };
        let model = FlightModel::new(&motor, &site, &config).unwrap();
        let k = drag_parameter_kg_m(model.site_density_kg_m3(), diameter, cd);
        let observed = reference_apogee(&motor, mass, k, &site, &config);
        let c = calibrate_apogee(&model, mass, observed, Some(diameter)).unwrap();
        let rel = (c.k_site_kg_m - k).abs() / k;
        assert!(
            rel < 1e-5,
            "{designation}: K {} vs {k} ({rel:e})",
            c.k_site_kg_m
        );
        assert!(
            (c.cd.unwrap() - cd).abs() < 1e-5 * cd,
            "{designation}: Cd {:?}",
            c.cd
        );
        assert!((c.flight.apex.h_s - observed).abs() <= 1e-6 * observed);
        assert!(c.flights < 40, "{designation}: {} flights", c.flights);
    }
}

/// The two ends: an apogee just below the reference's vacuum apogee is reached (with a tiny
/// `K`), just above it is the error naming both; an apogee just above the reference's apogee at
/// the largest `K` is reached, just below it is the error stating the bound. A rocket too heavy
/// to lift off, and apogees that are not numbers, are errors too.
#[test]
fn apogee_calibration_errors_at_both_ends() {
    let config = FlightConfig::default();
    let site = LaunchSite::default();
    let motor = aerotech("H128W");
    let model = FlightModel::new(&motor, &site, &config).unwrap();
    let mass = 1.45;
    let vacuum = reference_apogee(&motor, mass, 0.0, &site, &config);
    let below = calibrate_apogee(&model, mass, vacuum * (1.0 - 1e-4), None).unwrap();
    assert!(
        below.k_site_kg_m > 0.0 && below.k_site_kg_m < 1e-5,
        "{}",
        below.k_site_kg_m
    );
    assert!((below.vacuum_apogee_m - vacuum).abs() < 1e-6 * vacuum);
    let above = calibrate_apogee(&model, mass, vacuum * (1.0 + 1e-5), None).unwrap_err();
    assert!(matches!(
        above,
        Error::Calibration(CalibrationError::AboveVacuumApogee { vacuum_apogee_m, .. })
            if (vacuum_apogee_m - vacuum).abs() < 1e-6 * vacuum
    ));
    assert!(
        above.to_string().contains("above the vacuum apogee"),
        "{above}"
    );

    let lowest = reference_apogee(&motor, mass, MAX_K_KG_M, &site, &config);
    let reached = calibrate_apogee(&model, mass, lowest * (1.0 + 1e-3), None).unwrap();
    assert!(
        reached.k_site_kg_m < MAX_K_KG_M && reached.k_site_kg_m > 0.9 * MAX_K_KG_M,
        "{}",
        reached.k_site_kg_m
    );
    let too_low = calibrate_apogee(&model, mass, lowest * (1.0 - 1e-3), None).unwrap_err();
    match &too_low {
        Error::Calibration(CalibrationError::BelowLargestK {
            k_max_kg_m,
            apogee_at_k_max_m,
            ..
        }) => {
            assert_eq!(*k_max_kg_m, MAX_K_KG_M);
            assert!((apogee_at_k_max_m - lowest).abs() < 1e-5 * lowest);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        too_low.to_string().contains("largest K searched (1 kg/m)"),
        "{too_low}"
    );

    let heavy = 1.01 * model.heaviest_liftoff_mass_kg();
    let grounded = calibrate_apogee(&model, heavy, 100.0, None).unwrap_err();
    assert!(
        grounded.to_string().contains("never exceeds its weight"),
        "{grounded}"
    );
    for bad in [f64::NAN, -5.0, 0.0, f64::INFINITY] {
        let e = calibrate_apogee(&model, mass, bad, None).unwrap_err();
        assert!(matches!(e, Error::OutOfRange { name: "apogee", .. }), "{e}");
    }
}

/// A seeded generator for the synthetic logs (SplitMix64; Box–Muller for normal deviates).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// A barometric altimeter's log of the reference flight of `problem`: the true height at
/// 200 Hz through a first-order lag of 0.03 s, sampled at 20 Hz, plus normal noise of
/// `noise_m`, quantised to 1 ft; its `t = 0` is launch detection (the first 200 Hz height
/// above 3 m), with 1 s of pad before it; the apogee charge fires 0.6 s after the apex and the
/// rocket then sinks at 15 m/s for 4 s. Returns the log's times and heights and the
/// detection's engine time.
pub(crate) fn barometric_log(
    problem: &RefProblem,
    seed: u64,
    noise_m: f64,
) -> (Vec<f64>, Vec<f64>, f64) {
    let apex = solve(problem).unwrap();
    let fine_dt = 0.005;
    let end = apex.t_s + 0.6;
    let steps = (end / fine_dt).floor() as u32;
    let fine: Vec<f64> = (0..=steps).map(|i| f64::from(i) * fine_dt).collect();
    let states = states_at(problem, &fine).unwrap();
    let detect = fine[states.iter().position(|s| s.0 > 3.0).unwrap()];
    let lag = 0.03;
    let mut sensed = 0.0;
    let mut rng = Noise(seed);
    let (mut times, mut heights) = (Vec::new(), Vec::new());
    let quantise = |h: f64| (h / 0.3048).round() * 0.3048;
    for (i, (&t, s)) in fine.iter().zip(&states).enumerate() {
        sensed += (s.0 - sensed) * (fine_dt / lag).min(1.0);
        if i % 10 == 0 && t >= detect - 1.0 {
            times.push(t - detect);
            heights.push(quantise(sensed + noise_m * rng.normal()));
        }
    }
    let (mut t, mut h) = (*times.last().unwrap(), sensed);
    while t < end - detect + 4.0 {
        t += 0.05;
        h -= 15.0 * 0.05;
        times.push(t);
        heights.push(quantise(h + noise_m * rng.normal()));
    }
    (times, heights, detect)
}

/// The fit recovers the `K` a synthetic log was written with (reference flights, barometric
/// noise 0.7 m, 1 ft steps, a lag, 20 Hz, six seeds): within 3 sigma each time, the scatter of
/// the estimates over the seeds consistent with the stated sigma (root mean square of the
/// normalised errors below 2), sigma a small fraction of `K`, the residual RMS the noise's, and
/// the log's time origin found (launch detection's engine time within 3 sigma + the lag).
#[test]
fn log_fit_recovers_k_within_its_uncertainty() {
    let config = FlightConfig::default();
    let site = LaunchSite::default();
    let motor = aerotech("H128W");
    let model = FlightModel::new(&motor, &site, &config).unwrap();
    let (mass, diameter, cd) = (1.45, 0.054, 0.52);
    let k = drag_parameter_kg_m(model.site_density_kg_m3(), diameter, cd);
    let problem = RefProblem::of(&motor, mass, k, 0.0, &config);
    let mut z2 = 0.0;
    let seeds = 6;
    for seed in 0..seeds {
        let (times, heights, detect) = barometric_log(&problem, seed, 0.7);
        let fit = calibrate_log(
            &motor,
            &site,
            &config,
            mass,
            (&times, &heights),
            LogFitOptions::default(),
            Some(diameter),
        )
        .unwrap();
        let e = fit.k_site_kg_m;
        let z = (e.value - k) / e.sigma;
        z2 += z * z;
        assert!(
            z.abs() < 3.0,
            "seed {seed}: K {} ± {} vs {k}",
            e.value,
            e.sigma
        );
        assert!(
            e.sigma < 0.03 * k && e.sigma > 1e-4 * k,
            "seed {seed}: sigma {}",
            e.sigma
        );
        let cd_fit = fit.cd.unwrap();
        assert!(
            (cd_fit.value - cd).abs() < 3.0 * cd_fit.sigma,
            "seed {seed}: {cd_fit:?}"
        );
        assert!(
            fit.rms_m > 0.6 && fit.rms_m < 0.85,
            "seed {seed}: rms {}",
            fit.rms_m
        );
        let o = fit.time_offset_s;
        assert!(
            (o.value - detect).abs() < 3.0 * o.sigma + 0.03,
            "seed {seed}: offset {o:?} vs {detect}"
        );
        assert!(fit.residuals.len() > 100, "{}", fit.residuals.len());
    }
    let rms_z = (z2 / f64::from(u32::try_from(seeds).unwrap())).sqrt();
    assert!(
        rms_z < 2.0,
        "rms of (K - K_true)/sigma over the seeds: {rms_z}"
    );
}

/// With a thrust scale fitted: a log of the motor delivering 6 % more than its data file
/// gives the scale and `K` back within 3 sigma of each; without it the fit is far off and its
/// residuals show it.
#[test]
fn log_fit_recovers_a_thrust_scale() {
    let config = FlightConfig::default();
    let site = LaunchSite::default();
    let motor = aerotech("H128W");
    let strong = motor.with_thrust_scaled(1.06).unwrap();
    let model = FlightModel::new(&motor, &site, &config).unwrap();
    let (mass, k) = (
        1.45,
        drag_parameter_kg_m(model.site_density_kg_m3(), 0.054, 0.52),
    );
    let problem = RefProblem::of(&strong, mass, k, 0.0, &config);
    for seed in [11, 12] {
        let (times, heights, _) = barometric_log(&problem, seed, 0.7);
        let fit = calibrate_log(
            &motor,
            &site,
            &config,
            mass,
            (&times, &heights),
            LogFitOptions { fit_thrust: true },
            None,
        )
        .unwrap();
        let s = fit.thrust_scale.unwrap();
        assert!((s.value - 1.06).abs() < 3.0 * s.sigma, "seed {seed}: {s:?}");
        let e = fit.k_site_kg_m;
        assert!(
            (e.value - k).abs() < 3.0 * e.sigma,
            "seed {seed}: {e:?} vs {k}"
        );
        // Without the scale the nominal motor needs less drag to reach the log's apogee (39 %
        // less here) and cannot follow its coast: the residuals say so.
        let plain = calibrate_log(
            &motor,
            &site,
            &config,
            mass,
            (&times, &heights),
            LogFitOptions::default(),
            None,
        )
        .unwrap();
        assert!(plain.k_site_kg_m.value < 0.8 * k, "{:?}", plain.k_site_kg_m);
        assert!(
            plain.rms_m > 2.0 * fit.rms_m,
            "{} vs {}",
            plain.rms_m,
            fit.rms_m
        );
    }
}

/// A log the fit cannot use: too few coast samples (0.5 Hz), one that never climbs, one above
/// sea level.
#[test]
fn log_fit_refuses_what_it_cannot_fit() {
    let config = FlightConfig::default();
    let site = LaunchSite::default();
    let motor = aerotech("H128W");
    let times: Vec<f64> = (0..20).map(f64::from).collect();
    let flat = vec![0.0; 20];
    let e = calibrate_log(
        &motor,
        &site,
        &config,
        1.45,
        (&times, &flat),
        LogFitOptions::default(),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Calibration(CalibrationError::NoClimb { .. })),
        "{e}"
    );
    // Heights above sea level (a site at 1400 m): refused, saying why.
    let (log_t, log_h, _) =
        barometric_log(&RefProblem::of(&motor, 1.45, 1.5e-3, 0.0, &config), 3, 0.7);
    let above_sea: Vec<f64> = log_h.iter().map(|h| h + 1400.0).collect();
    let e = calibrate_log(
        &motor,
        &site,
        &config,
        1.45,
        (&log_t, &above_sea),
        LogFitOptions::default(),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Calibration(CalibrationError::NotFromThePad { lowest_m, .. }) if lowest_m > 1390.0),
        "{e}"
    );
    assert!(e.to_string().contains("above sea level"), "{e}");
    let model = FlightModel::new(&motor, &site, &config).unwrap();
    let k = drag_parameter_kg_m(model.site_density_kg_m3(), 0.054, 0.52);
    let problem = RefProblem::of(&motor, 1.45, k, 0.0, &config);
    // One sample every 2 s: five in the 9.5 s coast.
    let sparse_times: Vec<f64> = times.iter().map(|t| 2.0 * t).collect();
    let states = states_at(&problem, &sparse_times).unwrap();
    let sparse: Vec<f64> = states.iter().map(|s| s.0).collect();
    let e = calibrate_log(
        &motor,
        &site,
        &config,
        1.45,
        (&sparse_times, &sparse),
        LogFitOptions::default(),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            Error::Calibration(CalibrationError::TooFewCoastSamples { needed: 8, .. })
        ),
        "{e}"
    );
}

fn parse(
    text: &str,
    format: &LogFormat,
) -> rocketgram_io::Result<rocketgram_io::altimeter_log::AltimeterLog> {
    parse_altimeter_log(text, Path::new("flight.csv"), format)
}

fn rows(n: usize, row: impl Fn(usize) -> String) -> String {
    (0..n).map(|i| row(i) + "\n").collect()
}

/// Headers and units: `Time (s),Altitude (ft)`; `time_ms;alt_m`; a summary before a
/// blank-separated header with the units given (Eggtimer's layout: `T` in ms, `Alt` in ft);
/// OpenRocket's commented field names with event comments among the rows; no header at all.
#[test]
fn log_headers_and_units() {
    let ft = format!(
        "Time (s),Altitude (ft),Velocity (ft/s)\n{}",
        rows(12, |i| format!("{}.{},{},{}", i / 10, i % 10, i * 10, 5))
    );
    let log = parse(&ft, &LogFormat::default()).unwrap();
    assert_eq!(log.times_s[11], 1.1);
    assert!((log.heights_m[3] - 30.0 * 0.3048).abs() < 1e-12);
    assert_eq!(log.altitude_column.name, "Altitude (ft)");
    assert_eq!(log.header_line, Some(1));

    let ms = format!(
        "time_ms;alt_m\n{}",
        rows(12, |i| format!("{};{}", i * 50, i))
    );
    let log = parse(&ms, &LogFormat::default()).unwrap();
    assert!((log.times_s[2] - 0.1).abs() < 1e-15);
    assert_eq!(log.heights_m[5], 5.0);

    let egg = format!(
        "Flight Summary:\nApogee: 5477 ft\nT @ Apogee: 12.700\nT Alt Veloc Filt_Alt\n{}",
        rows(12, |i| format!("{} {} 0 {}", i * 50, 160 + i, 150 + i))
    );
    let e = parse(&egg, &LogFormat::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "flight.csv:4: the altitude column `Alt` does not say its unit, and feet and metres are \
         both common: give it (ft or m)"
    );
    let given = LogFormat {
        altitude_unit: Some(HeightUnit::Ft),
        ..LogFormat::default()
    };
    let e = parse(&egg, &given).unwrap_err();
    assert!(
        e.to_string()
            .contains("read as seconds its samples are 50 s apart"),
        "{e}"
    );
    let log = parse(
        &egg,
        &LogFormat {
            time_unit: Some(TimeUnit::Ms),
            ..given
        },
    )
    .unwrap();
    assert_eq!(log.preamble_lines, 3);
    assert!((log.times_s[1] - 0.05).abs() < 1e-15);
    assert!(
        (log.heights_m[1] - 161.0 * 0.3048).abs() < 1e-12,
        "Alt, not Filt_Alt"
    );

    let open_rocket = format!(
        "# Simulation 1\n# Time (s),Altitude (m),Vertical velocity (m/s)\n{}# Event BURNOUT occurred at t=1.5 seconds\n{}",
        rows(6, |i| format!("{i},{},1", i * 2)),
        rows(6, |i| format!("{},{},1", i + 6, 12 + i))
    );
    let log = parse(&open_rocket, &LogFormat::default()).unwrap();
    assert_eq!(log.times_s.len(), 12);
    assert_eq!(log.heights_m[6], 12.0);

    let bare = rows(12, |i| format!("{i}\t{}", 2 * i));
    let log = parse(
        &bare,
        &LogFormat {
            altitude_unit: Some(HeightUnit::M),
            ..LogFormat::default()
        },
    )
    .unwrap();
    assert_eq!((log.header_line, log.heights_m[4]), (None, 8.0));
    // AltOS: `height` (above the pad) is taken over `altitude` (above sea level).
    let altos = format!(
        "version,serial,flight,time,state_name,altitude,height\n{}",
        rows(12, |i| format!("1,2,3,{i},boost,{},{}", 1400 + i, i))
    );
    let log = parse(
        &altos,
        &LogFormat {
            altitude_unit: Some(HeightUnit::M),
            ..LogFormat::default()
        },
    )
    .unwrap();
    assert_eq!(
        (log.altitude_column.name.as_str(), log.heights_m[7]),
        ("height", 7.0)
    );
}

/// Bad rows: text in a number, a missing cell, time running backwards or standing still, too
/// few samples, a given unit that contradicts the header's; each names the file, the line and
/// the column.
#[test]
fn log_bad_rows_are_named() {
    let good = |i: usize| format!("{i},{}", i * 3);
    let with = |bad_line: usize, row: &str| {
        let mut text = "Time (s),Altitude (m)\n".to_owned();
        for i in 0..12 {
            text += &if i + 2 == bad_line {
                row.to_owned()
            } else {
                good(i)
            };
            text += "\n";
        }
        parse(&text, &LogFormat::default()).unwrap_err().to_string()
    };
    assert_eq!(
        with(5, "3,twelve"),
        "flight.csv:5: column `Altitude (m)` (column 2): `twelve` is not a number"
    );
    assert_eq!(
        with(6, "4"),
        "flight.csv:6: column `Altitude (m)` (column 2) is missing: the line has 1 cells"
    );
    assert_eq!(
        with(7, "1.5,9"),
        "flight.csv:7: time runs backwards: 1.5 s after 4 s on line 6"
    );
    assert_eq!(
        with(7, "4,9"),
        "flight.csv:7: time does not advance: 4 s again (line 6)"
    );
    let short = format!("Time (s),Altitude (m)\n{}", rows(4, good));
    assert_eq!(
        parse(&short, &LogFormat::default())
            .unwrap_err()
            .to_string(),
        "flight.csv: only 4 samples: an altimeter log needs at least 10"
    );
    let e = parse("Time,Altitude (furlong)\n1,2\n", &LogFormat::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("has the unit `furlong`, which is not ft or m"),
        "{e}"
    );
    let contradicted = LogFormat {
        altitude_unit: Some(HeightUnit::M),
        ..LogFormat::default()
    };
    let ft = format!("Time (s),Altitude (ft)\n{}", rows(12, good));
    assert_eq!(
        parse(&ft, &contradicted).unwrap_err().to_string(),
        "flight.csv:1: the header gives column `Altitude (ft)` the unit `ft`, but `m` was given: \
         give no unit (the header's is used) or fix the header"
    );
    let e = parse("just words\nmore words\n", &LogFormat::default()).unwrap_err();
    assert!(e.to_string().contains("no data rows"), "{e}");
}

/// A log larger than [`MAX_LOG_BYTES`] is refused before it is parsed (a sparse file: nothing
/// is written to disk).
#[test]
fn log_size_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.csv");
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(MAX_LOG_BYTES + 1).unwrap();
    let e = read_altimeter_log(&path, &LogFormat::default()).unwrap_err();
    assert!(
        e.to_string()
            .ends_with("too large for an altimeter log; not read"),
        "{e}"
    );
    let times: Vec<f64> = (0..=rocketgram_core::calibrate::MAX_LOG_SAMPLES)
        .map(|i| i as f64)
        .collect();
    let e = rocketgram_core::calibrate::validate_log(&times, &times).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the log has 1000001 samples: allowed 10 to 1000000"
    );
}
