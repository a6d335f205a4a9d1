//! Safety limits under a ceiling (issue 17) against single engine flights on both sides of
//! every edge: the lightest safe mass per `K`, the ceiling's Bézier line, a rocket's `Cd`
//! margin, a delay's band; the guide's "may exceed the ceiling" from the upper bound of the
//! uncertainty range; `rocketgram limits` on the real catalogue, its JSON against the core, its
//! units and its errors.
#![allow(clippy::unwrap_used)]

use clap::Parser;
use rocketgram_cli::{Cli, error_line, run};
use rocketgram_core::ceiling::{CeilingLimits, CeilingOptions, ceiling_limits};
use rocketgram_core::guide::{self, Concern, GuideOptions};
use rocketgram_core::{
    Drag, FlightConfig, FlightModel, FlightStatus, LaunchConditions, LaunchSite, Motor, Rocket,
    RocketDescription,
};
use rocketgram_io::guide::{GuideFilter, guide_motors};
use rocketgram_io::units;

use crate::shared_catalog;

fn motor(designation: &str) -> Motor {
    rocketgram_tests::catalog::shared()
        .find_in(designation, Some("AeroTech"))
        .unwrap()
        .to_motor()
}

fn prepared(m: &Motor, altitude_m: f64) -> FlightModel {
    let site = LaunchSite {
        altitude_m,
        temperature_offset_k: 0.0,
    };
    FlightModel::new(m, &site, &FlightConfig::default()).unwrap()
}

/// The apogee of one flight, 0 where it reaches no apex.
fn apogee(model: &FlightModel, m: f64, k: f64) -> f64 {
    let a = model.apex(m, k).unwrap();
    if a.status == FlightStatus::Apex {
        a.h_s
    } else {
        0.0
    }
}

/// The coast time `t_S - t_B` of one flight.
fn coast(model: &FlightModel, m: f64, k: f64) -> f64 {
    let a = model.apex(m, k).unwrap();
    assert_eq!(a.status, FlightStatus::Apex);
    a.t_s - a.t_b
}

/// Relative step to either side of an edge: far above the edges' 1e-9 and the engine's 1e-7.
const SIDE: f64 = 1e-3;

#[test]
fn lightest_safe_mass_is_the_crossing_of_single_flights() {
    // Three motors, ceilings that cut their charts, at sea level and at 1400 m.
    let mut edges = 0;
    for (designation, ceiling_m, altitude_m) in [
        ("J350W", 1500.0, 0.0),
        ("H128W", 500.0, 1400.0),
        ("K185W", 2000.0, 0.0),
    ] {
        let m = motor(designation);
        let model = prepared(&m, altitude_m);
        let l = ceiling_limits(&m, &model, &CeilingOptions::new(ceiling_m), None).unwrap();
        assert_eq!(l.table.len(), rocketgram_core::ceiling::DEFAULT_TABLE_ROWS);
        let (lo, hi) = (l.mass.min, l.mass.max);
        let mut kinds = [0usize; 3];
        for row in &l.table {
            let k = row.k_kg_m;
            let h = |mass: f64| apogee(&model, mass, k);
            match row.lightest_kg {
                _ if row.every_mass_under => {
                    kinds[0] += 1;
                    // No chart mass reaches the ceiling: a fine sweep of single flights agrees.
                    for i in 0..=200 {
                        let mass = lo + (hi - lo) * f64::from(i) / 200.0;
                        assert!(h(mass) <= ceiling_m, "{designation} K {k}: {mass} kg over");
                    }
                }
                Some(edge) => {
                    kinds[1] += 1;
                    // On the line, a little lighter is over, a little heavier under, and so is
                    // the chart's heaviest rocket.
                    assert!(
                        (h(edge) / ceiling_m - 1.0).abs() < 1e-8,
                        "{designation} K {k}"
                    );
                    assert!(h(edge * (1.0 - SIDE)) > ceiling_m, "{designation} K {k}");
                    assert!(h(edge * (1.0 + SIDE)) < ceiling_m, "{designation} K {k}");
                    assert!(h(hi) < ceiling_m);
                    edges += 1;
                }
                None => {
                    kinds[2] += 1;
                    assert!(
                        h(hi) > ceiling_m,
                        "{designation} K {k}: the heaviest is under"
                    );
                }
            }
            // Every window edge inside the chart is a crossing: under inside, over outside.
            for w in &row.under_kg {
                for (edge, inward) in [(w.from_kg, 1.0), (w.to_kg, -1.0)] {
                    if edge == lo || edge == hi {
                        continue;
                    }
                    assert!((h(edge) / ceiling_m - 1.0).abs() < 1e-8);
                    assert!(h(edge * (1.0 + inward * SIDE)) < ceiling_m);
                    assert!(h(edge * (1.0 - inward * SIDE)) > ceiling_m);
                    edges += 1;
                }
            }
        }
        // Each chart has rows of at least two kinds (the ceiling cuts it).
        assert!(
            kinds.iter().filter(|&&n| n > 0).count() >= 2,
            "{designation}: {kinds:?}"
        );
    }
    assert!(edges >= 12, "{edges} edges checked");
}

/// The point at `t` of a Bézier segment in chart coordinates (mass linear, `K` on `l.k`).
fn bezier_at(l: &CeilingLimits, seg: &[[f64; 2]; 4], t: f64) -> [f64; 2] {
    let mut q: Vec<[f64; 2]> = seg
        .iter()
        .map(|p| [l.mass.to_plot(p[0]), l.k.to_plot(p[1])])
        .collect();
    while q.len() > 1 {
        q = q
            .windows(2)
            .map(|w| {
                [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ]
            })
            .collect();
    }
    [l.mass.from_plot(q[0][0]), l.k.from_plot(q[0][1])]
}

#[test]
fn the_ceiling_line_separates_over_from_under() {
    let m = motor("J350W");
    let model = prepared(&m, 0.0);
    let ceiling_m = 1500.0;
    let l = ceiling_limits(&m, &model, &CeilingOptions::new(ceiling_m), None).unwrap();
    assert!(!l.line.pieces.is_empty());
    let mut sides = 0;
    for piece in &l.line.pieces {
        for &[mass, k] in &piece.support {
            assert!((apogee(&model, mass, k) / ceiling_m - 1.0).abs() < 1e-8);
            // The two sides of the line at the same K: one over, the other under.
            let (lighter, heavier) = (
                apogee(&model, mass * (1.0 - SIDE), k),
                apogee(&model, mass * (1.0 + SIDE), k),
            );
            if (lighter - ceiling_m).abs() > 1e-6 * ceiling_m {
                assert!((lighter > ceiling_m) != (heavier > ceiling_m), "{mass} {k}");
                sides += 1;
            }
        }
        // The spline between the support points, flown: within the chart's 1e-3.
        for seg in &piece.control {
            for t in [0.25, 0.5, 0.75] {
                let [mass, k] = bezier_at(&l, seg, t);
                assert!((apogee(&model, mass, k) / ceiling_m - 1.0).abs() < 1e-3);
            }
        }
    }
    assert!(sides >= 15, "{sides}");
    // The table's heavy-branch crossings lie on the line: at each table K inside the chart,
    // the heaviest point of the Bézier line at that K (by bisection on each segment) is the
    // table's mass.
    for row in l
        .table
        .iter()
        .filter(|r| r.lightest_kg.is_some() && !r.every_mass_under)
    {
        let k = row.k_kg_m;
        let mut heaviest: Option<f64> = None;
        for seg in l.line.pieces.iter().flat_map(|p| &p.control) {
            let v = |t: f64| l.k.to_plot(bezier_at(&l, seg, t)[1]) - l.k.to_plot(k);
            let (mut a, mut b) = (0.0, 1.0);
            if v(a) * v(b) > 0.0 {
                continue;
            }
            for _ in 0..60 {
                let c = 0.5 * (a + b);
                if v(a) * v(c) <= 0.0 {
                    b = c;
                } else {
                    a = c;
                }
            }
            let at = bezier_at(&l, seg, a)[0];
            heaviest = Some(heaviest.map_or(at, |h: f64| h.max(at)));
        }
        let at = heaviest.unwrap();
        assert!(
            (at / row.lightest_kg.unwrap() - 1.0).abs() < 1e-4,
            "{at} {row:?}"
        );
    }
}

#[test]
fn cd_margin_is_a_flight_at_the_ceiling() {
    // H128W in a 54 mm rocket of 1.2 kg dry, Cd 0.55: about 580 m at sea level.
    let m = motor("H128W");
    let model = prepared(&m, 0.0);
    let d = units::diameter_m("54mm").unwrap();
    let rocket = Rocket {
        liftoff_mass_kg: 1.2 + m.loaded_mass_kg,
        drag: Drag::Body {
            diameter_m: d,
            cd: 0.55,
        },
    };
    let nominal = apogee(
        &model,
        rocket.liftoff_mass_kg,
        model.k_site(&rocket.drag).unwrap(),
    );
    let fly = |cd: f64| {
        let k = model.k_site(&Drag::Body { diameter_m: d, cd }).unwrap();
        apogee(&model, rocket.liftoff_mass_kg, k)
    };
    // Over (500 m) and under (700 m): the Cd at the ceiling is a flight at the ceiling, a
    // little less drag is over, a little more under.
    for ceiling_m in [0.9 * nominal, 1.15 * nominal] {
        let l = ceiling_limits(&m, &model, &CeilingOptions::new(ceiling_m), Some(&rocket)).unwrap();
        let r = l.rocket.unwrap();
        assert_eq!(r.apogee_m, nominal);
        assert_eq!(r.over, nominal > ceiling_m);
        let cd = r.cd_at_ceiling.unwrap();
        assert!((fly(cd) / ceiling_m - 1.0).abs() < 1e-8, "{r:?}");
        assert!(fly(cd * (1.0 - SIDE)) > ceiling_m);
        assert!(fly(cd * (1.0 + SIDE)) < ceiling_m);
        let e = r.relative_error.unwrap();
        assert!((e - (cd / 0.55 - 1.0)).abs() < 1e-12);
        assert_eq!(e > 0.0, r.over);
        // The table is by Cd at the rocket's diameter, its own Cd among the rows.
        assert_eq!(l.diameter_m, Some(d));
        assert!(l.table.iter().any(|row| row.cd == Some(0.55)));
    }
    // Above the vacuum apogee no Cd reaches the ceiling.
    let vacuum = apogee(&model, rocket.liftoff_mass_kg, 0.0);
    let l = ceiling_limits(
        &m,
        &model,
        &CeilingOptions::new(1.01 * vacuum),
        Some(&rocket),
    )
    .unwrap();
    let r = l.rocket.unwrap();
    assert_eq!(r.vacuum_apogee_m, vacuum);
    assert_eq!((r.k_at_ceiling_kg_m, r.cd_at_ceiling), (None, None));
    // A rocket the motor cannot fly is an error naming the mass.
    let heavy = Rocket {
        liftoff_mass_kg: 40.0,
        ..rocket
    };
    let e = ceiling_limits(&m, &model, &CeilingOptions::new(500.0), Some(&heavy)).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("the motor cannot fly a liftoff mass of 40 kg"),
        "{e}"
    );
}

#[test]
fn delay_band_is_the_coast_time_of_single_flights() {
    let m = motor("H128W");
    let model = prepared(&m, 0.0);
    let (delay, tol) = (6.0, 1.0);
    let options = CeilingOptions {
        delay_s: Some(delay),
        ..CeilingOptions::new(500.0)
    };
    let l = ceiling_limits(&m, &model, &options, None).unwrap();
    let band = l.delay.as_ref().unwrap();
    assert_eq!((band.delay_s, band.tolerance_s), (delay, tol));
    // The band's edges are the coast-time lines delay -/+ tolerance.
    for (edge, target) in [
        (&band.early_edge, delay - tol),
        (&band.late_edge, delay + tol),
    ] {
        assert!(!edge.pieces.is_empty());
        for p in &edge.pieces {
            for &[mass, k] in &p.support {
                assert!((coast(&model, mass, k) / target - 1.0).abs() < 1e-8);
            }
        }
    }
    let mut checked = 0;
    for row in &l.table {
        let k = row.k_kg_m;
        let off = |mass: f64| (coast(&model, mass, k) - delay).abs();
        for w in &row.delay_window_kg {
            assert!(off(0.5 * (w.from_kg + w.to_kg)) <= tol);
            for (edge, inward) in [(w.from_kg, 1.0), (w.to_kg, -1.0)] {
                if edge == l.mass.min || edge == l.mass.max {
                    continue;
                }
                assert!((off(edge) - tol).abs() < 1e-7, "{row:?}");
                assert!(off(edge * (1.0 + inward * SIDE)) < tol);
                assert!(off(edge * (1.0 - inward * SIDE)) > tol);
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "{checked}");
}

#[test]
fn the_guide_flags_a_ceiling_below_the_upper_bound_of_the_range() {
    // J350W in a 54 mm rocket with Cd 0.55 +- 20 % and 1.2 kg +- 100 g: the nominal apogee and
    // the highest corner flight (least drag, lightest) bracket a ceiling between them.
    let mut rocket = RocketDescription::new(
        1.2,
        units::diameter_m("54mm").unwrap(),
        0.55,
        units::diameter_m("38mm").unwrap(),
    );
    rocket.cd_uncertainty = 0.11;
    rocket.dry_mass_uncertainty_kg = 0.1;
    let filter = GuideFilter {
        manufacturer: Some("AeroTech".to_owned()),
        motors: vec!["J350W".to_owned()],
        ..GuideFilter::default()
    };
    let motors = guide_motors(rocketgram_tests::catalog::shared(), &rocket, &filter).unwrap();
    let m = &motors[0].curves[0].motor;
    let model = prepared(m, 0.0);
    let mass = rocket.dry_mass_kg + m.loaded_mass_kg;
    let k = |cd: f64| {
        model
            .k_site(&Drag::Body {
                diameter_m: rocket.diameter_m,
                cd,
            })
            .unwrap()
    };
    let nominal = apogee(&model, mass, k(0.55));
    let highest = apogee(&model, mass - 0.1, k(0.44));
    assert!(highest > 1.05 * nominal, "{nominal} {highest}");
    let report = |ceiling_m: f64| {
        let launch = LaunchConditions {
            site: LaunchSite::default(),
            ceiling_agl_m: Some(ceiling_m),
        };
        let r = guide::guide(
            &motors,
            &rocket,
            &launch,
            &FlightConfig::default(),
            &GuideOptions::default(),
        )
        .unwrap();
        r.entries[0].concerns.clone()
    };
    let between = 0.5 * (nominal + highest);
    let concerns = report(between);
    let flagged = concerns
        .iter()
        .find_map(|c| match c {
            Concern::MayExceedCeiling { apogee_m, .. } => Some(*apogee_m),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{concerns:?}"));
    // The flagged apogee is the range's upper bound: the single corner flight.
    assert!(
        (flagged / highest - 1.0).abs() < 1e-6,
        "{flagged} {highest}"
    );
    assert!(!concerns.iter().any(|c| c.name() == "over_ceiling"));
    // Above the upper bound: no ceiling concern; below the nominal apogee: over.
    assert!(
        !report(1.01 * highest)
            .iter()
            .any(|c| c.name().contains("ceiling"))
    );
    assert!(
        report(0.99 * nominal)
            .iter()
            .any(|c| c.name() == "over_ceiling")
    );
}

/// Runs `rocketgram --catalog <shared> limits ARGS`: its stdout, or the error line.
fn cli(args: &[&str]) -> Result<String, String> {
    let cat = shared_catalog();
    let mut argv = vec!["rocketgram", "--catalog", cat.to_str().unwrap(), "limits"];
    argv.extend_from_slice(args);
    let parsed = Cli::try_parse_from(argv).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    run(parsed, &mut out).map_err(|e| error_line(&e))?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn cli_json_is_the_core_with_units_converted() {
    let json: serde_json::Value = serde_json::from_str(
        &cli(&[
            "--motor",
            "H128W",
            "--ceiling",
            "1800ft",
            "--dry-mass",
            "42.3oz",
            "--diameter",
            "2.13in",
            "--cd",
            "0.55",
            "--site-altitude",
            "4600ft",
            "--delay",
            "6",
            "--json",
        ])
        .unwrap(),
    )
    .unwrap();
    let m = motor("H128W");
    let model = prepared(&m, 4600.0 * units::FOOT_M);
    let rocket = Rocket {
        liftoff_mass_kg: 42.3 * units::OUNCE_KG + m.loaded_mass_kg,
        drag: Drag::Body {
            diameter_m: 2.13 * units::INCH_M,
            cd: 0.55,
        },
    };
    let options = CeilingOptions {
        delay_s: Some(6.0),
        ..CeilingOptions::new(1800.0 * units::FOOT_M)
    };
    let core = ceiling_limits(&m, &model, &options, Some(&rocket)).unwrap();
    let expected = serde_json::to_value(&core).unwrap();
    for key in ["ceiling_m", "line", "table", "delay", "rocket", "mass", "k"] {
        assert_eq!(json[key], expected[key], "{key}");
    }
    assert_eq!(json["motor"]["designation"], "H128W");
    // The line's Bézier control points are in the JSON: [m, K] quadruples.
    let control = &json["line"]["pieces"][0]["control"][0];
    assert_eq!(control.as_array().unwrap().len(), 4);
}

#[test]
fn cli_text_reads_as_a_table_in_the_units_asked_for() {
    let metric = cli(&[
        "--motor",
        "J350W",
        "--ceiling",
        "1500m",
        "--mass",
        "3kg",
        "--diameter",
        "54mm",
        "--cd",
        "0.5",
    ])
    .unwrap();
    assert!(metric.contains("ceiling 1500 m above the pad"), "{metric}");
    assert!(metric.contains("Cd at 54.0 mm"), "{metric}");
    assert!(metric.contains("0.50 *"), "{metric}");
    assert!(
        metric.contains("Rocket: liftoff mass 3.000 kg, Cd 0.5"),
        "{metric}"
    );
    let imperial = cli(&[
        "--motor",
        "J350W",
        "--ceiling",
        "1500m",
        "--mass",
        "3kg",
        "--diameter",
        "54mm",
        "--cd",
        "0.5",
        "--units",
        "imperial",
    ])
    .unwrap();
    assert!(
        imperial.contains("ceiling 4921 ft above the pad"),
        "{imperial}"
    );
    assert!(imperial.contains("Cd at 2.1 in"), "{imperial}");
    assert!(imperial.contains("liftoff mass 6.614 lb"), "{imperial}");
}

#[test]
fn cli_reads_the_ceiling_and_site_of_a_rocket_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rocket.toml");
    std::fs::write(
        &path,
        "dry_mass = \"1.2kg\"\ndiameter = \"54mm\"\ncd = 0.55\nmount_diameter = \"38mm\"\n\
         [launch]\nsite_altitude = \"1400m\"\nceiling = \"600m\"\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let from_file: serde_json::Value =
        serde_json::from_str(&cli(&["--motor", "H128W", "--rocket", p, "--json"]).unwrap())
            .unwrap();
    let by_flags: serde_json::Value = serde_json::from_str(
        &cli(&[
            "--motor",
            "H128W",
            "--dry-mass",
            "1.2kg",
            "--diameter",
            "54mm",
            "--cd",
            "0.55",
            "--site-altitude",
            "1400m",
            "--ceiling",
            "600m",
            "--json",
        ])
        .unwrap(),
    )
    .unwrap();
    assert_eq!(from_file["ceiling_m"], 600.0);
    assert_eq!(from_file["site_altitude_m"], 1400.0);
    assert_eq!(from_file["rocket"], by_flags["rocket"]);
    assert_eq!(from_file["table"], by_flags["table"]);
    // A flag replaces the file's ceiling.
    let lower: serde_json::Value = serde_json::from_str(
        &cli(&[
            "--motor",
            "H128W",
            "--rocket",
            p,
            "--ceiling",
            "400m",
            "--json",
        ])
        .unwrap(),
    )
    .unwrap();
    assert_eq!(lower["ceiling_m"], 400.0);
}

#[test]
fn cli_errors_name_the_parameter_and_its_range() {
    let err = |args: &[&str]| cli(args).unwrap_err();
    assert_eq!(
        err(&["--motor", "J350W", "--ceiling", "-100m"]),
        "ceiling = -100 is out of range: finite and above 0 m"
    );
    assert_eq!(
        err(&["--motor", "J350W", "--ceiling", "0"]),
        "ceiling = 0 is out of range: finite and above 0 m"
    );
    assert!(
        err(&["--motor", "J350W", "--ceiling", "nan"])
            .contains("invalid value 'nan' for '--ceiling <LENGTH>'")
    );
    assert!(err(&["--motor", "J350W"]).starts_with("no ceiling: give --ceiling"));
    assert!(err(&["--motor", "J35OW", "--ceiling", "1km"]).starts_with("no motor named `J35OW`"));
    assert!(
        err(&[
            "--motor",
            "J350W",
            "--ceiling",
            "1km",
            "--mass",
            "60kg",
            "--k",
            "0.001"
        ])
        .starts_with("the motor cannot fly a liftoff mass of 60 kg")
    );
    assert_eq!(
        err(&["--motor", "J350W", "--ceiling", "1km", "--delay", "0"]),
        "delay = 0 is out of range: finite and above 0 s"
    );
    assert!(
        err(&["--motor", "J350W", "--ceiling", "1km", "--mass", "3kg"])
            .contains("a rocket's mass needs its drag")
    );
}
