//! The adaptive reference of the kit (`rocketgram_tests::reference`) against closed forms and
//! the published U.S. Standard Atmosphere 1976 table, independent of the engine.

use rocketgram_tests::accuracy::rel;
use rocketgram_tests::reference::{RefAir, RefProblem, solve, us76};

#[test]
fn reference_reproduces_the_vacuum_solution() {
    // Constant thrust, no propellant mass, K = 0: h_S = b^2 t_B^2/2 + v_B^2/(2 g).
    let p = RefProblem {
        points: vec![(0.0, 20.0), (2.0, 20.0)],
        propellant_kg: 0.0,
        mass_kg: 1.0,
        k: 0.0,
        site_m: 0.0,
        g0: 9.81,
        inverse_square: false,
        air: RefAir::Constant,
        shape: None,
        coast_mass_kg: None,
    };
    let r = solve(&p).unwrap();
    let b2 = 20.0 - 9.81;
    let v_b = b2 * 2.0;
    assert!(rel(r.v_b, v_b) < 1e-12);
    assert!(rel(r.h_s, b2 * 2.0 + v_b * v_b / (2.0 * 9.81)) < 1e-11);
    assert!(rel(r.t_s, 2.0 + v_b / 9.81) < 1e-11);
}

#[test]
fn reference_us76_matches_the_published_table() {
    // dissertation-digest §1.8 (US76 tables, geometric heights): density at 5 km, 20 km, 50 km.
    for (z, rho) in [(5e3, 0.73644), (20e3, 0.088_912), (50e3, 1.0268e-3)] {
        assert!(rel(us76(z).1, rho) < 1e-4, "{z}");
    }
}
