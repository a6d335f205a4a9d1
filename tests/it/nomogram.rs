//! Nomograms on real catalogue motors, checked against the true surface (the flight engine at
//! each point): every support point on its level, every spline within 1e-3 of it at the segment
//! midpoints, best masses at a true maximum, delay lines at their coast time, deterministic
//! results whatever the thread count; and the problems the `surface` and `nomogram` benches
//! time (`rocketgram_tests::cases`), against single apex calls and the adaptive reference.
#![allow(clippy::unwrap_used)]

use rocketgram_core::nomogram::{
    DEFAULT_GRID_POINTS, FLAG_HIGH_MACH, FLAG_LOW_THRUST_TO_WEIGHT, FLAG_NO_LIFTOFF, LevelLine,
    MAX_CREDIBLE_MACH, MIN_THRUST_TO_WEIGHT, Nomogram, NomogramOptions, Quantity, nomogram,
    surfaces,
};
use rocketgram_core::{
    FlightConfig, FlightModel, FlightStatus, ImpulseClass, LaunchSite, Model, Motor,
};
use rocketgram_io::catalog::{Catalog, Filter};
use rocketgram_tests::accuracy::{check, rel};
use rocketgram_tests::cases::{self, Case};
use rocketgram_tests::catalog;
use rocketgram_tests::reference::solve;

fn model(m: &Motor) -> FlightModel {
    FlightModel::new(m, &LaunchSite::default(), &FlightConfig::default()).unwrap()
}

fn quantity_at(model: &FlightModel, q: Quantity, mass: f64, k: f64) -> f64 {
    let a = model.apex(mass, k).unwrap();
    assert_eq!(
        a.status,
        FlightStatus::Apex,
        "a level line passes where the rocket flies"
    );
    match q {
        Quantity::Apogee => a.h_s,
        Quantity::ApexTime => a.t_s,
        Quantity::CoastTime => a.t_s - a.t_b,
        Quantity::MaxMach => a.max_mach,
        Quantity::ThrustToWeight => a.thrust_to_weight,
    }
}

/// The point at `t` of a cubic Bézier segment whose control points are in data coordinates,
/// drawn in chart coordinates (mass linear, `K` logarithmic: the default axes), by de Casteljau.
fn bezier_at(seg: &[[f64; 2]; 4], t: f64) -> [f64; 2] {
    let mut q: Vec<[f64; 2]> = seg.iter().map(|p| [p[0], p[1].ln()]).collect();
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
    [q[0][0], q[0][1].exp()]
}

/// Every support point lies on the level to 1e-9, and every spline, sampled here at a quarter,
/// half and three quarters of each segment and evaluated on the true surface, within 1e-3.
fn check_line(fm: &FlightModel, line: &LevelLine, what: &str) {
    for piece in &line.pieces {
        assert!(piece.support.len() >= 2);
        assert_eq!(piece.control.len(), piece.support.len() - 1);
        assert!(
            piece.max_rel_deviation < 1e-3,
            "{what}: {:?} = {}: spline deviates {}",
            line.quantity,
            line.target,
            piece.max_rel_deviation
        );
        for &[mass, k] in &piece.support {
            let v = quantity_at(fm, line.quantity, mass, k);
            let rel = ((v - line.target) / line.target).abs();
            assert!(
                rel <= 1.01e-9,
                "{what}: support point off its level by {rel}"
            );
        }
        // The Bézier segments join the support points in order, and stay on the level.
        for (seg, w) in piece.control.iter().zip(piece.support.windows(2)) {
            assert_eq!(seg[0], w[0]);
            assert_eq!(seg[3], w[1]);
            for t in [0.25, 0.5, 0.75] {
                let [mass, k] = bezier_at(seg, t);
                let v = quantity_at(fm, line.quantity, mass, k);
                let rel = ((v - line.target) / line.target).abs();
                assert!(
                    rel < 1e-3,
                    "{what}: {:?} = {}: spline at t = {t} of a segment misses by {rel}",
                    line.quantity,
                    line.target
                );
            }
        }
    }
}

/// One motor of every class A..O (the first in catalogue order).
fn motors_spanning_classes(cat: &Catalog) -> Vec<Motor> {
    "ABCDEFGHIJKLMNO"
        .chars()
        .filter_map(|c| {
            let class: ImpulseClass = c.to_string().parse().unwrap();
            let filter = Filter {
                class: Some(class),
                ..Filter::default()
            };
            cat.select(&filter).first().map(|m| m.to_motor())
        })
        .collect()
}

/// The limit lines: thrust-to-weight 5 is the vertical line `m = F_avg / (5 g)` (closed form),
/// the Mach 0.8 line lies on the true max-Mach surface, and the grid flags lie on the side of
/// the line the flag says.
fn check_limit_lines(fm: &FlightModel, n: &Nomogram, what: &str) {
    let s = &n.surfaces;
    let ttw_line = n
        .limit_lines
        .iter()
        .find(|l| l.quantity == Quantity::ThrustToWeight)
        .expect("a thrust-to-weight line");
    assert_eq!(ttw_line.target, MIN_THRUST_TO_WEIGHT);
    // F_avg / (m g) = 5 at the mass where the model's own ratio is 5 (g at the site).
    let m5 = s.mass.min * fm.thrust_to_weight(s.mass.min) / MIN_THRUST_TO_WEIGHT;
    let inside = (s.mass.min..=s.mass.max).contains(&m5);
    assert_eq!(!ttw_line.pieces.is_empty(), inside, "{what}: m5 = {m5}");
    for p in &ttw_line.pieces {
        for &[mass, _] in &p.support {
            assert!(((mass - m5) / m5).abs() < 1e-9, "{what}: {mass} vs {m5}");
        }
    }
    let mach = n
        .limit_lines
        .iter()
        .find(|l| l.quantity == Quantity::MaxMach)
        .expect("a Mach line");
    assert_eq!(mach.target, MAX_CREDIBLE_MACH);
    check_line(fm, mach, what);
    // Flagged grid points: above the Mach line where the max-Mach grid says so.
    for (i, &f) in s.flags.iter().enumerate() {
        if f & FLAG_NO_LIFTOFF == 0 {
            assert_eq!(
                f & FLAG_HIGH_MACH != 0,
                s.max_mach[i] > MAX_CREDIBLE_MACH,
                "{what}"
            );
        }
    }
}

#[test]
fn heaviest_liftoff_mass_separates_liftoff_from_none() {
    let cat = catalog::shared();
    for m in motors_spanning_classes(cat) {
        let fm = model(&m);
        let limit = fm.heaviest_liftoff_mass_kg();
        assert!(limit > m.loaded_mass_kg, "{}", m.designation);
        let below = fm.apex(limit * (1.0 - 1e-9), 0.0).unwrap();
        let above = fm.apex(limit * (1.0 + 1e-9), 0.0).unwrap();
        assert_ne!(below.status, FlightStatus::NoLiftoff, "{}", m.designation);
        assert_eq!(above.status, FlightStatus::NoLiftoff, "{}", m.designation);
    }
}

#[test]
fn every_line_of_motors_a_to_o_sits_on_the_true_surface() {
    let cat = catalog::shared();
    let motors = motors_spanning_classes(cat);
    assert!(motors.len() >= 12, "{} classes found", motors.len());
    let (mut lines, mut worst) = (0, 0.0f64);
    for m in &motors {
        let fm = model(m);
        let n = nomogram(m, &fm, &NomogramOptions::default()).unwrap();
        let what = format!("{} ({})", m.designation, m.manufacturer);
        assert!(
            (8..=15).contains(&n.apogee_lines.len()),
            "{what}: {} apogee lines",
            n.apogee_lines.len()
        );
        assert!(
            (8..=15).contains(&n.apex_time_lines.len()),
            "{what}: {} time lines",
            n.apex_time_lines.len()
        );
        for line in n.apogee_lines.iter().chain(&n.apex_time_lines) {
            // Round targets lie inside the surface's range, so each one has a line.
            assert!(
                !line.pieces.is_empty(),
                "{what}: no line at {}",
                line.target
            );
            let least = NomogramOptions::default().support_points;
            assert!(line.pieces.iter().all(|p| p.support.len() >= least));
            check_line(&fm, line, &what);
            lines += 1;
            worst = worst.max(line.max_rel_deviation());
        }
        for d in &n.delay_lines {
            for line in [&d.center, &d.early_edge, &d.late_edge] {
                check_line(&fm, line, &what);
            }
            assert!((d.early_edge.target - (d.delay_s - d.tolerance_s)).abs() < 1e-12);
        }
        check_limit_lines(&fm, &n, &what);
    }
    eprintln!(
        "{} motors, {lines} apogee/time lines, worst spline deviation {worst:.2e}",
        motors.len()
    );
}

/// The `nomogram` bench's motor and model (`cases::nomogram_case`) with two extra apogee lines.
#[test]
fn j350w_surfaces_best_masses_and_delays() {
    let p = cases::nomogram_case(catalog::shared()).unwrap();
    let (m, fm) = (p.motor, p.flight_model);
    let opts = NomogramOptions {
        extra_apogee_m: vec![3000.0, 1e6],
        ..p.options
    };
    let n: Nomogram = nomogram(&m, &fm, &opts).unwrap();
    let s = &n.surfaces;
    let (nx, ny) = (s.mass.points, s.k.points);
    assert_eq!((nx, ny), (DEFAULT_GRID_POINTS, DEFAULT_GRID_POINTS));

    // physics.md §5: for fixed mass, h_S and t_S fall as K grows.
    for i in 0..nx {
        for j in 1..ny {
            assert!(s.apogee_m[j * nx + i] < s.apogee_m[(j - 1) * nx + i]);
            assert!(s.apex_time_s[j * nx + i] < s.apex_time_s[(j - 1) * nx + i]);
        }
    }
    // Flags: thrust-to-weight F_avg / (m g0) below 5, computed here independently.
    let f_avg = m.curve.average_thrust_n();
    for i in 0..nx {
        let low = f_avg / (s.mass.value(i) * 9.806_65) < 5.0;
        assert_eq!(
            s.flags[i] & FLAG_LOW_THRUST_TO_WEIGHT != 0,
            low,
            "mass {}",
            s.mass.value(i)
        );
        assert_eq!(s.flags[i] & FLAG_NO_LIFTOFF, 0);
    }

    // The waiver ceiling asked for is drawn; a target out of reach gives no line.
    let ceiling = n.apogee_lines.iter().find(|l| l.target == 3000.0).unwrap();
    assert!(!ceiling.pieces.is_empty());
    let unreachable = n.apogee_lines.iter().find(|l| l.target == 1e6).unwrap();
    assert!(unreachable.pieces.is_empty());

    // Best mass: a true maximum of h_S along the mass at that K.
    let best = &n.best_mass_apogee;
    assert!(!best.k_kg_m.is_empty());
    for ((&k, &mass), &h) in best.k_kg_m.iter().zip(&best.mass_kg).zip(&best.value) {
        let h_here = quantity_at(&fm, Quantity::Apogee, mass, k);
        assert!((h_here - h).abs() <= 1e-9 * h);
        for dm in [-0.01, 0.01] {
            let other = quantity_at(&fm, Quantity::Apogee, mass * (1.0 + dm), k);
            assert!(
                other <= h_here,
                "K {k}: h({}) = {other} > h({mass}) = {h_here}",
                mass * (1.0 + dm)
            );
        }
    }

    // One delay line per delay the motor is sold with (J350W: 4, 6, 8, 10, 12, 14 s).
    let delays: Vec<f64> = n.delay_lines.iter().map(|d| d.delay_s).collect();
    assert_eq!(delays, m.delays.seconds);
    assert!(n.delay_lines.iter().any(|d| !d.center.pieces.is_empty()));
}

#[test]
fn results_are_bit_identical_with_one_and_two_threads() {
    let cat = catalog::shared();
    let m = cat.find("H128W").unwrap().to_motor();
    let fm = model(&m);
    let opts = NomogramOptions {
        mass_points: 32,
        k_points: 32,
        ..NomogramOptions::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| nomogram(&m, &fm, &opts).unwrap())
    };
    let one = run(1);
    let two = run(2);
    // PartialEq on f64 is exact: every value, line and control point is the same.
    assert!(one == two, "results differ between 1 and 2 threads");
    assert!(!one.apogee_lines.is_empty());
}

#[test]
fn short_burning_motors_keep_their_lines_within_fidelity() {
    // The hardest lines of the AeroTech catalogue: the highest apogee lines of sub-second burns
    // bend sharply near the best mass in the high-Mach corner (with 40 equally spaced points
    // their splines missed by up to 13 %; added support points bring them below 1e-3).
    let cat = catalog::shared();
    let mut worst = 0.0f64;
    for name in ["H999N", "I1299N", "H669N", "G339N", "K2050ST"] {
        let m = cat.find(name).unwrap().to_motor();
        let fm = model(&m);
        let n = nomogram(&m, &fm, &NomogramOptions::default()).unwrap();
        for line in n.apogee_lines.iter().chain(&n.apex_time_lines) {
            check_line(&fm, line, name);
            worst = worst.max(line.max_rel_deviation());
        }
        for d in &n.delay_lines {
            for line in [&d.center, &d.early_edge, &d.late_edge] {
                check_line(&fm, line, name);
            }
        }
    }
    eprintln!("short burns: worst spline deviation {worst:.2e}");
}

/// The `nomogram` bench's problem (`cases::nomogram_case`: J350W, `atmosphere`, default
/// options) exactly as the bench computes it: every apogee, apex-time and delay line sits on
/// the true surface ([`check_line`]), and its surfaces are the `surface` bench's `atmosphere`
/// grid at the default size, whose 64 x 64 version the next test checks point by point.
#[test]
fn nomogram_bench_problem_sits_on_the_true_surface() {
    let cat = catalog::shared();
    let p = cases::nomogram_case(cat).unwrap();
    let n = nomogram(&p.motor, &p.flight_model, &p.options).unwrap();
    let what = format!("bench {}", p.motor.designation);
    assert!(!n.apogee_lines.is_empty() && !n.apex_time_lines.is_empty());
    for line in n.apogee_lines.iter().chain(&n.apex_time_lines) {
        assert!(
            !line.pieces.is_empty(),
            "{what}: no line at {}",
            line.target
        );
        check_line(&p.flight_model, line, &what);
    }
    assert!(!n.delay_lines.is_empty());
    for d in &n.delay_lines {
        for line in [&d.center, &d.early_edge, &d.late_edge] {
            check_line(&p.flight_model, line, &what);
        }
    }
    let grid = cases::surface_case(cat, Model::Atmosphere, p.options.mass_points).unwrap();
    assert_eq!(p.options.mass_points, p.options.k_points);
    let s = surfaces(&grid.flight_model, grid.mass, grid.k).unwrap();
    assert!(
        n.surfaces == s,
        "the nomogram's grid is not the surface bench's"
    );
}

/// The `surface` bench's problem (`cases::surface_case`: J350W on its default ranges), 64 x 64,
/// `curve` and `atmosphere`: every grid value is the single `apex` call of its point, bit for
/// bit (the surfaces fly four rockets in lockstep lanes), and every one of the 4096 points is
/// within [`GRID_BOUND`] of the adaptive reference in `h_S` and `t_S`, those with liftoff
/// thrust-to-weight below [`LIGHT_TTW`] within 1e-7 (the bound of the class set). Measured
/// worst: 1.2e-7 (`curve`) and 6.9e-7 (`atmosphere`) over the grid, both at the lightest mass
/// column (thrust-to-weight 55; in `atmosphere` the five lightest columns, thrust-to-weight
/// above 26, exceed 1e-7 at up to Mach 2.6); 1.0e-8 and 5.7e-8 below thrust-to-weight 20.
#[test]
fn surface_bench_grids_are_single_apex_calls_and_match_the_reference() {
    let cat = catalog::shared();
    for model in [Model::Curve, Model::Atmosphere] {
        let p = cases::surface_case(cat, model, 64).unwrap();
        let s = surfaces(&p.flight_model, p.mass, p.k).unwrap();
        let config = FlightConfig::new(model);
        let (nx, ny) = (p.mass.points, p.k.points);
        assert_eq!((nx, ny), (64, 64));
        let (mut worst, mut worst_heavy) = (0.0f64, 0.0f64);
        for j in 0..ny {
            for i in 0..nx {
                let case = Case {
                    motor: p.motor.clone(),
                    mass_kg: p.mass.value(i),
                    k_kg_m: p.k.value(j),
                    site_m: 0.0,
                };
                let r = solve(&case.reference(&config));
                let (a, r) = check(&case, r.as_ref(), &config).unwrap().unwrap();
                let at = j * nx + i;
                assert_eq!(
                    s.apogee_m[at].to_bits(),
                    a.h_s.to_bits(),
                    "{model:?} {case}"
                );
                assert_eq!(
                    s.apex_time_s[at].to_bits(),
                    a.t_s.to_bits(),
                    "{model:?} {case}"
                );
                assert_eq!(s.coast_time_s[at].to_bits(), (a.t_s - a.t_b).to_bits());
                let e = rel(a.h_s, r.h_s).max(rel(a.t_s, r.t_s));
                worst = worst.max(e);
                if a.thrust_to_weight < LIGHT_TTW {
                    worst_heavy = worst_heavy.max(e);
                    assert!(e < 1e-7, "{model:?} {case}: {e:e}");
                }
                assert!(e < GRID_BOUND, "{model:?} {case}: {e:e}");
            }
        }
        eprintln!(
            "surface bench {model:?}: worst {worst:.2e}, below thrust-to-weight {LIGHT_TTW} \
             {worst_heavy:.2e}"
        );
    }
}

/// Bound of every point of the `surface` bench grid against the reference.
const GRID_BOUND: f64 = 1e-6;

/// Liftoff thrust-to-weight below which the `surface` bench grid is held to 1e-7.
const LIGHT_TTW: f64 = 20.0;

/// A line meeting the chart's edge twice within one grid cell (the narrow foot of an arch in
/// the corner of lightest mass and lowest `K`, at a level close to the chart's highest value)
/// keeps both feet: no open piece ends where it starts, and every line stays on the true
/// surface. The catalogue's cases at the default grid, found over all AeroTech charts, where
/// both ends of such a piece had refined onto the same foot before `contour::separate_ends`.
#[test]
fn arches_meeting_the_edge_within_one_cell_keep_both_feet() {
    let cat = catalog::shared();
    for designation in ["J520W", "J250FJ", "HP-G75M"] {
        let (m, _) = catalog::motor(cat, "AeroTech", designation).unwrap();
        let fm = model(&m);
        let n = nomogram(&m, &fm, &NomogramOptions::default()).unwrap();
        for line in n.apogee_lines.iter().chain(&n.apex_time_lines) {
            for p in line.pieces.iter().filter(|p| !p.closed) {
                let (a, b) = (p.support[0], p.support[p.support.len() - 1]);
                let apart = ((a[0] - b[0]) / a[0])
                    .abs()
                    .max(((a[1] - b[1]) / a[1]).abs());
                assert!(
                    apart > 1e-6,
                    "{designation}: {:?} = {}: an open piece ends where it starts, at {a:?}",
                    line.quantity,
                    line.target
                );
            }
            check_line(&fm, line, designation);
        }
    }
}
