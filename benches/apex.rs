//! One apex evaluation per model on AeroTech J350W at the default steps.
//!
//! The motor is read from the shared catalogue (`$ROCKETGRAM_CATALOG` or
//! `../shared/catalog/thrustcurve.org` beside the repository) when its parser is available;
//! otherwise a hand-drawn J350W-like curve is used and the bench says so.
//!
//! Run: `cargo bench -p rocketgram-benches --bench apex`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use rocketgram_core::{Delays, FlightConfig, FlightModel, LaunchSite, Model, Motor, ThrustCurve};

fn catalogue_j350w() -> Option<Motor> {
    let dir = std::env::var_os("ROCKETGRAM_CATALOG").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/catalog/thrustcurve.org"),
        PathBuf::from,
    );
    let file =
        rocketgram_io::read_motor_file(&dir.join("AeroTech/J350_5f4294d20002e900000002a7.eng"))
            .ok()?;
    Some(file.to_motor("J350W", "AeroTech"))
}

/// Hand-drawn 38 mm J-class curve of the J350W's shape (not the catalogue data).
fn synthetic_j350w() -> Motor {
    let points = [
        (0.0, 0.0),
        (0.04, 700.0),
        (0.12, 670.0),
        (0.2, 600.0),
        (0.35, 540.0),
        (0.5, 485.0),
        (0.65, 440.0),
        (0.8, 415.0),
        (1.0, 390.0),
        (1.2, 345.0),
        (1.35, 305.0),
        (1.45, 260.0),
        (1.52, 175.0),
        (1.6, 110.0),
        (1.75, 55.0),
        (1.9, 26.0),
        (2.0, 0.0),
    ];
    Motor {
        designation: "J350W (synthetic)".to_owned(),
        manufacturer: "AeroTech".to_owned(),
        diameter_m: 0.038,
        length_m: 0.337,
        propellant_mass_kg: 0.376,
        loaded_mass_kg: 0.651,
        delays: Delays::default(),
        curve: ThrustCurve::new(&points).expect("valid synthetic curve"),
        mass_curve: None,
    }
}

fn bench_apex(c: &mut Criterion) {
    let motor = catalogue_j350w().unwrap_or_else(|| {
        eprintln!("apex bench: J350W parser not available, using a synthetic J350W-like curve");
        synthetic_j350w()
    });
    eprintln!(
        "apex bench: {} with {} curve points",
        motor.designation,
        motor.curve.times_s().len()
    );
    let site = LaunchSite::default();
    // A 54 mm, 2.5 kg rocket with c_w = 0.5 at sea level.
    let k = 1.225 * std::f64::consts::PI * 0.054 * 0.054 / 4.0 * 0.5;
    for model in [Model::Fm, Model::Curve, Model::Atmosphere] {
        let fm = FlightModel::new(&motor, &site, &FlightConfig::new(model)).expect("valid model");
        c.bench_function(&format!("apex/{model:?}"), |b| {
            b.iter(|| fm.apex(black_box(2.5), black_box(k)).expect("apex"));
        });
    }
}

criterion_group!(benches, bench_apex);
criterion_main!(benches);
