//! One motor's full nomogram (`nomogram::nomogram`: surfaces, every level line with its
//! splines and fidelity checks, delay lines, best-mass curves): AeroTech J350W, `atmosphere`
//! model, default options (64 x 64 grid), on all cores: the problem of
//! `rocketgram_tests::cases::nomogram_case`, which the test
//! `nomogram::nomogram_bench_problem_sits_on_the_true_surface` checks line by line.
//!
//! Run: `cargo bench -p rocketgram-benches --bench nomogram`.

use criterion::BenchmarkId;
use rocketgram_benches as rb;
use rocketgram_core::nomogram::nomogram;
use rocketgram_tests::{cases, catalog};

fn main() {
    let cat = rb::or_exit("nomogram", catalog::open());
    let p = rb::or_exit("nomogram", cases::nomogram_case(&cat));
    let nomo = rb::or_exit(
        "nomogram",
        nomogram(&p.motor, &p.flight_model, &p.options)
            .map_err(|e| format!("{}: {e}", p.motor.designation)),
    );
    eprintln!(
        "nomogram: {} atmosphere, {}x{} grid, {} apogee and {} apex-time lines, {} delay lines",
        p.motor.designation,
        p.options.mass_points,
        p.options.k_points,
        nomo.apogee_lines.len(),
        nomo.apex_time_lines.len(),
        nomo.delay_lines.len()
    );
    let mut c = rb::criterion();
    let mut group = c.benchmark_group("nomogram");
    group.bench_function(BenchmarkId::new("atmosphere", cases::MEDIUM), |b| {
        b.iter(|| nomogram(&p.motor, &p.flight_model, &p.options));
    });
    group.finish();
    c.final_summary();
}
