//! `rocketgram flight` in-process: units at the edge, the catalogue lookup, JSON and text output,
//! and error messages a user would read.
#![allow(clippy::unwrap_used)]

use clap::Parser;
use rocketgram_cli::{Cli, run};
use rocketgram_core::{Drag, FlightConfig, FlightModel, LaunchSite, Rocket};
use rocketgram_io::catalog::Catalog;

use crate::shared_catalog;

fn flight(args: &[&str]) -> anyhow::Result<String> {
    let cat = shared_catalog();
    let mut argv = vec!["rocketgram", "--catalog", cat.to_str().unwrap(), "flight"];
    argv.extend_from_slice(args);
    let mut out = Vec::new();
    run(Cli::try_parse_from(argv)?, &mut out)?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn json_matches_the_engine_with_units_converted() {
    let text = flight(&[
        "--motor",
        "J350W",
        "--mass",
        "9.92lb",
        "--diameter",
        "4.75in",
        "--cd",
        "0.75",
        "--site-altitude",
        "4600ft",
        "--json",
    ])
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();

    // The same flight straight from the engine, with the units converted here by hand.
    let motor = Catalog::open(&shared_catalog())
        .unwrap()
        .find("J350W")
        .unwrap()
        .to_motor();
    let site = LaunchSite {
        altitude_m: 4600.0 * 0.3048,
        temperature_offset_k: 0.0,
    };
    let model = FlightModel::new(&motor, &site, &FlightConfig::default()).unwrap();
    let rocket = Rocket {
        liftoff_mass_kg: 9.92 * 0.453_592_37,
        drag: Drag::Body {
            diameter_m: 4.75 * 0.0254,
            cd: 0.75,
        },
    };
    let expected = model.simulate(&rocket, false).unwrap();
    let area = std::f64::consts::PI * (4.75f64 * 0.0254).powi(2) / 4.0;
    let k = model.site_density_kg_m3() * area * 0.75;
    assert!((json["k_site_kg_m"].as_f64().unwrap() - k).abs() <= 1e-14 * k);
    // serde_json's default float parser may be one ulp off: compare to 1e-14.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs();
    assert!(close(
        json["apex"]["h_s"].as_f64().unwrap(),
        expected.apex.h_s
    ));
    assert!(close(
        json["apex"]["t_s"].as_f64().unwrap(),
        expected.apex.t_s
    ));
    assert!(close(
        json["ideal_delay_s"].as_f64().unwrap(),
        expected.ideal_delay_s
    ));
    assert_eq!(json["motor"]["designation"], "J350W");
    assert_eq!(json["model"], "atmosphere");
    // A 1402 m site is thinner than sea level (US76: 1.0684 kg/m^3 at 1400 m).
    assert!((json["site_density_kg_m3"].as_f64().unwrap() - 1.068).abs() < 2e-3);
}

#[test]
fn text_block_names_the_numbers_and_the_delay() {
    let text = flight(&["--motor", "J350W", "--mass", "4.5kg", "--k", "0.0104"]).unwrap();
    for needle in [
        "J350W (AeroTech)",
        "burnout",
        "apex",
        "h_S =",
        "ideal delay",
        "nearest sold delay",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
}

#[test]
fn heavy_rocket_is_a_status_and_a_warning_not_an_error() {
    // 40 kg on a J350W: thrust-to-weight about 1.
    let text = flight(&["--motor", "J350W", "--mass", "40kg", "--k", "0.01"]).unwrap();
    assert!(text.contains("below 5"), "{text}");
    let text = flight(&["--motor", "J350W", "--mass", "100kg", "--k", "0.01"]).unwrap();
    assert!(text.contains("DOES NOT LIFT OFF"), "{text}");
}

#[test]
fn user_errors_are_clear() {
    // The command line's hint names its flag (io's message names none).
    let e = rocketgram_cli::error_line(
        &flight(&["--motor", "J350", "--mass", "4.5kg", "--k", "0.01"]).unwrap_err(),
    );
    assert!(
        e.contains("ambiguous") && e.contains("J350W-OLD") && e.ends_with("(--manufacturer NAME)"),
        "{e}"
    );
    let e = flight(&["--motor", "J350W", "--mass", "300g", "--k", "0.01"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("liftoff mass") && e.contains("0.665"), "{e}");
    let e = flight(&["--motor", "J350W", "--mass", "4.5 stone", "--k", "0.01"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("--mass") && e.contains("kg"), "{e}");
    let e = flight(&["--motor", "J350W", "--mass", "4.5kg", "--k", "-1"])
        .unwrap_err()
        .to_string();
    assert!(e.contains('K') && e.contains("-1"), "{e}");
    assert!(flight(&["--motor", "J350W", "--mass", "4.5kg", "--diameter", "120mm"]).is_err());
}

#[test]
fn motor_file_instead_of_catalogue() {
    let file = shared_catalog().join("AeroTech/J350_5f4294d20002e900000002a9.eng");
    let text = flight(&[
        "--motor-file",
        file.to_str().unwrap(),
        "--mass",
        "4.5kg",
        "--k",
        "0.01",
        "--json",
    ])
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    // The RASP header of that file: `J350W-L 38 337 P 0.361 0.651 AT`.
    assert_eq!(json["motor"]["designation"], "J350W-L");
    assert_eq!(json["motor"]["propellant_mass_kg"].as_f64().unwrap(), 0.361);
    assert_eq!(json["motor"]["plugged"], true);
    assert!(json["apex"]["h_s"].as_f64().unwrap() > 0.0);
}

/// `--model` and `--gravity` take the core's names (`Named::ALL`, with their descriptions as
/// help); the kebab-case spelling of earlier versions still reads.
#[test]
fn named_options_use_the_core_name_tables() {
    use clap::CommandFactory;
    use rocketgram_core::{GravityModel, Model, Named};
    let json = |gravity: &str| -> serde_json::Value {
        let text = flight(&[
            "--motor",
            "J350W",
            "--mass",
            "4.5kg",
            "--k",
            "0.01",
            "--model",
            "curve",
            "--gravity",
            gravity,
            "--json",
        ])
        .unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let (snake, kebab) = (json("inverse_square"), json("inverse-square"));
    assert_eq!(snake, kebab);
    assert_ne!(snake["apex"]["h_s"], json("constant")["apex"]["h_s"]);
    assert_eq!(snake["model"], "curve");
    let err = Cli::try_parse_from([
        "rocketgram",
        "flight",
        "--motor",
        "J350W",
        "--mass",
        "4",
        "--k",
        "0.01",
        "--model",
        "rk45",
    ])
    .unwrap_err();
    assert_eq!(err.kind(), clap::error::ErrorKind::InvalidValue);
    let text = err.to_string();
    assert!(
        text.contains("'rk45'") && text.contains("fm, curve, atmosphere"),
        "{text}"
    );
    // The help lists each name with its description.
    let mut cmd = Cli::command();
    let help = cmd
        .find_subcommand_mut("flight")
        .unwrap()
        .render_long_help()
        .to_string();
    for (_, name, about) in Model::ALL {
        assert!(
            help.contains(name) && help.contains(about),
            "{name}: {help}"
        );
    }
    for (_, name, about) in GravityModel::ALL {
        assert!(
            help.contains(name) && help.contains(about),
            "{name}: {help}"
        );
    }
}
