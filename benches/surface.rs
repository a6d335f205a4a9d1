//! `nomogram::surfaces` of AeroTech J350W on its default ranges, 64 x 64 and 256 x 256, for the
//! `curve` and `atmosphere` models, on all cores (the global rayon pool). Throughput is one
//! element per grid point, so criterion prints apex evaluations per second.
//!
//! Run: `cargo bench -p rocketgram-benches --bench surface`; issue-6 targets (64 x 64, 2
//! threads): `curve` at least 800,000 and `atmosphere` at least 500,000 apex evaluations per
//! second. Quick mode (`ROCKETGRAM_BENCH_QUICK=1`): 64 x 64 only.

use criterion::{BenchmarkId, Throughput};
use rocketgram_benches as rb;
use rocketgram_core::Model;
use rocketgram_core::axis::{Axis, Scale};
use rocketgram_core::nomogram::{default_ranges, surfaces};

fn main() {
    let cat = rb::or_exit("surface", rb::open_catalog());
    let (motor, _) = rb::or_exit("surface", rb::motor(&cat, rb::MEDIUM));
    let sizes: &[usize] = if rb::quick() { &[64] } else { &[64, 256] };
    eprintln!(
        "surface: {} on {} threads",
        motor.designation,
        rayon::current_num_threads()
    );
    let mut c = rb::criterion();
    let mut group = c.benchmark_group("surface");
    for model in [Model::Curve, Model::Atmosphere] {
        let fm = rb::or_exit("surface", rb::flight_model(&motor, model));
        let ((m_lo, m_hi), (k_lo, k_hi)) = default_ranges(&motor, &fm);
        for &n in sizes {
            let axes = Axis::new("liftoff mass", m_lo, m_hi, n, Scale::Linear)
                .and_then(|m| Ok((m, Axis::new("K", k_lo, k_hi, n, Scale::Log)?)));
            let (mass, k) = rb::or_exit("surface", axes.map_err(|e| e.to_string()));
            group.throughput(Throughput::Elements((n * n) as u64));
            let id = BenchmarkId::new(format!("{model:?}").to_lowercase(), format!("{n}x{n}"));
            group.bench_function(id, |b| {
                b.iter(|| surfaces(&fm, mass, k));
            });
        }
    }
    group.finish();
    c.final_summary();
}
