//! `rocketgram calibrate` in-process on the real catalogue: the apogee match in metric and
//! imperial against the adaptive reference, its closing `--cd` fed back to `rocketgram flight`,
//! a synthetic altimeter log in feet, and the messages a user reads for bad input.
#![allow(clippy::unwrap_used)]

use clap::Parser;
use rocketgram_cli::{Cli, error_line, run};
use rocketgram_core::{FlightConfig, FlightModel, LaunchSite, drag_parameter_kg_m};
use rocketgram_tests::reference::{RefProblem, solve};

use crate::calibrate::barometric_log;
use crate::shared_catalog;

fn command(name: &str, args: &[&str]) -> anyhow::Result<String> {
    let cat = shared_catalog();
    let mut argv = vec!["rocketgram", "--catalog", cat.to_str().unwrap(), name];
    argv.extend_from_slice(args);
    let mut out = Vec::new();
    run(Cli::try_parse_from(argv)?, &mut out)?;
    Ok(String::from_utf8(out).unwrap())
}

/// The H128W rocket of the README: 1.45 kg, 54 mm, and its reference apogee with `Cd` 0.52.
fn h128w_problem() -> (RefProblem, f64) {
    let motor =
        rocketgram_tests::catalog::motor(rocketgram_tests::catalog::shared(), "AeroTech", "H128W")
            .unwrap()
            .0;
    let config = FlightConfig::default();
    let model = FlightModel::new(&motor, &LaunchSite::default(), &config).unwrap();
    let k = drag_parameter_kg_m(model.site_density_kg_m3(), 0.054, 0.52);
    let problem = RefProblem::of(&motor, 1.45, k, 0.0, &config);
    let apogee = solve(&problem).unwrap().h_s;
    (problem, apogee)
}

/// From the reference apogee of a `Cd` 0.52 flight the command prints `Cd 0.520` and closes
/// with the flags for `flight`, which then flies to the same apogee; in feet the same.
#[test]
fn apogee_calibration_closes_with_the_cd_for_flight() {
    let (_, apogee) = h128w_problem();
    let metres = format!("{apogee}m");
    let text = command(
        "calibrate",
        &[
            "--motor",
            "H128W",
            "--mass",
            "1.45kg",
            "--apogee",
            &metres,
            "--diameter",
            "54mm",
        ],
    )
    .unwrap();
    assert!(text.contains("  Cd = 0.520 for a 54.0 mm body"), "{text}");
    let last = text.lines().last().unwrap();
    assert_eq!(
        last,
        "use --cd 0.520 (with --diameter 54mm) in `rocketgram flight` and `guide`, at this site and model"
    );
    let flown = command(
        "flight",
        &[
            "--motor",
            "H128W",
            "--mass",
            "1.45kg",
            "--diameter",
            "54mm",
            "--cd",
            "0.520",
            "--json",
        ],
    )
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&flown).unwrap();
    let h_s = json["apex"]["h_s"].as_f64().unwrap();
    assert!((h_s - apogee).abs() < 1e-5 * apogee, "{h_s} vs {apogee}");

    let feet = format!("{}ft", apogee / 0.3048);
    let text = command(
        "calibrate",
        &[
            "--motor",
            "H128W",
            "--mass",
            "3.1967lb",
            "--apogee",
            &feet,
            "--diameter",
            "2.126in",
            "--units",
            "imperial",
        ],
    )
    .unwrap();
    assert!(
        text.contains(&format!("observed apogee {:.1} ft", apogee / 0.3048)),
        "{text}"
    );
    assert!(text.contains("for a 2.1 in body"), "{text}");
    assert!(text.trim_end().ends_with("use --cd 0.520 (with --diameter 2.13in) in `rocketgram flight` and `guide`, at this site and model"), "{text}");
}

/// `--json` gives the reference's `K` back, in SI whatever `--units` says.
#[test]
fn apogee_json_is_si() {
    let (problem, apogee) = h128w_problem();
    let text = command(
        "calibrate",
        &[
            "--motor",
            "H128W",
            "--mass",
            "1.45kg",
            "--apogee",
            &format!("{apogee}"),
            "--json",
            "--units",
            "imperial",
        ],
    )
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["method"], "apogee");
    let k = json["k_site_kg_m"].as_f64().unwrap();
    assert!(
        (k - problem.k).abs() < 1e-5 * problem.k,
        "{k} vs {}",
        problem.k
    );
    assert_eq!(
        json["apogee"]["observed_apogee_m"].as_f64().unwrap(),
        apogee
    );
    assert!(json["cd"].is_null());
}

/// A synthetic barometric log in feet (as most altimeters write it) through the command: the
/// fitted `Cd` is within 3 sigma of the 0.52 it was written with, and the text names the
/// columns, the window and the closing flags.
#[test]
fn log_calibration_reads_feet_and_fits() {
    let (problem, _) = h128w_problem();
    let (times, heights, _) = barometric_log(&problem, 7, 0.7);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flight.csv");
    let mut text = "Time (s),Altitude (ft),Temperature (F)\n".to_owned();
    for (t, h) in times.iter().zip(&heights) {
        text += &format!("{t:.3},{:.0},71\n", h / 0.3048);
    }
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let args = [
        "--motor",
        "H128W",
        "--mass",
        "1.45kg",
        "--log",
        p,
        "--diameter",
        "54mm",
    ];
    let out = command("calibrate", &[&args[..], &["--json"]].concat()).unwrap();
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let cd = &json["fit"]["cd"];
    let (value, sigma) = (cd["value"].as_f64().unwrap(), cd["sigma"].as_f64().unwrap());
    assert!((value - 0.52).abs() < 3.0 * sigma, "{value} ± {sigma}");
    assert_eq!(json["log"]["altitude_column"]["unit"], "ft");
    let out = command("calibrate", &[&args[..], &["--residuals"]].concat()).unwrap();
    assert!(
        out.contains("time `Time (s)` in s, altitude `Altitude (ft)` in ft"),
        "{out}"
    );
    assert!(
        out.contains("fit of K and the time offset over the coast"),
        "{out}"
    );
    assert!(
        out.contains("     t s      log m    model m   resid m"),
        "{out}"
    );
    assert!(
        out.trim_end()
            .lines()
            .last()
            .unwrap()
            .starts_with("use --cd 0.5"),
        "{out}"
    );
}

/// What a user trips on: an apogee in feet typed as metres, a log with text in it, a log whose
/// altitude has no unit (the message names the flag), time running backwards, both or neither
/// of `--apogee` and `--log`, `--fit-thrust` without a log.
#[test]
fn user_errors_are_clear() {
    let base = ["--motor", "H128W", "--mass", "1.45kg"];
    let e = command("calibrate", &[&base[..], &["--apogee", "2100"]].concat()).unwrap_err();
    let line = error_line(&e);
    assert!(
        line.starts_with("apogee = 2100 m is above the vacuum apogee ")
            && line.contains("check the motor, the liftoff mass and the apogee's unit (ft or m)"),
        "{line}"
    );
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_owned()
    };
    let rows: String = (0..20)
        .map(|i| format!("{},{}\n", f64::from(i) * 0.05, i))
        .collect();
    let texty = write(
        "texty.csv",
        &format!("Time (s),Altitude (m)\n0,0\n0.05,ERR\n{rows}"),
    );
    let e = command("calibrate", &[&base[..], &["--log", &texty]].concat()).unwrap_err();
    assert!(
        error_line(&e)
            .ends_with("texty.csv:3: column `Altitude (m)` (column 2): `ERR` is not a number"),
        "{}",
        error_line(&e)
    );
    let unitless = write("unitless.csv", &format!("time,alt\n{rows}"));
    let e = command("calibrate", &[&base[..], &["--log", &unitless]].concat()).unwrap_err();
    assert!(
        error_line(&e).ends_with(
            "unitless.csv:1: the altitude column `alt` does not say its unit, and feet and \
             metres are both common: give it (ft or m) (--log-altitude-unit ft or m)"
        ),
        "{}",
        error_line(&e)
    );
    let backwards = write("back.csv", &format!("Time (s),Altitude (m)\n{rows}0.5,3\n"));
    let e = command("calibrate", &[&base[..], &["--log", &backwards]].concat()).unwrap_err();
    assert!(
        error_line(&e).ends_with("back.csv:22: time runs backwards: 0.5 s after 0.95 s on line 21"),
        "{}",
        error_line(&e)
    );
    assert!(command("calibrate", &base).is_err());
    assert!(
        command(
            "calibrate",
            &[&base[..], &["--apogee", "600m", "--log", &texty]].concat()
        )
        .is_err()
    );
    assert!(
        command(
            "calibrate",
            &[&base[..], &["--apogee", "600m", "--fit-thrust"]].concat()
        )
        .is_err()
    );
}
