//! Loading the whole shared ThrustCurve.org catalogue: walk, parse every file (rayon), group,
//! select, index.
//!
//! `cargo bench -p rocketgram-benches --bench catalog_load`; the catalogue is
//! `$ROCKETGRAM_CATALOG`, else `../shared/catalog/thrustcurve.org` beside the repository.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use rocketgram_io::catalog::Catalog;

fn catalog_dir() -> PathBuf {
    std::env::var_os("ROCKETGRAM_CATALOG").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/catalog/thrustcurve.org"),
        PathBuf::from,
    )
}

fn load(c: &mut Criterion) {
    let dir = catalog_dir();
    let cat = match Catalog::open(&dir) {
        Ok(cat) => cat,
        Err(e) => {
            eprintln!("catalog_load: skipped, {e}");
            return;
        }
    };
    let s = cat.stats();
    eprintln!(
        "catalog_load: {} files, {} loaded, {} rejected, {} motors ({})",
        s.motor_files,
        s.loaded,
        s.rejected_motor_files,
        s.motors,
        dir.display()
    );
    let mut group = c.benchmark_group("catalog");
    group.sample_size(20);
    group.bench_function("open_whole_thrustcurve_catalogue", |b| {
        b.iter(|| Catalog::open(&dir).map(|c| c.motors().len()));
    });
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
