//! The motor guide (issue 16) against independent sources: single `flight` runs of the same
//! rocket, closed forms for the rail exit and the peak acceleration, dense sampling of the
//! uncertainty box, the catalogue's own delay strings, the adaptive reference flying a `Cd`
//! table, and hand-written fixtures of every drag table format.
#![allow(clippy::unwrap_used)]

use std::sync::OnceLock;

use clap::Parser;
use rocketgram_cli::{Cli, run};
use rocketgram_core::delay_options::{DrillRule, aerotech_drill_rule};
use rocketgram_core::guide::{
    self, Concern, GuideOptions, GuideWarning, MonteCarloOptions, RangeMethod,
};
use rocketgram_core::{
    FlightConfig, FlightModel, LaunchConditions, LaunchSite, Model, MotorType, RocketDescription,
    RocketDrag,
};
use rocketgram_io::catalog::Catalog;
use rocketgram_io::drag_table::{DragTableFormat, read_drag_table};
use rocketgram_io::guide::{GuideFilter, guide_motor, guide_motors};
use rocketgram_io::rocket_file::read_rocket_file;
use rocketgram_io::units;

use crate::{fixture, shared_catalog};
use rocketgram_tests::accuracy::rel;
use rocketgram_tests::motors::motor;
use rocketgram_tests::reference::{RefProblem, solve};

fn catalog() -> &'static Catalog {
    static CAT: OnceLock<Catalog> = OnceLock::new();
    CAT.get_or_init(|| Catalog::open(&shared_catalog()).unwrap())
}

/// A 54 mm rocket for 38 mm motors, 1.2 kg dry, Cd 0.55.
fn rocket_54() -> RocketDescription {
    RocketDescription::new(
        1.2,
        units::diameter_m("54mm").unwrap(),
        0.55,
        units::diameter_m("38mm").unwrap(),
    )
}

fn cli(args: &[&str]) -> anyhow::Result<String> {
    let cat = shared_catalog();
    let mut argv = vec!["rocketgram", "--catalog", cat.to_str().unwrap()];
    argv.extend_from_slice(args);
    let mut out = Vec::new();
    run(Cli::try_parse_from(argv)?, &mut out)?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn guide_entries_are_single_flights() {
    // The guide's numbers for J350W, H128W and I218R are those of `rocketgram flight` with the
    // liftoff mass dry + loaded motor, and of FlightModel::simulate.
    let rocket = rocket_54();
    let filter = GuideFilter {
        manufacturer: Some("AeroTech".to_owned()),
        motors: vec!["J350W".to_owned(), "H130W".to_owned(), "I218R".to_owned()],
        ..GuideFilter::default()
    };
    let motors = guide_motors(catalog(), &rocket, &filter).unwrap();
    assert_eq!(motors.len(), 3);
    let launch = LaunchConditions {
        site: LaunchSite {
            altitude_m: 1400.0,
            temperature_offset_k: 0.0,
        },
        ceiling_agl_m: None,
    };
    let config = FlightConfig::default();
    let report =
        guide::guide(&motors, &rocket, &launch, &config, &GuideOptions::default()).unwrap();
    for e in &report.entries {
        let m = catalog()
            .find_in(&e.motor.designation, Some("AeroTech"))
            .unwrap()
            .to_motor();
        assert_eq!(e.loaded_mass_kg, m.loaded_mass_kg);
        let mass = rocket.dry_mass_kg + m.loaded_mass_kg;
        let json: serde_json::Value = serde_json::from_str(
            &cli(&[
                "flight",
                "--motor",
                &e.motor.designation,
                "--manufacturer",
                "AeroTech",
                "--mass",
                &format!("{mass}kg"),
                "--diameter",
                "54mm",
                "--cd",
                "0.55",
                "--site-altitude",
                "1400m",
                "--json",
            ])
            .unwrap(),
        )
        .unwrap();
        let f = e.flight.unwrap();
        let num = |k: &str| json["apex"][k].as_f64().unwrap();
        assert_eq!(f.apogee_m, num("h_s"), "{}", e.motor.designation);
        assert_eq!(f.apex_time_s, num("t_s"));
        assert_eq!(f.burnout_height_m, num("h_b"));
        assert_eq!(f.max_velocity_m_s, num("max_velocity_m_s"));
        assert_eq!(f.max_mach, num("max_mach"));
        assert_eq!(f.thrust_to_weight, num("thrust_to_weight"));
        assert_eq!(f.ideal_delay_s, json["ideal_delay_s"].as_f64());
        assert_eq!(e.k_site_kg_m, json["k_site_kg_m"].as_f64().unwrap());
        // The trajectory's own nodes bound the derived quantities.
        let model = FlightModel::new(&m, &launch.site, &config).unwrap();
        let flight = model
            .simulate(&rocket.flight_rocket(m.loaded_mass_kg), true)
            .unwrap();
        let peak = flight
            .trajectory
            .iter()
            .map(|s| s.a_m_s2)
            .fold(0.0, f64::max);
        assert_eq!(f.max_acceleration_m_s2, peak);
        let v = f.rail_exit_velocity_m_s.unwrap();
        let i = flight.trajectory.iter().position(|s| s.h_m >= 1.0).unwrap();
        let (a, b) = (&flight.trajectory[i - 1], &flight.trajectory[i]);
        assert!(
            a.v_m_s <= v && v <= b.v_m_s,
            "{} <= {v} <= {}",
            a.v_m_s,
            b.v_m_s
        );
    }
}

#[test]
fn rail_exit_matches_the_closed_form() {
    // Constant thrust F, no propellant mass, constant density and gravity (`curve`):
    // m dv/dt = F - K v^2/2 - m g gives h = ln cosh(a b t)/a^2 and v = (b/a) tanh(a b t) with
    // a = sqrt(K/(2m)), b = sqrt(F/m - g), so at height L: v = (b/a) tanh(acosh(exp(a^2 L))).
    let (f, m, k, g) = (120.0, 1.5, 0.004, rocketgram_core::STANDARD_GRAVITY);
    let mot = motor(&[(0.0, f), (3.0, f)], 0.0, 0.5, &[]);
    let mut rocket = RocketDescription::new(m - 0.5, 0.1, 1.0, 0.038);
    let rho = k / (std::f64::consts::PI * 0.01 / 4.0);
    let config = FlightConfig {
        density_kg_m3: Some(rho),
        ..FlightConfig::new(Model::Curve)
    };
    let a = (k / (2.0 * m)).sqrt();
    let b = (f / m - g).sqrt();
    for rail in [0.5, 1.0, 2.0, 6.0] {
        rocket.rail_length_m = rail;
        let gm = rocketgram_core::guide::GuideMotor {
            identity: rocketgram_core::guide::MotorIdentity {
                designation: "TEST".to_owned(),
                manufacturer: "Test".to_owned(),
                manufacturer_abbrev: "T".to_owned(),
                common_name: "T".to_owned(),
                impulse_class: mot.curve.impulse_class(),
                motor_type: None,
                diameter_m: 0.038,
                length_m: 0.3,
            },
            curves: vec![rocketgram_core::guide::GuideCurve {
                label: "test".to_owned(),
                source: "test".to_owned(),
                motor: mot.clone(),
            }],
            delays: rocketgram_core::delay_options::delay_options(&mot.delays, false, &[], None),
        };
        let report = guide::guide(
            &[gm],
            &rocket,
            &LaunchConditions::default(),
            &config,
            &GuideOptions::default(),
        )
        .unwrap();
        let e = &report.entries[0];
        assert!((e.k_site_kg_m / k - 1.0).abs() < 1e-12);
        let v = e.flight.unwrap().rail_exit_velocity_m_s.unwrap();
        let exact = b / a * (a * a * rail).exp().acosh().tanh();
        // Hermite interpolation between nodes: O(dt^4); measured 5e-8 at the 0.5 m rail.
        assert!(
            (v / exact - 1.0).abs() < 1e-6,
            "rail {rail} m: {v} vs {exact}"
        );
        // Drag grows with v, so the peak acceleration is at liftoff: F/m - g.
        let peak = e.flight.unwrap().max_acceleration_m_s2;
        assert!(
            peak <= f / m - g + 1e-9 && peak > 0.99 * (f / m - g),
            "{peak}"
        );
    }
}

#[test]
fn max_acceleration_is_at_the_thrust_peak_without_drag() {
    // K = 0, no propellant mass: a = F(t)/m - g, largest at the curve's peak node.
    let mot = motor(
        &[(0.0, 0.0), (0.1, 300.0), (0.8, 100.0), (1.0, 0.0)],
        0.0,
        0.3,
        &[],
    );
    let model = FlightModel::new(
        &mot,
        &LaunchSite::default(),
        &FlightConfig::new(Model::Curve),
    )
    .unwrap();
    let rocket = rocketgram_core::Rocket {
        liftoff_mass_kg: 2.0,
        drag: rocketgram_core::Drag::K(0.0),
    };
    let flight = model.simulate(&rocket, true).unwrap();
    let peak = guide::track::max_acceleration_m_s2(&flight.trajectory);
    let g = rocketgram_core::STANDARD_GRAVITY;
    assert!((peak - (300.0 / 2.0 - g)).abs() < 1e-9, "{peak}");
}

/// Every corner value of a box.
fn corner_values(model: &FlightModel, mass: (f64, f64), k: (f64, f64)) -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for m in [mass.0, mass.1] {
        for kk in [k.0, k.1] {
            let a = model.apex(m, kk).unwrap();
            v.push([a.h_s, a.t_s, a.t_s - a.t_b]);
        }
    }
    v
}

/// Checks that the range of every quantity contains a 21 x 21 sampling of the box (to `tol`
/// relative) and returns the largest sample of each.
fn check_against_sampling(model: &FlightModel, r: &guide::ApexRange, tol: f64) -> [f64; 3] {
    let mut highest = [f64::NEG_INFINITY; 3];
    let ivs = [r.apogee_m, r.apex_time_s, r.coast_time_s];
    for i in 0..21 {
        for j in 0..21 {
            let m = r.liftoff_mass_kg.0
                + (r.liftoff_mass_kg.1 - r.liftoff_mass_kg.0) * f64::from(i) / 20.0;
            let k = r.k_kg_m.0 + (r.k_kg_m.1 - r.k_kg_m.0) * f64::from(j) / 20.0;
            let a = model.apex(m, k).unwrap();
            for (q, v) in [a.h_s, a.t_s, a.t_s - a.t_b].into_iter().enumerate() {
                let iv = ivs[q];
                assert!(
                    v >= iv.low * (1.0 - tol) && v <= iv.high * (1.0 + tol),
                    "quantity {q} at m {m}, K {k}: {v} outside [{}, {}] ({:?})",
                    iv.low,
                    iv.high,
                    iv.method
                );
                highest[q] = highest[q].max(v);
            }
        }
    }
    highest
}

#[test]
fn corner_range_contains_dense_sampling_and_is_attained() {
    let mut rocket = rocket_54();
    rocket.cd_uncertainty = 0.08;
    rocket.dry_mass_uncertainty_kg = 0.15;
    let config = FlightConfig::default();
    let mut corners_seen = 0;
    for name in ["G339N", "H128W", "J350W", "K185W"] {
        let m = catalog()
            .find_in(name, Some("AeroTech"))
            .unwrap()
            .to_motor();
        let model = FlightModel::new(&m, &LaunchSite::default(), &config).unwrap();
        let mass = rocket.liftoff_mass_range_kg(m.loaded_mass_kg);
        let rho = model.site_density_kg_m3();
        let k = rocket.k_range_kg_m(rho);
        let r = guide::apex_range(&model, mass, k).unwrap().unwrap();
        check_against_sampling(&model, &r, 1e-12);
        let corners = corner_values(&model, mass, k);
        for (q, iv) in [r.apogee_m, r.apex_time_s, r.coast_time_s]
            .into_iter()
            .enumerate()
        {
            if iv.method == RangeMethod::Corners {
                corners_seen += 1;
                // Attained: both ends are corner flights.
                assert!(corners.iter().any(|c| c[q] == iv.low), "{name} {q}");
                assert!(corners.iter().any(|c| c[q] == iv.high), "{name} {q}");
            }
        }
    }
    // The apogee of these rockets is monotone: at least one range per motor used the corners.
    assert!(corners_seen >= 4, "{corners_seen}");
}

#[test]
fn a_light_draggy_rocket_falls_back_to_the_edge_search() {
    // 20 to 60 g dry in a 60 mm body on an Estes-sized C motor: more mass carries it higher
    // (its best mass lies inside the box), so apogee is not monotone in mass.
    let m = catalog().find_in("C6", Some("Estes")).unwrap().to_motor();
    let model = FlightModel::new(&m, &LaunchSite::default(), &FlightConfig::default()).unwrap();
    let rho = model.site_density_kg_m3();
    let mut rocket = RocketDescription::new(0.04, 0.06, 0.9, 0.018);
    rocket.dry_mass_uncertainty_kg = 0.03;
    rocket.cd_uncertainty = 0.1;
    let mass = rocket.liftoff_mass_range_kg(m.loaded_mass_kg);
    let r = guide::apex_range(&model, mass, rocket.k_range_kg_m(rho))
        .unwrap()
        .unwrap();
    assert_eq!(r.apogee_m.method, RangeMethod::EdgeSearch, "{r:?}");
    let highest = check_against_sampling(&model, &r, 1e-9);
    // The interior best mass is found: above every corner, at least as high as every sample.
    let corners = corner_values(&model, mass, r.k_kg_m);
    let best_corner = corners
        .iter()
        .map(|c| c[0])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        r.apogee_m.high > best_corner,
        "{} vs {best_corner}",
        r.apogee_m.high
    );
    assert!(r.apogee_m.high >= highest[0] * (1.0 - 1e-12));
}

fn guide_with(
    names: &[&str],
    rocket: &RocketDescription,
    options: &GuideOptions,
) -> guide::GuideReport {
    let filter = GuideFilter {
        manufacturer: Some("AeroTech".to_owned()),
        motors: names.iter().map(|s| (*s).to_owned()).collect(),
        ..GuideFilter::default()
    };
    let motors = guide_motors(catalog(), rocket, &filter).unwrap();
    guide::guide(
        &motors,
        rocket,
        &LaunchConditions::default(),
        &FlightConfig::default(),
        options,
    )
    .unwrap()
}

#[test]
fn monte_carlo_is_reproducible_and_inside_the_corner_range() {
    let mut rocket = rocket_54();
    rocket.cd_uncertainty = 0.05;
    rocket.dry_mass_uncertainty_kg = 0.1;
    // Only Cd and dry mass vary: every sample lies in the corner range.
    let options = GuideOptions {
        monte_carlo: Some(MonteCarloOptions {
            samples: 2000,
            seed: 42,
            impulse_fraction: Some(0.0),
            temperature_k: 0.0,
            delay_time_s: 0.0,
        }),
        ..GuideOptions::default()
    };
    let a = guide_with(&["H130W"], &rocket, &options);
    let b = guide_with(&["H130W"], &rocket, &options);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| guide_with(&["H130W"], &rocket, &options));
    let (ea, eb, e1) = (&a.entries[0], &b.entries[0], &one.entries[0]);
    assert_eq!(ea.monte_carlo, eb.monte_carlo);
    assert_eq!(
        ea.monte_carlo, e1.monte_carlo,
        "1 thread and all threads agree"
    );
    let mc = ea.monte_carlo.as_ref().unwrap();
    let range = ea.range.unwrap();
    let p = mc.apogee_m.unwrap();
    assert_eq!(mc.flown, 2000);
    for v in [p.p5, p.p50, p.p95] {
        assert!(
            v >= range.apogee_m.low && v <= range.apogee_m.high,
            "{v} {range:?}"
        );
    }
    // Uniform draws spread over most of the range: 5th to 95th percentile covers at least half.
    assert!(p.p95 - p.p5 > 0.5 * (range.apogee_m.high - range.apogee_m.low));
    let t = mc.apex_time_s.unwrap();
    assert!(t.p5 >= range.apex_time_s.low && t.p95 <= range.apex_time_s.high);
    // Another seed draws other samples.
    let other = GuideOptions {
        monte_carlo: Some(MonteCarloOptions {
            seed: 43,
            ..options.monte_carlo.unwrap()
        }),
        ..options
    };
    let c = guide_with(&["H130W"], &rocket, &other);
    assert_ne!(c.entries[0].monte_carlo, ea.monte_carlo);
    // With the delay: ejection minus apex is the delay minus the ideal one, spread by the rest.
    let with_delay = GuideOptions {
        monte_carlo: Some(MonteCarloOptions {
            delay_time_s: 1.0,
            impulse_fraction: None,
            ..options.monte_carlo.unwrap()
        }),
        ..options
    };
    let d = guide_with(&["H130W"], &rocket, &with_delay);
    let e = &d.entries[0];
    let mc = e.monte_carlo.as_ref().unwrap();
    let ej = mc.ejection_after_apex_s.unwrap();
    let err = e.nearest_delay.unwrap().error_s;
    assert!((ej.p50 - err).abs() < 0.3, "{ej:?} vs {err}");
    assert!(ej.p5 < err - 0.5 && ej.p95 > err + 0.5, "{ej:?}");
}

#[test]
fn delay_rule_against_the_catalogue() {
    // Every AeroTech list of at most 55 mm that a data file shows to be expanded (the sold list
    // recovered, with fewer delays than the list) is the rule's drilling of its sold list, or,
    // for lists last updated before the rule (2021-08-09), the same drilling down to 6 s; but
    // one.
    let mut checked = (0, 0);
    let mut others = Vec::new();
    for m in catalog()
        .motors()
        .iter()
        .filter(|m| m.manufacturer == "AeroTech")
    {
        let gm = guide_motor(m);
        let Some(sold) = gm.delays.sold_s.clone() else {
            continue;
        };
        if sold.len() == gm.delays.delays_s.len() {
            continue;
        }
        let kind = m.motor_type.as_deref().and_then(MotorType::from_metadata);
        let rule = aerotech_drill_rule(kind, m.diameter_mm * 1e-3).unwrap();
        let updated = m
            .metadata
            .as_ref()
            .and_then(|x| x.updated_on.clone())
            .unwrap_or_default();
        if gm.delays.delays_s == rule.drill(&sold) {
            checked.0 += 1;
        } else if gm.delays.delays_s == (DrillRule { minimum_s: 6.0 }).drill(&sold)
            && updated.as_str() < "2021-08-09"
        {
            checked.1 += 1;
        } else {
            others.push(format!("{} ({updated})", m.designation));
        }
    }
    eprintln!("expanded AeroTech lists: {checked:?} (rule, 6 s before 2021), others {others:?}");
    assert!(checked.0 >= 30 && checked.1 >= 5, "{checked:?}");
    // The one exception: a single-use motor entered in 2025, drilled down to 4 s.
    assert_eq!(others, vec!["F115SN-12A (2025-11-17)".to_owned()]);
    // J350W-OLD: sold 6/10/14 (its RockSim file), listed with the drilled 4, 8, 12.
    let old = guide_motor(catalog().find_in("J350W-OLD", Some("AeroTech")).unwrap());
    assert_eq!(old.delays.sold_s.as_deref(), Some(&[6.0, 10.0, 14.0][..]));
    assert_eq!(old.delays.delays_s, vec![4.0, 6.0, 8.0, 10.0, 12.0, 14.0]);
}

#[test]
fn the_mount_no_motor_fits_is_a_clear_error() {
    let mut rocket = rocket_54();
    rocket.mount_diameter_m = 0.041;
    let e = guide_motors(catalog(), &rocket, &GuideFilter::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.starts_with("no motor of the catalogue fits a 41.0 mm mount"),
        "{text}"
    );
    assert!(text.contains("nearest mount sizes: 38 mm ("), "{text}");
    // A length limit no motor meets.
    let mut short = rocket_54();
    short.max_motor_length_m = Some(0.02);
    let e = guide_motors(catalog(), &short, &GuideFilter::default()).unwrap_err();
    assert!(e.to_string().contains("at most 20 mm long"), "{e}");
    // A named motor that does not fit.
    let filter = GuideFilter {
        motors: vec!["K185W".to_owned()],
        ..GuideFilter::default()
    };
    let e = guide_motors(catalog(), &rocket_54(), &filter).unwrap_err();
    assert!(e.to_string().contains("K185W (54.0 mm"), "{e}");
}

#[test]
fn drag_table_readers_against_hand_written_fixtures() {
    // RASAero II: the Alpha 0 rows, CD Power-Off and CD Power-On as written in the fixture.
    let t = read_drag_table(&fixture("drag_rasaero.csv"), None).unwrap();
    assert_eq!(t.format, DragTableFormat::RasAero);
    assert_eq!(t.power_off.len(), 14);
    assert!((t.power_off.cd_at(1.1) - 0.720).abs() < 1e-12);
    assert!((t.power_off.cd_at(0.01) - 0.520).abs() < 1e-12);
    assert!((t.power_on.as_ref().unwrap().cd_at(1.1) - 0.660).abs() < 1e-12);
    assert!(t.cleanup.is_clean());
    // OpenRocket: the climb only (the descent's Cd 1.5 is left out), NaN skipped, the burn as the
    // power-on table; 0.01-Mach bins of single rows keep their values.
    let t = read_drag_table(&fixture("drag_openrocket.csv"), None).unwrap();
    assert_eq!(t.format, DragTableFormat::OpenRocket);
    let off: Vec<(f64, f64)> = t.power_off.points().collect();
    assert_eq!(off.len(), 17, "{off:?}");
    assert!(off.iter().all(|&(_, cd)| cd < 0.6), "{off:?}");
    assert_eq!(off[off.len() - 1], (0.7, 0.529));
    let on = t.power_on.as_ref().unwrap();
    assert_eq!(on.points().next(), Some((0.0467, 0.4002)));
    assert_eq!(on.len(), 14);
    assert!(t.cleanup.out_of_order == 0, "bins come sorted");
    // A digitised plot: sorted, repeated Mach numbers merged into their mean.
    let t = read_drag_table(&fixture("drag_digitised.csv"), None).unwrap();
    let pts: Vec<(f64, f64)> = t.power_off.points().collect();
    assert_eq!(pts.len(), 8);
    assert_eq!(pts[0], (0.05, 0.48));
    assert!((t.power_off.cd_at(0.3) - 0.450).abs() < 1e-12);
    assert!((t.power_off.cd_at(0.7) - 0.457).abs() < 1e-12);
    assert_eq!(t.cleanup.merged.len(), 2);
    assert!(t.cleanup.out_of_order >= 3);
    let said = t.describe().join(" ");
    assert!(
        said.contains("sorted by Mach") && said.contains("merged 2 repeated"),
        "{said}"
    );
}

#[test]
fn drag_csv_with_text_names_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.csv");
    std::fs::write(&path, "Mach,Cd\n0.1,0.5\n0.5,0.5O\n").unwrap();
    let e = read_drag_table(&path, None).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:3: column `Cd` (column 2): `0.5O` is not a number",
            path.display()
        )
    );
    std::fs::write(&path, "Mach,Alpha,CD,CD Power-Off\n0.1,0,0.5,x\n").unwrap();
    let e = read_drag_table(&path, None).unwrap_err();
    assert!(
        e.to_string()
            .ends_with(":2: column `CD Power-Off` (column 4): `x` is not a number"),
        "{e}"
    );
}

#[test]
fn rocket_file_with_a_table_and_its_errors() {
    let f = read_rocket_file(&fixture("rocket_digitised.toml")).unwrap();
    assert_eq!(f.rocket.name.as_deref(), Some("Hand-digitised 54"));
    assert!(matches!(f.rocket.drag, RocketDrag::Table { .. }));
    assert!((f.rocket.drag.cd_low_mach() - 0.48).abs() < 1e-12);
    // 10 % of the low-Mach Cd.
    assert!((f.rocket.cd_uncertainty - 0.048).abs() < 1e-12);
    let e = read_rocket_file(&fixture("rocket_typo.toml")).unwrap_err();
    let text = e.to_string();
    assert!(text.ends_with(
        "rocket_typo.toml:4: unknown key `mount_diamter` (did you mean `mount_diameter`?); known keys: name, dry_mass, diameter, cd, cd_table, cd_table_format, mount_diameter, max_motor_length, rail_length, cd_uncertainty, dry_mass_uncertainty, launch"
    ), "{text}");
}

#[test]
fn a_table_that_ends_below_the_flight_warns_with_the_mach_reached() {
    let f = read_rocket_file(&fixture("rocket_digitised.toml")).unwrap();
    let r = guide_with(&["J350W"], &f.rocket, &GuideOptions::default());
    let e = &r.entries[0];
    let mach = e.flight.unwrap().max_mach;
    assert!(mach > 0.9);
    assert_eq!(
        e.warnings,
        vec![GuideWarning::BeyondDragTable {
            mach,
            table_end_mach: 0.9
        }]
    );
    assert!(
        e.warnings[0]
            .describe()
            .contains(&format!("Mach {mach:.2}"))
    );
    // With a table, no constant-Cd Mach concern.
    assert!(
        !e.concerns
            .iter()
            .any(|c| matches!(c, Concern::HighMachConstantCd { .. }))
    );
}

#[test]
fn a_table_flight_against_the_reference() {
    // The digitised table (kinks at every point) flown by the engine and by the adaptive
    // reference with the same table, on a synthetic fast motor crossing every point.
    let f = read_rocket_file(&fixture("rocket_digitised.toml")).unwrap();
    let RocketDrag::Table { power_off, .. } = &f.rocket.drag else {
        panic!("a table")
    };
    let shape = power_off.shape();
    let fast = motor(
        &[(0.0, 0.0), (0.02, 900.0), (0.8, 800.0), (0.9, 0.0)],
        0.25,
        0.5,
        &[],
    );
    let mut worst: f64 = 0.0;
    for model in [Model::Curve, Model::Atmosphere] {
        let config = FlightConfig {
            drag_shape: Some(shape.clone()),
            ..FlightConfig::new(model)
        };
        let fm = FlightModel::new(&fast, &LaunchSite::default(), &config).unwrap();
        for (mass, k) in [(0.9, 1e-3), (1.3, 1.5e-3)] {
            let a = fm.apex(mass, k).unwrap();
            assert!(a.max_mach > 0.9, "{}", a.max_mach);
            let r = solve(&RefProblem::of(&fast, mass, k, 0.0, &config)).unwrap();
            worst = worst.max(rel(a.h_s, r.h_s)).max(rel(a.t_s, r.t_s));
        }
    }
    // The engine splits its steps at the table's Mach points (flight/kinks.rs), so a table with
    // a kink at every point keeps the 1e-7 of every other flight.
    assert!(worst < 1e-7, "{worst:e}");
}

#[test]
fn guide_command_table_json_csv_and_units() {
    let base = [
        "guide",
        "--dry-mass",
        "1.2kg",
        "--diameter",
        "54mm",
        "--cd",
        "0.55",
        "--mount-diameter",
        "38mm",
        "--manufacturer",
        "AeroTech",
        "--class",
        "H",
    ];
    let text = cli(&base).unwrap();
    assert!(text.contains("motors fit (of "), "{text}");
    assert!(text.contains("AeroTech H130W"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&cli(&[&base[..], &["--json"]].concat()).unwrap()).unwrap();
    let entries = json["entries"].as_array().unwrap();
    assert!(entries.len() > 10);
    // Sorted by apogee, lowest first.
    let apogees: Vec<f64> = entries
        .iter()
        .filter_map(|e| e["flight"]["apogee_m"].as_f64())
        .collect();
    assert!(apogees.windows(2).all(|w| w[0] <= w[1]));
    let csv = cli(&[&base[..], &["--csv", "--units", "imperial"]].concat()).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let row = lines.find(|l| l.contains(",H130W,")).unwrap();
    let cells: Vec<&str> = row.split(',').collect();
    let e = entries
        .iter()
        .find(|e| e["motor"]["designation"] == "H130W")
        .unwrap();
    let apogee_ft: f64 = cells[col("apogee_ft")].parse().unwrap();
    let si = e["flight"]["apogee_m"].as_f64().unwrap();
    assert!((apogee_ft * 0.3048 / si - 1.0).abs() < 1e-12);
    let lb: f64 = cells[col("liftoff_mass_lb")].parse().unwrap();
    assert!((lb * 0.453_592_37 / e["liftoff_mass_kg"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // Bad input: a rocket file with a typo, a mount no motor fits.
    let typo = cli(&[
        "guide",
        "--rocket",
        fixture("rocket_typo.toml").to_str().unwrap(),
    ]);
    assert!(
        typo.unwrap_err()
            .to_string()
            .contains("did you mean `mount_diameter`")
    );
    let none = cli(&[
        "guide",
        "--dry-mass",
        "1kg",
        "--diameter",
        "54mm",
        "--cd",
        "0.5",
        "--mount-diameter",
        "41mm",
    ]);
    assert!(
        none.unwrap_err()
            .to_string()
            .contains("no motor of the catalogue fits")
    );
    let missing = cli(&[
        "guide",
        "--dry-mass",
        "1kg",
        "--cd",
        "0.5",
        "--mount-diameter",
        "38mm",
    ]);
    assert!(
        missing
            .unwrap_err()
            .to_string()
            .contains("no body diameter: give `diameter`")
    );
}

#[test]
fn flight_command_states_the_range_and_flies_a_table() {
    let json: serde_json::Value = serde_json::from_str(
        &cli(&[
            "flight",
            "--motor",
            "J350W",
            "--mass",
            "2kg",
            "--diameter",
            "54mm",
            "--cd-table",
            fixture("drag_rasaero.csv").to_str().unwrap(),
            "--cd-uncertainty",
            "10%",
            "--mass-uncertainty",
            "100g",
            "--json",
        ])
        .unwrap(),
    )
    .unwrap();
    // The same range from the engine with the table's shape and low-Mach Cd.
    let t = read_drag_table(&fixture("drag_rasaero.csv"), None).unwrap();
    let m = catalog().find("J350W").unwrap().to_motor();
    let config = FlightConfig {
        drag_shape: Some(t.power_off.shape()),
        ..FlightConfig::default()
    };
    let model = FlightModel::new(&m, &LaunchSite::default(), &config).unwrap();
    let k = rocketgram_core::drag_parameter_kg_m(
        model.site_density_kg_m3(),
        0.054,
        t.power_off.cd_low_mach(),
    );
    assert!((json["k_site_kg_m"].as_f64().unwrap() / k - 1.0).abs() < 1e-12);
    let k = json["k_site_kg_m"].as_f64().unwrap();
    let r = guide::apex_range(&model, (1.9, 2.1), (0.9 * k, 1.1 * k))
        .unwrap()
        .unwrap();
    let got = &json["range"];
    assert_eq!(got["apogee_m"]["low"].as_f64().unwrap(), r.apogee_m.low);
    assert_eq!(got["apogee_m"]["high"].as_f64().unwrap(), r.apogee_m.high);
    assert_eq!(
        got["apex_time_s"]["method"],
        r.apex_time_s.method.to_string()
    );
    assert!(got["apogee_m"]["low"].as_f64().unwrap() < json["apex"]["h_s"].as_f64().unwrap());
}
