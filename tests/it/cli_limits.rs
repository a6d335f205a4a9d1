//! Issue 14 (part B) in the command line, in-process: size limits (threads, Monte Carlo
//! samples, thrust-curve points), negative numbers where the range allows them, the motor
//! file's warnings in `flight --json`, refused extra lines, and short numbers in messages. The
//! signals are tested on the binary itself (`crates/rocketgram-cli/tests/signals.rs`).
#![allow(clippy::unwrap_used)]

use clap::Parser;
use rocketgram_cli::{Cli, error_line, run};
use rocketgram_core::{Drag, FlightConfig, FlightModel, LaunchSite, Rocket};

use crate::{fixture, shared_catalog};

/// Runs `rocketgram --catalog <shared> ARGS`: its stdout, or the error line (parse errors as
/// clap renders them).
fn cli(args: &[&str]) -> Result<String, String> {
    let cat = shared_catalog();
    let mut argv = vec!["rocketgram", "--catalog", cat.to_str().unwrap()];
    argv.extend_from_slice(args);
    let parsed = Cli::try_parse_from(argv).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    run(parsed, &mut out).map_err(|e| error_line(&e))?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn negative_site_altitude_and_temperature_offset_are_numbers() {
    // Dead Sea shore, a cold day: `--opt -X` as well as `--opt=-X`.
    let text = cli(&[
        "flight",
        "--motor",
        "J350W",
        "--mass",
        "4.5kg",
        "--k",
        "0.01",
        "--site-altitude",
        "-400m",
        "--temperature-offset",
        "-10",
        "--json",
    ])
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["site_altitude_m"].as_f64(), Some(-400.0));
    // The same flight from the engine.
    let motor = rocketgram_io::catalog::Catalog::open(&shared_catalog())
        .unwrap()
        .find("J350W")
        .unwrap()
        .to_motor();
    let site = LaunchSite {
        altitude_m: -400.0,
        temperature_offset_k: -10.0,
    };
    let model = FlightModel::new(&motor, &site, &FlightConfig::default()).unwrap();
    let expected = model
        .simulate(
            &Rocket {
                liftoff_mass_kg: 4.5,
                drag: Drag::K(0.01),
            },
            false,
        )
        .unwrap();
    assert_eq!(json["apex"]["h_s"].as_f64(), Some(expected.apex.h_s));

    // The guide's site options too (parsing is what failed: "unexpected argument '-4'").
    for args in [
        &["--site-altitude", "-400m"][..],
        &["--temperature", "-10C"],
        &["--temperature-offset", "-10"],
    ] {
        let mut argv = vec![
            "rocketgram",
            "guide",
            "--dry-mass",
            "1kg",
            "--diameter",
            "54mm",
            "--mount-diameter",
            "29mm",
            "--cd",
            "0.5",
        ];
        argv.extend_from_slice(args);
        assert!(Cli::try_parse_from(&argv).is_ok(), "{args:?}");
    }
    // nomograms shares flight's site flags.
    assert!(
        Cli::try_parse_from([
            "rocketgram",
            "nomograms",
            "--site-altitude",
            "-86m",
            "--temperature-offset",
            "-5"
        ])
        .is_ok()
    );
}

#[test]
fn threads_are_limited_with_a_clear_error() {
    for n in ["0", "257", "8192", "65535"] {
        let e = Cli::try_parse_from(["rocketgram", "nomograms", "--threads", n]).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("allowed 1 to 256"), "{text}");
        assert_eq!(e.exit_code(), 2);
    }
    assert!(Cli::try_parse_from(["rocketgram", "nomograms", "--threads", "256"]).is_ok());
}

#[test]
fn invalid_apogee_lines_are_refused_not_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.mcap");
    for line in [
        "--apogee-line=0",
        "--apogee-line=-100m",
        "--apogee-line=nan",
    ] {
        let e = cli(&[
            "nomograms",
            "--motor",
            "J350W",
            "-o",
            out.to_str().unwrap(),
            line,
        ])
        .unwrap_err();
        assert!(
            e.contains("extra apogee line") || e.contains("apogee-line"),
            "{line}: {e}"
        );
        assert!(!out.exists());
    }
}

#[test]
fn messages_print_short_numbers() {
    // 1e300 kg does not lift off; it is printed as 1e300, not 301 digits.
    let text = cli(&[
        "flight", "--motor", "J350W", "--mass", "1e300", "--k", "0.01",
    ])
    .unwrap();
    assert!(text.contains("liftoff mass 1e300 kg"), "{text}");
    assert!(text.lines().all(|l| l.len() < 200), "{text}");
    // An error with a huge value: the core's rule.
    let e = cli(&[
        "flight",
        "--motor",
        "J350W",
        "--mass",
        "4.5kg",
        "--k",
        "0.01",
        "--site-altitude",
        "-1e300",
    ])
    .unwrap_err();
    assert!(e.contains("= -1e300 is out of range"), "{e}");
    assert!(e.len() < 200, "{e}");
    // g0 = 1e-300 is refused by name, not "increase the number of steps".
    let e = cli(&[
        "flight", "--motor", "J350W", "--mass", "4.5kg", "--k", "0.01", "--g", "1e-300",
    ])
    .unwrap_err();
    assert!(
        e.contains("g0 = 1e-300 is out of range: 0.1 to 100 m/s^2"),
        "{e}"
    );
}

#[test]
fn monte_carlo_samples_are_capped() {
    let base = [
        "guide",
        "--dry-mass",
        "1kg",
        "--diameter",
        "54mm",
        "--mount-diameter",
        "29mm",
        "--cd",
        "0.5",
        "--manufacturer",
        "AeroTech",
        "--class",
        "G",
    ];
    let e = cli(&[&base[..], &["--monte-carlo", "100001"]].concat()).unwrap_err();
    assert!(
        e.contains("Monte Carlo samples = 100001 is out of range: 1 to 100000"),
        "{e}"
    );
}

#[test]
fn motor_file_warnings_are_reported_in_json() {
    // Points out of time order: the parser sorts them and says so.
    let path = fixture("eng_reordered.eng");
    let text = cli(&[
        "flight",
        "--motor-file",
        path.to_str().unwrap(),
        "--mass",
        "0.1kg",
        "--k",
        "0.0001",
        "--json",
    ])
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let warnings = json["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w["kind"].as_str() == Some("PointsReordered")),
        "{warnings:?}"
    );
    // A catalogue motor: none.
    let text = cli(&[
        "flight", "--motor", "J350W", "--mass", "4.5kg", "--k", "0.01", "--json",
    ])
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["warnings"].as_array().map(Vec::len), Some(0));
}

#[test]
fn a_valid_but_huge_motor_file_is_refused_by_point_count() {
    // A flat 10 N burn of 10,001 points (plus the final zero): a valid RASP file.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.eng");
    let mut text = String::from("H10 29 100 0 0.05 0.1 Test\n");
    for i in 1..=10_001 {
        text.push_str(&format!("{:.4} 10\n", f64::from(i) * 1e-3));
    }
    text.push_str("10.0030 0\n");
    std::fs::write(&path, text).unwrap();
    let e = cli(&[
        "flight",
        "--motor-file",
        path.to_str().unwrap(),
        "--mass",
        "1kg",
        "--k",
        "0.001",
    ])
    .unwrap_err();
    assert!(e.contains("at most 10000 are allowed"), "{e}");
}
