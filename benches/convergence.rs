//! Not a timing: the accuracy tables the default steps were chosen from, printed from the
//! reference kit (`rocketgram_tests`) so they can be reproduced after any change to the engine.
//!
//! 1. The steps table: the worst relative errors in `h_S` and `t_S` against the adaptive
//!    reference over the class set (`cases::class_set`, 120 rockets on 60 catalogue motors of
//!    classes A–O, the set of the 1e-7 claim) for several step settings, `curve` and
//!    `atmosphere`; the default settings are marked.
//! 2. The order table: the signed errors of each rocket of the convergence set
//!    (`cases::convergence_set`) at 1, 2, 4, 8 and 16 times `accuracy::ORDER_BASE`, and the
//!    observed order `log2(e(f) / e(2f))` of each doubling, which the test
//!    `flight::fixed_steps_converge_at_fourth_order` asserts for 2 to 8 times.
//!
//! Run: `cargo bench -p rocketgram-benches --bench convergence` (about a second; the same in
//! quick mode).

use rocketgram_benches as rb;
use rocketgram_core::{FlightConfig, Model, Steps};
use rocketgram_tests::accuracy::{
    ORDER_BASE, errors_against, references, scaled, signed_errors, with_steps,
};
use rocketgram_tests::{cases, catalog};

/// The step settings of the steps table, `(per_segment, burn_min, coast)`.
const SETTINGS: [(u32, u32, u32); 11] = [
    (3, 0, 60),
    (5, 0, 100),
    (3, 50, 56),
    (3, 60, 56),
    (3, 70, 56),
    (3, 100, 56),
    (2, 70, 56),
    (3, 70, 48),
    (3, 70, 80),
    (5, 200, 160),
    (8, 200, 200),
];

/// The factors of the order table.
const FACTORS: [u32; 5] = [1, 2, 4, 8, 16];

fn steps_table() -> Result<(), String> {
    catalog::dir()?;
    let set = cases::class_set();
    println!(
        "convergence: worst relative error against the reference over the class set ({} \
         rockets)",
        set.len()
    );
    println!(
        "{:<11} {:>11} {:>8} {:>5} {:>9} {:>9}",
        "model", "per_segment", "burn_min", "coast", "h_S", "t_S"
    );
    for model in [Model::Curve, Model::Atmosphere] {
        let refs = references(&set, &FlightConfig::new(model));
        for (per_segment, burn_min, coast) in SETTINGS {
            let steps = Steps {
                per_segment,
                burn_min,
                coast,
            };
            let w = errors_against(&set, &refs, &with_steps(model, steps))?;
            let mark = if steps == Steps::default() {
                "  (default)"
            } else {
                ""
            };
            println!(
                "{:<11} {per_segment:>11} {burn_min:>8} {coast:>5} {:>9.2e} {:>9.2e}{mark}",
                format!("{model:?}").to_lowercase(),
                w.h_s,
                w.t_s
            );
        }
    }
    Ok(())
}

fn order_table() -> Result<(), String> {
    let set = cases::convergence_set();
    println!(
        "convergence: signed relative errors at f times (per_segment, burn_min, coast) = ({}, \
         {}, {}), and log2(e(f/2) / e(f))",
        ORDER_BASE.per_segment, ORDER_BASE.burn_min, ORDER_BASE.coast
    );
    for model in [Model::Curve, Model::Atmosphere] {
        let refs = references(&set, &FlightConfig::new(model));
        for (case, r) in set.iter().zip(&refs) {
            println!("{model:?} {case}:");
            let mut prev: Option<(f64, f64)> = None;
            for f in FACTORS {
                let (eh, et) =
                    signed_errors(case, r.as_ref(), &with_steps(model, scaled(ORDER_BASE, f)))?;
                let order = |p: f64, e: f64| {
                    let q = p / e;
                    if q > 0.0 {
                        format!("{:>5.2}", q.log2())
                    } else {
                        "  ---".to_owned()
                    }
                };
                let orders = prev.map_or_else(String::new, |(ph, pt)| {
                    format!("   order {} {}", order(ph, eh), order(pt, et))
                });
                println!("  {f:>2}x  h_S {eh:+.2e}  t_S {et:+.2e}{orders}");
                prev = Some((eh, et));
            }
        }
    }
    Ok(())
}

fn main() {
    rb::or_exit("convergence", steps_table());
    rb::or_exit("convergence", order_table());
}
