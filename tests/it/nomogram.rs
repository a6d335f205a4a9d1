//! Nomograms on real catalogue motors: fidelity of every level line against the true surface,
//! determinism across thread counts, delay lines and best-mass curves.
#![allow(clippy::unwrap_used)]

use rocketgram_core::nomogram::{Nomogram, NomogramOptions, Quantity, nomogram};
use rocketgram_core::{FlightConfig, FlightModel, LaunchSite, Motor};
use rocketgram_io::catalog::Catalog;

use crate::shared_catalog;

fn motor(cat: &Catalog, name: &str) -> Motor {
    cat.find(name).unwrap().to_motor()
}

fn model(m: &Motor) -> FlightModel {
    FlightModel::new(m, &LaunchSite::default(), &FlightConfig::default()).unwrap()
}

fn quantity_at(model: &FlightModel, q: Quantity, mass: f64, k: f64) -> f64 {
    let a = model.apex(mass, k).unwrap();
    match q {
        Quantity::Apogee => a.h_s,
        Quantity::ApexTime => a.t_s,
        Quantity::CoastTime => a.t_s - a.t_b,
    }
}

#[test]
fn j350w_nomogram_lines_sit_on_the_true_surface() {
    let cat = Catalog::open(&shared_catalog()).unwrap();
    let m = motor(&cat, "J350W");
    let fm = model(&m);
    let t = std::time::Instant::now();
    let n: Nomogram = nomogram(&m, &fm, &NomogramOptions::default()).unwrap();
    eprintln!("J350W nomogram: {:?}", t.elapsed());
    assert!((8..=15).contains(&n.apogee_lines.len()), "{}", n.apogee_lines.len());
    assert!((6..=15).contains(&n.apex_time_lines.len()));
    assert_eq!(n.delay_lines.len(), m.delays.seconds.len());
    for line in n.apogee_lines.iter().chain(&n.apex_time_lines) {
        assert!(!line.pieces.is_empty(), "round target {} inside the range has a line", line.target);
        for piece in &line.pieces {
            assert!(piece.support.len() >= 40);
            assert!(piece.max_rel_deviation < 1e-3, "{:?} {} {}", line.quantity, line.target, piece.max_rel_deviation);
            for &[mass, k] in &piece.support {
                let v = quantity_at(&fm, line.quantity, mass, k);
                assert!(((v - line.target) / line.target).abs() <= 1e-9 * 1.01, "{v} vs {}", line.target);
            }
        }
    }
    eprintln!("apogee targets {:?}", n.apogee_lines.iter().map(|l| l.target).collect::<Vec<_>>());
    eprintln!("time targets {:?}", n.apex_time_lines.iter().map(|l| l.target).collect::<Vec<_>>());
    eprintln!("delays {:?}", n.delay_lines.iter().map(|l| (l.delay_s, l.center.pieces.len())).collect::<Vec<_>>());
    eprintln!("best mass apogee {} points", n.best_mass_apogee.k_kg_m.len());
}
