//! One apex evaluation ([`FlightModel::apex`](rocketgram_core::FlightModel::apex)) per model
//! level (`fm`, `curve`, `atmosphere`) for a short, a medium and a long-burning AeroTech motor
//! of the real catalogue, each at a typical rocket (mass and `K` in the middle of
//! `nomogram::default_ranges`): the rockets of `rocketgram_tests::cases::apex_cases`, flown by
//! their own flight models, which the test `flight::apex_bench_rockets_match_the_reference`
//! checks against the adaptive reference.
//!
//! Run: `cargo bench -p rocketgram-benches --bench apex`; the targets and their history are in
//! `benches/README.md`.

use std::hint::black_box;

use criterion::BenchmarkId;
use rocketgram_benches as rb;
use rocketgram_tests::{cases, catalog};

fn main() {
    let cat = rb::or_exit("apex", catalog::open());
    let rockets = rb::or_exit("apex", cases::apex_cases(&cat));
    let mut c = rb::criterion();
    let mut group = c.benchmark_group("apex");
    for r in &rockets {
        let (motor, model, fm) = (&r.case.motor, r.model, &r.flight_model);
        let (mass, k) = (r.case.mass_kg, r.case.k_kg_m);
        let apex = rb::or_exit(
            "apex",
            fm.apex(mass, k)
                .map_err(|e| format!("{}: {e}", motor.designation)),
        );
        eprintln!(
            "apex: {} ({} s burn, {} curve points) {model:?}: m = {mass:.3} kg, K = {k:.3e} kg/m \
             -> apogee {:.1} m at {:.2} s",
            motor.designation,
            r.burn_s,
            motor.curve.times_s().len(),
            apex.h_s,
            apex.t_s
        );
        let id = BenchmarkId::new(format!("{model:?}").to_lowercase(), &motor.designation);
        group.bench_function(id, |b| {
            b.iter(|| fm.apex(black_box(mass), black_box(k)));
        });
    }
    group.finish();
    c.final_summary();
}
