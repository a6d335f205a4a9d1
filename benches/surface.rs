//! `nomogram::surfaces` of AeroTech J350W on its default ranges, 64 x 64 and 256 x 256, for the
//! `curve` and `atmosphere` models, on all cores (the global rayon pool): the problem of
//! `rocketgram_tests::cases::surface_case`, whose 64 x 64 grids the test
//! `nomogram::surface_bench_grids_are_single_apex_calls_and_match_the_reference` checks.
//! Throughput is one element per grid point, so criterion prints apex evaluations per second.
//!
//! Run: `cargo bench -p rocketgram-benches --bench surface` (the targets and their history are
//! in `benches/README.md`). Quick mode (`ROCKETGRAM_BENCH_QUICK=1`): 64 x 64 only.

use criterion::{BenchmarkId, Throughput};
use rocketgram_benches as rb;
use rocketgram_core::Model;
use rocketgram_core::nomogram::surfaces;
use rocketgram_tests::{cases, catalog};

fn main() {
    let cat = rb::or_exit("surface", catalog::open());
    let sizes: &[usize] = if rb::quick() { &[64] } else { &[64, 256] };
    eprintln!(
        "surface: {} on {} threads",
        cases::MEDIUM,
        rayon::current_num_threads()
    );
    let mut c = rb::criterion();
    let mut group = c.benchmark_group("surface");
    for model in [Model::Curve, Model::Atmosphere] {
        for &n in sizes {
            let p = rb::or_exit("surface", cases::surface_case(&cat, model, n));
            group.throughput(Throughput::Elements((n * n) as u64));
            let id = BenchmarkId::new(format!("{model:?}").to_lowercase(), format!("{n}x{n}"));
            group.bench_function(id, |b| {
                b.iter(|| surfaces(&p.flight_model, p.mass, p.k));
            });
        }
    }
    group.finish();
    c.final_summary();
}
