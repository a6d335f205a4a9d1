//! One motor's full nomogram (`nomogram::nomogram`: surfaces, every level line with its
//! splines and fidelity checks, delay lines, best-mass curves): AeroTech J350W, `atmosphere`
//! model, default options (64 x 64 grid), on all cores.
//!
//! Run: `cargo bench -p rocketgram-benches --bench nomogram`.

use criterion::BenchmarkId;
use rocketgram_benches as rb;
use rocketgram_core::Model;
use rocketgram_core::nomogram::{NomogramOptions, nomogram};

fn main() {
    let cat = rb::or_exit("nomogram", rb::open_catalog());
    let (motor, _) = rb::or_exit("nomogram", rb::motor(&cat, rb::MEDIUM));
    let fm = rb::or_exit("nomogram", rb::flight_model(&motor, Model::Atmosphere));
    let options = NomogramOptions::default();
    let nomo = rb::or_exit(
        "nomogram",
        nomogram(&motor, &fm, &options).map_err(|e| format!("{}: {e}", motor.designation)),
    );
    eprintln!(
        "nomogram: {} atmosphere, {}x{} grid, {} apogee and {} apex-time lines, {} delay lines",
        motor.designation,
        options.mass_points,
        options.k_points,
        nomo.apogee_lines.len(),
        nomo.apex_time_lines.len(),
        nomo.delay_lines.len()
    );
    let mut c = rb::criterion();
    let mut group = c.benchmark_group("nomogram");
    group.bench_function(BenchmarkId::new("atmosphere", rb::MEDIUM), |b| {
        b.iter(|| nomogram(&motor, &fm, &options));
    });
    group.finish();
    c.final_summary();
}
