//! The flight engine against independent sources: the closed form, the vacuum solution, the
//! published U.S. Standard Atmosphere 1976 table, and the adaptive reference integrator of the
//! kit (`rocketgram_tests::reference`) on its rocket sets (`rocketgram_tests::cases`): synthetic
//! curves, real catalogue motors of every class A–O, light fast rockets, the `apex` bench's
//! rockets, and the fourth-order convergence of the fixed steps.

use proptest::prelude::*;
use rocketgram_core::atmosphere::StandardAtmosphere;
use rocketgram_core::closed_form;
use rocketgram_core::{
    Apex, Drag, DragShape, Error, FlightConfig, FlightModel, FlightStatus, FlightWarning, Gravity,
    GravityModel, LaunchSite, Model, Motor, Rocket, Steps, ThrustCurve,
};
use rocketgram_tests::accuracy::{rel, worst_errors};
use rocketgram_tests::cases::{self, Case};
use rocketgram_tests::catalog;
use rocketgram_tests::motors::{motor, sinking_spike, synthetic_j};
use rocketgram_tests::reference::{RefAir, RefProblem, solve};

fn model(m: &Motor, site: &LaunchSite, config: &FlightConfig) -> FlightModel {
    FlightModel::new(m, site, config).expect("valid flight model")
}

#[test]
fn fm_closed_form_matches_fixed_step_integration_of_the_same_model() {
    // With m_p = 0 and a rectangular curve the `curve` model *is* the fm model (constant
    // thrust F_avg, constant mass, constant rho and g); integrate it finely with the engine.
    let m = motor(&[(0.0, 40.0), (1.5, 40.0)], 0.0, 0.2, &[]);
    let fine = FlightConfig {
        steps: Steps {
            per_segment: 4000,
            burn_min: 0,
            coast: 4000,
        },
        ..FlightConfig::new(Model::Curve)
    };
    let site = LaunchSite::default();
    let fm = model(&m, &site, &FlightConfig::new(Model::Fm));
    let num = model(&m, &site, &fine);
    for k in [0.0, 1e-9, 1e-4, 1e-3, 0.01, 0.05] {
        for mass in [0.5, 1.0, 2.0] {
            let a = fm.apex(mass, k).unwrap();
            let b = num.apex(mass, k).unwrap();
            assert_eq!(b.t_0, 0.0);
            for (x, y, what) in [
                (a.v_b, b.v_b, "v_B"),
                (a.h_b, b.h_b, "h_B"),
                (a.h_s, b.h_s, "h_S"),
                (a.t_s, b.t_s, "t_S"),
            ] {
                assert!(rel(x, y) < 1e-9, "{what} K={k} m={mass}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn fm_closed_form_matches_adaptive_integration_with_propellant() {
    // The fm model with m_p > 0 (burn at m* = m - m_p/2, coast at m0) integrated by the
    // adaptive reference, each phase at its own constant mass.
    let (f, t_b, m_p, mass, g) = (60.0, 1.2, 0.05, 0.6, 9.80665);
    for k in [0.0, 1e-5, 2e-3, 0.02, 0.2] {
        let (v_b, h_b, t_s, h_s) = closed_form::fm_flight(mass, m_p, f * t_b, t_b, k, g).unwrap();
        let r = solve(&RefProblem {
            points: vec![(0.0, f), (t_b, f)],
            propellant_kg: 0.0,
            mass_kg: mass - 0.5 * m_p,
            k,
            site_m: 0.0,
            g0: g,
            inverse_square: false,
            air: RefAir::Constant,
            shape: None,
            coast_mass_kg: Some(mass - m_p),
        })
        .unwrap();
        for (x, y, what) in [
            (v_b, r.v_b, "v_B"),
            (h_b, r.h_b, "h_B"),
            (t_s, r.t_s, "t_S"),
            (h_s, r.h_s, "h_S"),
        ] {
            assert!(rel(x, y) < 1e-9, "{what} K={k}: {x} vs {y}");
        }
        // The sampled coast state reaches v = 0 exactly at the closed-form apex time.
        let (v_apex, dh) = closed_form::coast_state(v_b, mass - m_p, k, g, t_s - t_b);
        assert!(
            v_apex.abs() < 1e-9 * v_b && rel(h_b + dh, h_s) < 1e-12,
            "K={k}"
        );
    }
}

#[test]
fn us76_matches_the_published_table() {
    // U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), Table I, geometric altitude:
    // T [K], p [Pa], rho [kg/m^3], a [m/s]. Densities as in dissertation-digest.md §1.8.
    let table = [
        (1e3, 281.651, 8.9876e4, 1.1117, 336.43),
        (5e3, 255.676, 5.4048e4, 7.3643e-1, 320.55),
        (10e3, 223.252, 2.6500e4, 4.1351e-1, 299.53),
        (15e3, 216.650, 1.2111e4, 1.9476e-1, 295.07),
        (20e3, 216.650, 5.5293e3, 8.8910e-2, 295.07),
        (25e3, 221.552, 2.5492e3, 4.0084e-2, 298.39),
        (30e3, 226.509, 1.1970e3, 1.8410e-2, 301.71),
        (40e3, 250.350, 2.8714e2, 3.9957e-3, 317.19),
        (50e3, 270.650, 7.9779e1, 1.0269e-3, 329.80),
        (60e3, 247.021, 2.1958e1, 3.0968e-4, 315.07),
        (70e3, 219.585, 5.2209, 8.2829e-5, 297.06),
        (80e3, 198.639, 1.0524, 1.8458e-5, 282.54),
        (86e3, 186.87, 3.7338e-1, 6.958e-6, 274.10),
    ];
    let atm = StandardAtmosphere::standard();
    let s0 = atm.at(0.0);
    assert_eq!(s0.pressure_pa, 101_325.0);
    assert!(rel(s0.density_kg_m3, 1.225) < 1e-5 && rel(s0.speed_of_sound_m_s, 340.29) < 2e-5);
    for (z, t, p, rho, a) in table {
        let s = atm.at(z);
        // Above 80 km the standard's kinetic temperature carries the molecular-weight factor
        // M/M0 (0.99958 at 86 km: 0.08 K); this model keeps M constant, as the digest does, so
        // T is the molecular temperature there (p, rho and a are unaffected by that factor).
        let t_tol = if z > 80e3 { 0.1 } else { 6e-3 };
        assert!(
            (s.temperature_k - t).abs() < t_tol,
            "T at {z}: {}",
            s.temperature_k
        );
        assert!(rel(s.pressure_pa, p) < 1e-4, "p at {z}: {}", s.pressure_pa);
        assert!(
            rel(s.density_kg_m3, rho) < 1.5e-4,
            "rho at {z}: {}",
            s.density_kg_m3
        );
        assert!(
            rel(s.speed_of_sound_m_s, a) < 5e-5,
            "a at {z}: {}",
            s.speed_of_sound_m_s
        );
    }
}

#[test]
fn curve_and_atmosphere_match_the_reference_on_synthetic_curves() {
    for m in [Model::Curve, Model::Atmosphere] {
        let w = worst_errors(&cases::synthetic(), &FlightConfig::new(m)).unwrap();
        assert_eq!(w.flown, 9);
        assert!(w.below(1e-7), "{m:?}: {w}");
    }
}

/// Drag tables: the transonic test table and a digitised 17-point table whose every point is a
/// kink of `Cd(M)`, flown through them: within 1e-7 of the reference (which steps onto no kink
/// but controls its error to 1e-12), because the engine splits each step at the kinks it
/// crosses (`flight/kinks.rs`); the digitised-table set is also in the README's accuracy table.
/// Measured: transonic 5.0e-8 (`atmosphere` `h_S`), digitised set in the README.
#[test]
fn drag_table_flights_match_the_reference() {
    let cases = cases::transonic();
    for m in [Model::Curve, Model::Atmosphere] {
        let config = FlightConfig {
            drag_shape: Some(cases::transonic_shape()),
            ..FlightConfig::new(m)
        };
        let a = cases[0]
            .flight_model(&config)
            .unwrap()
            .apex(cases[0].mass_kg, cases[0].k_kg_m)
            .unwrap();
        assert!(
            a.max_mach > 1.0,
            "the case must cross the table: {}",
            a.max_mach
        );
        let w = worst_errors(&cases, &config).unwrap();
        assert!(w.below(1e-7), "{m:?}: {w}");
    }
    assert!(cases::drag_table_set().len() >= 10);
}

#[test]
fn statuses_no_liftoff_and_sinking_are_results_not_errors() {
    let j = synthetic_j();
    for m in [Model::Fm, Model::Curve, Model::Atmosphere] {
        let fm = model(&j, &LaunchSite::default(), &FlightConfig::new(m));
        // Peak 700 N < 100 kg * 9.8 N: never lifts off.
        let a = fm.apex(100.0, 0.01).unwrap();
        assert_eq!(a.status, FlightStatus::NoLiftoff);
        assert_eq!((a.h_s, a.t_s, a.v_b), (0.0, 0.0, 0.0));
    }
    // A spike lifts it, then a long sustain below weight lets it fall back while burning.
    let sink = sinking_spike();
    for m in [Model::Curve, Model::Atmosphere] {
        let fm = model(&sink, &LaunchSite::default(), &FlightConfig::new(m));
        let a = fm.apex(1.0, 1e-3).unwrap();
        assert_eq!(a.status, FlightStatus::SinksBeforeBurnout);
        assert!(a.h_s > 0.0 && a.h_s.is_finite() && a.t_s > a.t_0);
        let f = fm
            .simulate(
                &Rocket {
                    liftoff_mass_kg: 1.0,
                    drag: Drag::K(1e-3),
                },
                false,
            )
            .unwrap();
        assert_eq!(f.ideal_delay_s, 0.0);
        assert_eq!(f.nearest_delay_s, None);
    }
}

#[test]
fn liftoff_time_is_the_root_of_thrust_equals_weight() {
    // F = 60 t on the first segment, m(t) = m - m_p I(t)/I_tot with I = 30 t^2:
    // 60 t = g (m - c 30 t^2) is a quadratic; compare with its root.
    let m = motor(
        &[(0.0, 0.0), (1.0, 60.0), (2.0, 60.0), (2.5, 0.0)],
        0.02,
        0.05,
        &[],
    );
    let (mass, g) = (2.0, 9.80665);
    let c = 0.02 / m.curve.total_impulse_ns();
    let (a, b, cc) = (g * c * 30.0, 60.0, -g * mass);
    let t0 = -2.0 * cc / (b + (b * b - 4.0 * a * cc).sqrt());
    let apex = model(&m, &LaunchSite::default(), &FlightConfig::new(Model::Curve))
        .apex(mass, 1e-3)
        .unwrap();
    assert!((apex.t_0 - t0).abs() < 1e-14, "{} vs {t0}", apex.t_0);
}

#[test]
fn invalid_inputs_are_typed_errors_naming_the_parameter() {
    let j = synthetic_j();
    let site = LaunchSite::default();
    let fm = model(&j, &site, &FlightConfig::new(Model::Curve));
    let name = |e: Error| match e {
        Error::OutOfRange { name, .. } => name.to_owned(),
        Error::LiftoffMassBelowMotor { .. } => "liftoff mass below motor".to_owned(),
        Error::InvalidDragTable { index, .. } => format!("drag table {index}"),
        Error::InvalidConfig { parameter, .. } => parameter.to_owned(),
        other => format!("{other:?}"),
    };
    assert_eq!(name(fm.apex(-1.0, 0.0).unwrap_err()), "liftoff mass");
    assert_eq!(name(fm.apex(f64::NAN, 0.0).unwrap_err()), "liftoff mass");
    assert_eq!(
        name(fm.apex(0.5, 0.0).unwrap_err()),
        "liftoff mass below motor"
    );
    assert_eq!(name(fm.apex(1.0, -1e-3).unwrap_err()), "K");
    assert_eq!(name(fm.apex(1.0, f64::INFINITY).unwrap_err()), "K");
    let body = |d: f64, cd: f64| Drag::Body { diameter_m: d, cd };
    assert_eq!(name(fm.k_site(&body(-0.1, 0.5)).unwrap_err()), "diameter");
    assert_eq!(name(fm.k_site(&body(0.1, f64::NAN)).unwrap_err()), "Cd");
    let steps = FlightConfig {
        steps: Steps {
            per_segment: 0,
            ..Steps::default()
        },
        ..FlightConfig::new(Model::Curve)
    };
    assert_eq!(
        name(FlightModel::new(&j, &site, &steps).unwrap_err()),
        "steps per segment"
    );
    let unsorted = DragShape::new(&[(0.0, 1.0), (0.8, 1.2), (0.5, 1.1)]).unwrap_err();
    assert_eq!(name(unsorted.clone()), "drag table 2");
    assert!(unsorted.to_string().contains("sorted"));
    let fm_inv = FlightConfig {
        gravity: Gravity::new(GravityModel::InverseSquare, 9.80665).unwrap(),
        ..FlightConfig::new(Model::Fm)
    };
    assert_eq!(
        name(FlightModel::new(&j, &site, &fm_inv).unwrap_err()),
        "gravity"
    );
    let msg = fm.apex(0.5, 0.0).unwrap_err().to_string();
    assert!(msg.contains("0.5") && msg.contains("0.651"), "{msg}");
}

#[test]
fn k_from_body_uses_the_site_density() {
    let j = synthetic_j();
    let area = std::f64::consts::PI * 0.05 * 0.05 / 4.0;
    let drag = Drag::Body {
        diameter_m: 0.05,
        cd: 0.6,
    };
    let sea = model(&j, &LaunchSite::default(), &FlightConfig::new(Model::Curve));
    assert!(rel(sea.k_site(&drag).unwrap(), 1.225 * area * 0.6) < 1e-5);
    let high = LaunchSite {
        altitude_m: 1500.0,
        temperature_offset_k: 0.0,
    };
    let rho_1500 = StandardAtmosphere::standard().density(1500.0);
    let hi = model(&j, &high, &FlightConfig::new(Model::Curve));
    assert!(rel(hi.k_site(&drag).unwrap(), rho_1500 * area * 0.6) < 1e-14);
    let set = FlightConfig {
        density_kg_m3: Some(1.0),
        ..FlightConfig::new(Model::Curve)
    };
    assert!(rel(model(&j, &high, &set).k_site(&drag).unwrap(), area * 0.6) < 1e-14);
}

#[test]
fn simulate_reports_delay_warnings_and_a_consistent_trajectory() {
    let j = synthetic_j();
    let fm = model(
        &j,
        &LaunchSite::default(),
        &FlightConfig::new(Model::Atmosphere),
    );
    let rocket = Rocket {
        liftoff_mass_kg: 3.0,
        drag: Drag::Body {
            diameter_m: 0.075,
            cd: 0.6,
        },
    };
    let f = fm.simulate(&rocket, true).unwrap();
    let a = f.apex;
    assert_eq!(a.status, FlightStatus::Apex);
    assert!(a.h_s > a.h_b && a.t_s > a.t_b);
    assert!((f.ideal_delay_s - (a.t_s - a.t_b)).abs() < 1e-15);
    let nearest = j.delays.nearest(f.ideal_delay_s).unwrap();
    assert_eq!(f.nearest_delay_s, Some(nearest));
    assert_eq!(f.delay_error_s, Some(nearest - f.ideal_delay_s));
    // F_avg/(m g) = 349/(3 * 9.8) > 5: no thrust-to-weight warning; Mach below 0.8.
    assert!(
        rel(
            a.thrust_to_weight,
            j.curve.average_thrust_n() / (3.0 * 9.80665)
        ) < 1e-14
    );
    assert!(a.max_mach < 0.8 && a.max_mach > 0.3, "{}", a.max_mach);
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    let tr = &f.trajectory;
    assert_eq!((tr[0].time_s, tr[0].h_m, tr[0].mass_kg), (0.0, 0.0, 3.0));
    assert!(tr.windows(2).all(|w| w[1].time_s > w[0].time_s));
    let last = tr[tr.len() - 1];
    assert!((last.time_s - a.t_s).abs() < 1e-12 && rel(last.h_m, a.h_s) < 1e-12);
    assert!(last.v_m_s.abs() < 1e-8 && rel(last.mass_kg, 3.0 - j.propellant_mass_kg) < 1e-14);
    assert!(
        rel(
            last.a_m_s2,
            -9.80665 * (6_356_766.0f64 / (6_356_766.0 + a.h_s)).powi(2)
        ) < 1e-6
    );
    let vmax = tr.iter().map(|s| s.v_m_s).fold(0.0, f64::max);
    assert_eq!(vmax, a.max_velocity_m_s);
    // Without the trajectory the numbers are identical.
    assert_eq!(fm.simulate(&rocket, false).unwrap().apex, a);

    // A light rocket: thrust-to-weight fine but Mach above 0.8 with constant c_w; a heavy
    // one: thrust-to-weight below 5.
    let light = fm
        .simulate(
            &Rocket {
                liftoff_mass_kg: 0.7,
                drag: Drag::K(1e-4),
            },
            false,
        )
        .unwrap();
    assert!(
        matches!(light.warnings[..], [FlightWarning::HighMachConstantDrag { mach }] if mach > 0.8)
    );
    let heavy = fm
        .simulate(
            &Rocket {
                liftoff_mass_kg: 9.0,
                drag: Drag::K(1e-3),
            },
            false,
        )
        .unwrap();
    assert!(
        matches!(heavy.warnings[..], [FlightWarning::LowThrustToWeight { ratio }] if ratio < 5.0)
    );
    // The fm trajectory ends at its closed-form apex too.
    let fm0 = model(&j, &LaunchSite::default(), &FlightConfig::new(Model::Fm));
    let f = fm0.simulate(&rocket, true).unwrap();
    let last = f.trajectory[f.trajectory.len() - 1];
    assert!(rel(last.h_m, f.apex.h_s) < 1e-9 && last.v_m_s.abs() < 1e-9);
}

#[test]
fn temperature_offset_changes_only_the_atmosphere_model() {
    let j = synthetic_j();
    let warm = LaunchSite {
        altitude_m: 0.0,
        temperature_offset_k: 20.0,
    };
    let std = LaunchSite::default();
    let c1 = model(&j, &std, &FlightConfig::new(Model::Curve))
        .apex(2.0, 5e-3)
        .unwrap();
    let c2 = model(&j, &warm, &FlightConfig::new(Model::Curve))
        .apex(2.0, 5e-3)
        .unwrap();
    // Only the site's speed of sound (hence the Mach number) changes: a ~ sqrt(T).
    assert_eq!(
        Apex {
            max_mach: 0.0,
            ..c1
        },
        Apex {
            max_mach: 0.0,
            ..c2
        }
    );
    assert!(rel(c1.max_mach / c2.max_mach, (308.15f64 / 288.15).sqrt()) < 1e-12);
    // Same K at the site: warmer air thins out more slowly with height, so more drag aloft.
    let a1 = model(&j, &std, &FlightConfig::new(Model::Atmosphere))
        .apex(2.0, 5e-3)
        .unwrap();
    let a2 = model(&j, &warm, &FlightConfig::new(Model::Atmosphere))
        .apex(2.0, 5e-3)
        .unwrap();
    assert!(a2.h_s < a1.h_s, "{} vs {}", a2.h_s, a1.h_s);
}

/// Random piecewise-linear curves: a start at 0, 2..12 points, thrust 5..200 N.
fn arb_curve() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((0.02f64..0.6, 5.0f64..200.0), 2..12).prop_map(|pts| {
        let mut t = 0.0;
        let mut out = vec![(0.0, 0.0)];
        for (dt, f) in pts {
            t += dt;
            out.push((t, f));
        }
        out.push((t + 0.05, 0.0));
        out
    })
}

/// The exact vacuum flight of a curve with no propellant mass: `v(t) = (I(t) - I(t_0))/m -
/// g (t - t_0)` and `h` its integral (Simpson is exact on the cubic pieces), then the
/// parabola of the coast.
fn vacuum_apex(curve: &ThrustCurve, mass: f64, t0: f64, g: f64) -> (f64, f64) {
    let i0 = curve.impulse_at(t0);
    let v = |t: f64| (curve.impulse_at(t) - i0) / mass - g * (t - t0);
    let mut knots: Vec<f64> = curve
        .times_s()
        .iter()
        .copied()
        .filter(|&t| t > t0)
        .collect();
    knots.insert(0, t0);
    let h_b: f64 = knots
        .windows(2)
        .map(|w| (w[1] - w[0]) / 6.0 * (v(w[0]) + 4.0 * v(0.5 * (w[0] + w[1])) + v(w[1])))
        .sum();
    let v_b = v(curve.burn_time_s());
    (curve.burn_time_s() + v_b / g, h_b + v_b * v_b / (2.0 * g))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn k_zero_equals_the_vacuum_solution(points in arb_curve(), ttw in 1.5f64..20.0) {
        let m = motor(&points, 0.0, 0.01, &[]);
        let g = 9.80665;
        let mass = (m.curve.peak_thrust_n() / (ttw * g)).max(0.02);
        let fm = model(&m, &LaunchSite::default(), &FlightConfig::new(Model::Curve));
        let a = fm.apex(mass, 0.0).unwrap();
        prop_assume!(a.status == FlightStatus::Apex);
        let (t_s, h_s) = vacuum_apex(&m.curve, mass, a.t_0, g);
        prop_assert!(rel(a.h_s, h_s) < 1e-10, "h_S {} vs {}", a.h_s, h_s);
        prop_assert!(rel(a.t_s, t_s) < 1e-10, "t_S {} vs {}", a.t_s, t_s);
        // The fm model at K = 0 is the vacuum closed form of its constant thrust.
        let fm0 = model(&m, &LaunchSite::default(), &FlightConfig::new(Model::Fm));
        let b = fm0.apex(mass, 0.0).unwrap();
        if b.status == FlightStatus::Apex {
            let b2 = m.curve.average_thrust_n() / mass - g;
            let t_b = m.curve.burn_time_s();
            let v_b = b2 * t_b;
            prop_assert!(rel(b.h_s, 0.5 * b2 * t_b * t_b + v_b * v_b / (2.0 * g)) < 1e-13);
        }
    }

    #[test]
    fn apex_falls_as_k_grows_and_is_repeatable(
        points in arb_curve(),
        ttw in 3.0f64..20.0,
        prop_frac in 0.0f64..0.5,
        k1 in 0.0f64..0.01,
        dk in 1e-5f64..0.01,
        atm in any::<bool>(),
    ) {
        let curve = ThrustCurve::new(&points).unwrap();
        let loaded = 0.1 * curve.total_impulse_ns() / 100.0 + 0.01;
        let m = motor(&points, prop_frac * loaded, loaded, &[]);
        let mass = (curve.average_thrust_n() / (ttw * 9.80665)).max(loaded * 1.1);
        let config = FlightConfig::new(if atm { Model::Atmosphere } else { Model::Curve });
        let fm = model(&m, &LaunchSite::default(), &config);
        let a = fm.apex(mass, k1).unwrap();
        let b = fm.apex(mass, k1 + dk).unwrap();
        prop_assume!(a.status == FlightStatus::Apex && b.status == FlightStatus::Apex);
        prop_assert!(b.h_s < a.h_s, "h_S {} !< {}", b.h_s, a.h_s);
        prop_assert!(b.t_s < a.t_s, "t_S {} !< {}", b.t_s, a.t_s);
        prop_assert!(a.h_s > a.h_b && a.t_s > a.t_b);
        prop_assert_eq!(fm.apex(mass, k1).unwrap(), a);
        prop_assert_eq!(model(&m, &LaunchSite::default(), &config).apex(mass, k1).unwrap(), a);
    }
}

/// The class set (`rocketgram_tests::cases::class_set`: 120 rockets on 60 catalogue motors of
/// classes A–O), the set the default steps were chosen on.
#[test]
fn curve_and_atmosphere_match_the_reference_on_catalogue_motors_a_to_o() {
    let cases = cases::class_set();
    assert_eq!(cases.len(), 120);
    for m in [Model::Curve, Model::Atmosphere] {
        let w = worst_errors(&cases, &FlightConfig::new(m)).unwrap();
        assert!(w.below(1e-7), "{m:?}: {w}");
    }
}

/// Markers around the accuracy table in `README.md`.
const TABLE_BEGIN: &str =
    "<!-- accuracy-table: written by the test readme_accuracy_table_is_measured -->";
const TABLE_END: &str = "<!-- accuracy-table end -->";

/// Every constant-`Cd` flight a chart can contain is within 1e-7 of the adaptive reference in
/// `h_S` and `t_S`, on both gravity models and sites at 0 and 1400 m, and so are flights with
/// a digitised `Cd(M)` table; the README's accuracy table is this test's measurement: the
/// synthetic set, the class set (120 rockets on 60 catalogue motors of classes A–O), the light
/// set (Mach 2–4.5, apexes to 31 km), the chart-corner set (the lightest, least draggy rockets
/// of the charts of classes G–O, and a sounding motor: Mach 1.2–5, apexes to 80 km) and the
/// drag-table set. On a mismatch the message holds the table to paste.
#[test]
fn readme_accuracy_table_is_measured() {
    let config = |model: Model, gravity: GravityModel| {
        let mut c = FlightConfig::new(model);
        c.gravity.model = gravity;
        c
    };
    let (curve, atmosphere) = (
        config(Model::Curve, GravityModel::Constant),
        config(Model::Atmosphere, GravityModel::InverseSquare),
    );
    let atmosphere_constant_g = config(Model::Atmosphere, GravityModel::Constant);
    let with_table = |c: &FlightConfig| FlightConfig {
        drag_shape: Some(cases::digitised_drag_table()),
        ..c.clone()
    };
    let (curve_table, atmosphere_table) = (with_table(&curve), with_table(&atmosphere));
    let sets: [(&str, Vec<Case>, Vec<&FlightConfig>); 5] = [
        ("synthetic", cases::synthetic(), vec![&curve, &atmosphere]),
        (
            "class set, A–O",
            cases::class_set(),
            vec![&curve, &atmosphere, &atmosphere_constant_g],
        ),
        (
            "light set, Mach 2–4.5",
            cases::light_set(),
            vec![&atmosphere, &atmosphere_constant_g],
        ),
        (
            "chart corners, Mach 1.2–5",
            cases::chart_corner_set(),
            vec![&curve, &atmosphere, &atmosphere_constant_g],
        ),
        (
            "17-point Cd(Mach) table, Mach 0.9–4",
            cases::drag_table_set(),
            vec![&curve_table, &atmosphere_table],
        ),
    ];
    let mut table = String::from(
        "| set | model | gravity | flights | worst h_S | median h_S | worst t_S | median t_S |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for (name, cases, configs) in &sets {
        for c in configs {
            let w = worst_errors(cases, c).unwrap();
            assert!(
                w.below(1e-7),
                "{name}, {} / {}: {w}",
                c.model,
                c.gravity.model
            );
            table += &format!(
                "| {name} | {} | {} | {} | {:.1e} | {:.1e} | {:.1e} | {:.1e} |\n",
                c.model, c.gravity.model, w.flown, w.h_s, w.h_s_median, w.t_s, w.t_s_median
            );
        }
    }
    let readme = std::fs::read_to_string(crate::repo_root().join("README.md")).unwrap();
    let shown = readme
        .split_once(TABLE_BEGIN)
        .and_then(|(_, rest)| rest.split_once(TABLE_END))
        .map(|(t, _)| t.trim());
    assert_eq!(
        shown,
        Some(table.trim()),
        "README.md's accuracy table differs from the measurement; the measured table:\n{TABLE_BEGIN}\n{table}{TABLE_END}"
    );
}

/// The rockets the `apex` bench times (`rocketgram_tests::cases::apex_cases`: the typical
/// rocket of AeroTech G339N, J350W and K185W under each model), each flown by the very flight
/// model the bench calls: `curve` and `atmosphere` within 1e-7 of the adaptive reference in
/// `h_S` and `t_S`, `fm` within 1e-11 of the reference's integration of the same
/// constant-thrust, constant-mass problem (`RefProblem::fm`), also in `v_B` and `h_B`.
/// Measured worst: 7.8e-9 (`curve`), 9.5e-9 (`atmosphere`), 1.5e-13 (`fm`).
#[test]
fn apex_bench_rockets_match_the_reference() {
    let all = cases::apex_cases(catalog::shared()).unwrap();
    assert_eq!(all.len(), 9);
    let mut worst = [0.0f64; 3];
    for c in &all {
        let a = c.flight_model.apex(c.case.mass_kg, c.case.k_kg_m).unwrap();
        let r = solve(&c.case.reference(&FlightConfig::new(c.model))).unwrap();
        assert_eq!(a.status, FlightStatus::Apex, "{}", c.case);
        let mut pairs = vec![(a.h_s, r.h_s, "h_S"), (a.t_s, r.t_s, "t_S")];
        let bound = if c.model == Model::Fm {
            pairs.extend([(a.v_b, r.v_b, "v_B"), (a.h_b, r.h_b, "h_B")]);
            1e-11
        } else {
            1e-7
        };
        for (x, y, what) in pairs {
            assert!(
                rel(x, y) < bound,
                "{:?} {}: {what} {x} vs {y}",
                c.model,
                c.case
            );
            let slot = &mut worst[cases::APEX_MODELS
                .iter()
                .position(|&m| m == c.model)
                .unwrap()];
            *slot = slot.max(rel(x, y));
        }
    }
    eprintln!(
        "apex bench rockets: worst fm {:.1e}, curve {:.1e}, atmosphere {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

/// RK4's fourth order, against the adaptive reference: on the convergence set
/// (`cases::convergence_set`, 8 synthetic rockets), each doubling of every step count from 2 to
/// 4 and from 4 to 8 times `ORDER_BASE` ((4, 0, 40) to (16, 0, 160) steps per segment, over the
/// burn and in the coast) divides the error by `2^p` with `p` between 3.8 and 4.2 (a
/// third-order method gives 8, a fifth-order one 32): in `h_S` under `curve` and `atmosphere`,
/// in `t_S` under `curve`. Measured: `p` 3.98 to 4.04, errors at 8 times from 2.6e-11 up.
///
/// Under `atmosphere` the `t_S` error has a further part that does not follow the fourth
/// order, about 1e-9, shrinking roughly as the step (the same with a flat drag shape, whose
/// stages take the exact air, so it is not the linearised air; `h_S` is clean). Its order is
/// therefore not asserted, only its size: what the fourth order leaves, `e(2f) - e(f)/16`,
/// stays below 5e-9 (measured up to 1.4e-9).
#[test]
fn fixed_steps_converge_at_fourth_order() {
    use rocketgram_tests::accuracy::{
        ORDER_BASE, ORDER_FACTORS, references, scaled, signed_errors, with_steps,
    };
    let (lo, hi) = (2f64.powf(3.8), 2f64.powf(4.2));
    let (mut least, mut most, mut rest_max, mut finest_min) =
        (f64::INFINITY, 0.0f64, 0.0f64, 1.0f64);
    let cases = cases::convergence_set();
    assert_eq!(cases.len(), 8);
    for model in [Model::Curve, Model::Atmosphere] {
        let refs = references(&cases, &FlightConfig::new(model));
        for (case, r) in cases.iter().zip(&refs) {
            let errors: Vec<(f64, f64)> = ORDER_FACTORS
                .iter()
                .map(|&f| {
                    signed_errors(case, r.as_ref(), &with_steps(model, scaled(ORDER_BASE, f)))
                })
                .collect::<Result<_, _>>()
                .unwrap();
            for (w, f) in errors.windows(2).zip(ORDER_FACTORS) {
                let ratio_h = w[0].0 / w[1].0;
                (least, most) = (least.min(ratio_h), most.max(ratio_h));
                assert!(
                    (lo..=hi).contains(&ratio_h),
                    "{model:?} {case}: h_S error {:e} at {f}x, {:e} at {}x: ratio {ratio_h}",
                    w[0].0,
                    w[1].0,
                    2 * f
                );
                if model == Model::Curve {
                    let ratio_t = w[0].1 / w[1].1;
                    (least, most) = (least.min(ratio_t), most.max(ratio_t));
                    assert!(
                        (lo..=hi).contains(&ratio_t),
                        "{model:?} {case}: t_S error {:e} at {f}x, {:e} at {}x: ratio {ratio_t}",
                        w[0].1,
                        w[1].1,
                        2 * f
                    );
                }
            }
            if model == Model::Atmosphere {
                for (w, f) in errors.windows(2).zip(ORDER_FACTORS) {
                    let rest = w[1].1 - w[0].1 / 16.0;
                    rest_max = rest_max.max(rest.abs());
                    assert!(
                        rest.abs() < 5e-9,
                        "{case}: t_S error {:e} at {f}x, {:e} at {}x",
                        w[0].1,
                        w[1].1,
                        2 * f
                    );
                }
            }
            let finest = errors[errors.len() - 1];
            assert!(finest.0.abs() > 1e-11, "{model:?} {case}: {finest:?}");
            finest_min = finest_min.min(finest.0.abs());
            if model == Model::Curve {
                finest_min = finest_min.min(finest.1.abs());
            }
        }
    }
    eprintln!(
        "order: ratios {least:.1} to {most:.1} (p {:.2} to {:.2}), smallest checked error at \
         8x {finest_min:.1e}; atmosphere t_S beyond fourth order up to {rest_max:.1e}",
        least.log2(),
        most.log2()
    );
}

#[test]
fn drag_too_strong_for_the_fixed_step_is_an_error_not_a_number() {
    // K = 20 kg/m on a 0.7 kg rocket (a parachute, not a rocket): explicit RK4 at the default
    // steps is unstable there. Without the guard the atmosphere model returned a 644 m "apex"
    // after 0.03 s; now every model says why, and more steps make it work again.
    let m = synthetic_j();
    for model_level in [Model::Curve, Model::Atmosphere] {
        let config = FlightConfig::new(model_level);
        let fm = model(&m, &LaunchSite::default(), &config);
        match fm.apex(0.7, 20.0) {
            Err(rocketgram_core::Error::TooStiff {
                stiffness, limit, ..
            }) => {
                assert!(stiffness > limit);
            }
            other => panic!("{model_level:?}: expected TooStiff, got {other:?}"),
        }
        let mut fine = config.clone();
        fine.steps.burn_min *= 20;
        fine.steps.per_segment *= 20;
        let apex = model(&m, &LaunchSite::default(), &fine)
            .apex(0.7, 20.0)
            .unwrap();
        // Terminal-velocity bound: under thrust F the speed never exceeds sqrt(2 F_max / K).
        let f_max = m.curve.peak_thrust_n();
        assert!(apex.max_velocity_m_s <= (2.0 * f_max / 20.0).sqrt());
        assert!(apex.h_s < apex.t_s * (2.0 * f_max / 20.0).sqrt());
    }
}

/// The burn's maximum Mach number (evaluated lazily, skipping nodes dominated by a faster and
/// higher one below the tropopause) against the Mach number of every recorded burn node,
/// each evaluated exactly: subsonic and supersonic burns, from sea level and from a site whose
/// burn crosses the tropopause, in both integrated models.
#[test]
fn max_mach_is_the_largest_mach_number_of_the_burn_nodes() {
    let fast = motor(
        &[
            (0.0, 0.0),
            (0.02, 900.0),
            (0.8, 700.0),
            (2.5, 150.0),
            (2.6, 0.0),
        ],
        0.6,
        0.9,
        &[],
    );
    let mut crossed = false;
    for (m, mass, k) in [
        (synthetic_j(), 3.0, 4e-3),
        (fast.clone(), 1.2, 1e-3),
        (fast, 1.6, 6e-3),
    ] {
        for altitude_m in [0.0, 10_500.0] {
            let site = LaunchSite {
                altitude_m,
                temperature_offset_k: 0.0,
            };
            for config in [Model::Curve, Model::Atmosphere].map(FlightConfig::new) {
                let fm = model(&m, &site, &config);
                let area_cw = k / fm.site_density_kg_m3();
                let rocket = Rocket {
                    liftoff_mass_kg: mass,
                    drag: Drag::Body {
                        diameter_m: (4.0 * area_cw / std::f64::consts::PI).sqrt(),
                        cd: 1.0,
                    },
                };
                let f = fm.simulate(&rocket, true).unwrap();
                assert_eq!(f.apex.status, FlightStatus::Apex);
                let burn = f.trajectory.iter().filter(|s| s.time_s <= f.apex.t_b);
                let exact = burn.clone().map(|s| s.mach).fold(0.0, f64::max);
                let top = burn.map(|s| s.h_m).fold(0.0, f64::max);
                crossed |= altitude_m + top > 11_100.0;
                assert!(exact > 0.2, "{exact}");
                assert!(
                    rel(f.apex.max_mach, exact) < 1e-12,
                    "{:?} at {altitude_m} m: {} vs {exact}",
                    config.model,
                    f.apex.max_mach
                );
            }
        }
    }
    assert!(crossed, "some burn must cross the tropopause");
}

/// Every bit of an apex result (`==` would let `0.0 == -0.0` pass).
fn apex_bits(r: &Result<Apex, Error>) -> Result<[u64; 9], Error> {
    r.clone().map(|a| {
        [
            a.t_0,
            a.t_b,
            a.h_b,
            a.v_b,
            a.t_s,
            a.h_s,
            a.max_velocity_m_s,
            a.max_mach,
            a.thrust_to_weight,
        ]
        .map(f64::to_bits)
    })
}

/// The motors and configurations of the lane tests: J350W, N1975W (whose light rockets coast
/// across the layer boundaries at 11 and 20 km) and the sinking spike motor, in every model,
/// with inverse-square gravity in `curve`, and with a drag shape, at 1400 m and 5 K above the
/// standard day; each with its mass range, from 1.2 times the motor's own to past the
/// peak-thrust liftoff limit, and 16 values of `K` from 1e-5 to 50 kg/m.
fn lane_test_models() -> Vec<(FlightModel, (f64, f64), Vec<f64>)> {
    let cat = catalog::shared();
    let j350 = cat
        .find("J350W")
        .expect("J350W in the catalogue")
        .to_motor();
    let n1975 = cat
        .find("N1975W")
        .expect("N1975W in the catalogue")
        .to_motor();
    let sink = sinking_spike();
    let shape = DragShape::new(&[(0.0, 1.0), (0.8, 1.1), (1.2, 1.6), (3.0, 1.2)])
        .expect("a valid drag shape");
    let mut configs: Vec<FlightConfig> = [Model::Fm, Model::Curve, Model::Atmosphere]
        .map(FlightConfig::new)
        .to_vec();
    let mut inverse_square_curve = FlightConfig::new(Model::Curve);
    inverse_square_curve.gravity.model = GravityModel::InverseSquare;
    configs.push(inverse_square_curve);
    let mut shaped = FlightConfig::new(Model::Atmosphere);
    shaped.drag_shape = Some(shape);
    configs.push(shaped);
    let site = LaunchSite {
        altitude_m: 1400.0,
        temperature_offset_k: 5.0,
    };
    let ks: Vec<f64> = (0..16)
        .map(|j| 1e-5 * 5e6f64.powf(f64::from(j) / 15.0))
        .collect();
    let mut out = Vec::new();
    for motor in [&j350, &n1975, &sink] {
        for config in &configs {
            let masses = (
                1.2 * motor.loaded_mass_kg,
                1.05 * motor.curve.peak_thrust_n() / 9.80665,
            );
            out.push((model(motor, &site, config), masses, ks.clone()));
        }
    }
    out
}

/// The lockstep lanes of `apex_lanes` (one mass, four `K`) against one `apex` call per
/// `(m, K)`, over [`lane_test_models`]: 24 masses from the motor's own up to past the
/// peak-thrust liftoff limit (no liftoff, sinking back), the top `K` too stiff. Each lane's
/// result must be bit-identical, errors included, and each kind of outcome must occur.
#[test]
fn lockstep_lanes_are_bit_identical_to_single_apex_calls() {
    let site_altitude_m = 1400.0;
    let (mut apexes, mut grounded, mut sinking, mut stiff, mut above_20_km) = (0, 0, 0, 0, 0);
    for (fm, (m_lo, m_hi), ks) in lane_test_models() {
        {
            for i in 0..24 {
                let m = m_lo + (m_hi - m_lo) * f64::from(i) / 23.0;
                for chunk in ks.chunks(4) {
                    let lanes: [f64; 4] = chunk.try_into().unwrap();
                    let got = fm.apex_lanes(m, lanes);
                    let odd = fm.apex_lanes(m, [lanes[0], lanes[1], lanes[2]]);
                    for (l, &k) in lanes.iter().enumerate() {
                        let want = fm.apex(m, k);
                        assert_eq!(
                            apex_bits(&got[l]),
                            apex_bits(&want),
                            "{:?} m {m} K {k}",
                            fm.model()
                        );
                        if l < 3 {
                            assert_eq!(apex_bits(&odd[l]), apex_bits(&want));
                        }
                        match want {
                            Ok(a) if a.status == FlightStatus::Apex => {
                                apexes += 1;
                                if a.h_s + site_altitude_m > 21e3 {
                                    above_20_km += 1;
                                }
                            }
                            Ok(a) if a.status == FlightStatus::NoLiftoff => grounded += 1,
                            Ok(_) => sinking += 1,
                            Err(Error::TooStiff { .. }) => stiff += 1,
                            Err(e) => panic!("unexpected error {e}"),
                        }
                    }
                }
            }
        }
    }
    assert!(
        apexes > 0 && grounded > 0 && sinking > 0 && stiff > 0 && above_20_km > 0,
        "apex {apexes}, no liftoff {grounded}, sinking {sinking}, too stiff {stiff}, \
         above 20 km {above_20_km}"
    );
}

/// Lanes of different masses (`apex_lanes_of`) against one `apex` call per `(m, K)`, on the
/// motors and models of the test above: each chunk of four lanes takes masses spread over the
/// whole range (light rockets that lift off on the first thrust segment next to heavy ones
/// that lift off later or not at all, so lanes fly in lockstep or alone) and four different
/// `K`; also lanes of two neighbouring masses. Each lane's result must be bit-identical,
/// errors included, and both lanes that fly and lanes that do not must occur in one chunk.
#[test]
fn lanes_of_different_masses_are_bit_identical_to_single_apex_calls() {
    let (mut mixed_chunks, mut checked) = (0, 0);
    for (fm, (m_lo, m_hi), ks) in lane_test_models() {
        let mass = |x: f64| m_lo + (m_hi - m_lo) * x;
        for i in 0..24_u32 {
            let x = f64::from(i) / 23.0;
            let spread = [x, (x + 0.37) % 1.0, (x + 0.61) % 1.0, (x + 0.83) % 1.0].map(mass);
            let near = [x, x, x + 1e-3, x + 2e-3].map(|x| mass(x.min(1.0)));
            for masses in [spread, near] {
                for chunk in ks.chunks(4) {
                    let lanes: [f64; 4] = chunk.try_into().unwrap();
                    let got = fm.apex_lanes_of(masses, lanes);
                    let mut flies = [false; 4];
                    for l in 0..4 {
                        let want = fm.apex(masses[l], lanes[l]);
                        flies[l] = matches!(&want, Ok(a) if a.status == FlightStatus::Apex);
                        assert_eq!(
                            apex_bits(&got[l]),
                            apex_bits(&want),
                            "{:?} m {} K {}",
                            fm.model(),
                            masses[l],
                            lanes[l]
                        );
                        checked += 1;
                    }
                    mixed_chunks += usize::from(flies.contains(&true) && flies.contains(&false));
                }
            }
        }
    }
    assert!(
        checked > 10_000 && mixed_chunks > 100,
        "{checked} lanes, {mixed_chunks} mixed chunks"
    );
}

/// `FlightModel::apexes` (the batch behind Python's `rocketgram.flights`) equals one
/// `FlightModel::apex` call per rocket, bit for bit and in the caller's order: a shuffled batch
/// of J350W rockets in which some masses repeat (runs of 1 to 9 equal masses) and others are
/// unique, flown in lanes of four neighbouring masses and a short remainder, errors included (a
/// mass below the loaded motor, a negative `K`); mismatched lengths are an error naming `k`.
#[test]
fn batch_apexes_equal_single_calls() {
    let cat = catalog::shared();
    let j350 = cat.find("J350W").unwrap().to_motor();
    let fm = model(
        &j350,
        &LaunchSite::default(),
        &FlightConfig::new(Model::Atmosphere),
    );
    let (mut masses, mut ks) = (Vec::new(), Vec::new());
    for run in 1..=9_u32 {
        let m = 1.5 + 0.37 * f64::from(run);
        for j in 0..run {
            masses.push(m);
            ks.push(1e-4 * (1.0 + f64::from(j)));
        }
    }
    for j in 0..7_u32 {
        masses.push(2.0 + 0.11 * f64::from(j));
        ks.push(3e-3 / (1.0 + f64::from(j)));
    }
    masses.extend([0.1, 3.0]);
    ks.extend([1e-3, -1.0]);
    // A fixed shuffle (multiplicative stride), so equal masses are not adjacent in the input.
    let n = masses.len();
    let order: Vec<usize> = (0..n).map(|i| (i * 37) % n).collect();
    let mut seen = order.clone();
    seen.sort_unstable();
    assert!(seen.into_iter().eq(0..n), "the stride is coprime to {n}");
    let masses: Vec<f64> = order.iter().map(|&i| masses[i]).collect();
    let ks: Vec<f64> = order.iter().map(|&i| ks[i]).collect();
    let got = fm.apexes(&masses, &ks).unwrap();
    assert_eq!(got.len(), n);
    let mut errors = 0;
    for ((r, &m), &k) in got.iter().zip(&masses).zip(&ks) {
        let want = fm.apex(m, k);
        errors += usize::from(want.is_err());
        assert_eq!(apex_bits(r), apex_bits(&want), "m {m} K {k}");
    }
    assert_eq!(errors, 2);
    let err = fm.apexes(&masses, &ks[1..]).unwrap_err();
    assert!(
        matches!(err, Error::InvalidConfig { parameter: "k", .. }),
        "{err}"
    );
}
