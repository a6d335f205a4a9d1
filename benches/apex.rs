//! One apex evaluation ([`FlightModel::apex`]) per model level (`fm`, `curve`, `atmosphere`)
//! for a short, a medium and a long-burning AeroTech motor of the real catalogue, each at a
//! typical rocket (mass and `K` in the middle of `nomogram::default_ranges`).
//!
//! Run: `cargo bench -p rocketgram-benches --bench apex`; issue-6 targets (one core): `curve`
//! under 3 µs, `atmosphere` under 6 µs.

use std::hint::black_box;

use criterion::BenchmarkId;
use rocketgram_benches as rb;
use rocketgram_core::Model;

fn main() {
    let cat = rb::or_exit("apex", rb::open_catalog());
    let motors = rb::or_exit("apex", rb::apex_motors(&cat));
    let mut c = rb::criterion();
    let mut group = c.benchmark_group("apex");
    for (motor, burn_s) in &motors {
        for model in [Model::Fm, Model::Curve, Model::Atmosphere] {
            let fm = rb::or_exit("apex", rb::flight_model(motor, model));
            let (mass, k) = rb::typical_rocket(motor, &fm);
            let apex = rb::or_exit(
                "apex",
                fm.apex(mass, k)
                    .map_err(|e| format!("{}: {e}", motor.designation)),
            );
            eprintln!(
                "apex: {} ({burn_s} s burn, {} curve points) {model:?}: m = {mass:.3} kg, K = \
                 {k:.3e} kg/m -> apogee {:.1} m at {:.2} s",
                motor.designation,
                motor.curve.times_s().len(),
                apex.h_s,
                apex.t_s
            );
            let id = BenchmarkId::new(format!("{model:?}").to_lowercase(), &motor.designation);
            group.bench_function(id, |b| {
                b.iter(|| fm.apex(black_box(mass), black_box(k)));
            });
        }
    }
    group.finish();
    c.final_summary();
}
