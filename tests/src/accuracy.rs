//! The error measure: the engine's apex against the adaptive reference, case by case, as
//! relative errors in `h_S` and `t_S`.

use rocketgram_core::{Apex, FlightConfig, FlightStatus, Model, Steps};

use crate::cases::Case;
use crate::reference::{RefResult, solve};

/// Relative difference `|a / b - 1|`.
#[must_use]
pub fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// The largest relative errors over a set of cases, and where they occur.
#[derive(Debug, Clone, PartialEq)]
pub struct Worst {
    /// Largest relative error in `h_S`.
    pub h_s: f64,
    /// Largest relative error in `t_S`.
    pub t_s: f64,
    /// The case of the largest `h_S` error (empty if no case flew).
    pub h_s_case: String,
    /// The case of the largest `t_S` error.
    pub t_s_case: String,
    /// Cases that reached an apex (the others agree with the reference that they do not).
    pub flown: usize,
    /// Median relative error in `h_S` over the flown cases.
    pub h_s_median: f64,
    /// Median relative error in `t_S` over the flown cases.
    pub t_s_median: f64,
}

impl Worst {
    /// Whether both errors are below `bound`.
    #[must_use]
    pub fn below(&self, bound: f64) -> bool {
        self.h_s < bound && self.t_s < bound
    }
}

impl std::fmt::Display for Worst {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "h_S {:.2e} ({}), t_S {:.2e} ({}), {} flights",
            self.h_s, self.h_s_case, self.t_s, self.t_s_case, self.flown
        )
    }
}

/// The reference solution of every case under `config` (`None` where the reference says the
/// rocket does not reach an apex).
#[must_use]
pub fn references(cases: &[Case], config: &FlightConfig) -> Vec<Option<RefResult>> {
    cases.iter().map(|c| solve(&c.reference(config))).collect()
}

/// The engine's apex of `case` under `config` checked against its reference `r`: the statuses
/// agree (an apex exactly where the reference finds one), and the liftoff times agree to
/// 1e-12 s (both are roots of `F = m g`); then the apex, if any.
///
/// # Errors
/// The engine's error, or a disagreement, naming the case.
pub fn check(
    case: &Case,
    r: Option<&RefResult>,
    config: &FlightConfig,
) -> Result<Option<(Apex, RefResult)>, String> {
    let a = case
        .flight_model(config)?
        .apex(case.mass_kg, case.k_kg_m)
        .map_err(|e| format!("{case}: {e}"))?;
    match r {
        None if a.status == FlightStatus::Apex => Err(format!(
            "{case}: the engine finds an apex, the reference none"
        )),
        None => Ok(None),
        Some(_) if a.status != FlightStatus::Apex => Err(format!(
            "{case}: the reference finds an apex, the engine {:?}",
            a.status
        )),
        Some(r) if (a.t_0 - r.t_0).abs() >= 1e-12 => Err(format!(
            "{case}: liftoff at {} s, the reference's at {} s",
            a.t_0, r.t_0
        )),
        Some(r) => Ok(Some((a, *r))),
    }
}

/// Largest relative errors `h_S`, `t_S` of the engine under `config` over `cases`, against
/// their reference solutions `refs` (from [`references`] with the same model, gravity and drag
/// shape: steps do not change the reference).
///
/// # Errors
/// From [`check`].
pub fn errors_against(
    cases: &[Case],
    refs: &[Option<RefResult>],
    config: &FlightConfig,
) -> Result<Worst, String> {
    let mut w = Worst {
        h_s: 0.0,
        t_s: 0.0,
        h_s_case: String::new(),
        t_s_case: String::new(),
        flown: 0,
        h_s_median: 0.0,
        t_s_median: 0.0,
    };
    let (mut all_h, mut all_t) = (Vec::new(), Vec::new());
    for (case, r) in cases.iter().zip(refs) {
        if let Some((a, r)) = check(case, r.as_ref(), config)? {
            w.flown += 1;
            let (eh, et) = (rel(a.h_s, r.h_s), rel(a.t_s, r.t_s));
            all_h.push(eh);
            all_t.push(et);
            if eh > w.h_s || w.h_s_case.is_empty() {
                w.h_s = eh;
                w.h_s_case = case.to_string();
            }
            if et > w.t_s || w.t_s_case.is_empty() {
                w.t_s = et;
                w.t_s_case = case.to_string();
            }
        }
    }
    w.h_s_median = median(&mut all_h);
    w.t_s_median = median(&mut all_t);
    Ok(w)
}

/// The median of `values` (the mean of the middle two for an even count; 0 for none).
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

/// Largest relative errors of the engine under `config` over `cases` against the adaptive
/// reference ([`references`] then [`errors_against`]).
///
/// # Errors
/// From [`check`].
pub fn worst_errors(cases: &[Case], config: &FlightConfig) -> Result<Worst, String> {
    errors_against(cases, &references(cases, config), config)
}

/// The coarse steps the order check scales up: two per segment and 20 coast steps, and no
/// `burn_min` (its rounded share per segment would not scale exactly with the factor); 2, 4
/// and 8 times these bracket the defaults.
pub const ORDER_BASE: Steps = Steps {
    per_segment: 2,
    burn_min: 0,
    coast: 20,
};

/// The factors of [`ORDER_BASE`] the order check compares, each with the next.
pub const ORDER_FACTORS: [u32; 3] = [2, 4, 8];

/// Signed relative errors `(h_S / h_ref - 1, t_S / t_ref - 1)` of `case` under `config`
/// against its reference `r` (the sign shows whether successive errors keep their direction,
/// as an asymptotic error does).
///
/// # Errors
/// From [`check`], or when either says the rocket reaches no apex.
pub fn signed_errors(
    case: &Case,
    r: Option<&RefResult>,
    config: &FlightConfig,
) -> Result<(f64, f64), String> {
    let (a, r) = check(case, r, config)?.ok_or_else(|| format!("{case}: no apex"))?;
    Ok((a.h_s / r.h_s - 1.0, a.t_s / r.t_s - 1.0))
}

/// `steps` with every count multiplied by `factor`: the same mesh, each step cut into
/// `factor` (up to the rounding of the burn's spread by thrust).
#[must_use]
pub fn scaled(steps: Steps, factor: u32) -> Steps {
    Steps {
        per_segment: factor * steps.per_segment,
        burn_min: factor * steps.burn_min,
        coast: factor * steps.coast,
    }
}

/// The default configuration of `model` with `steps`.
#[must_use]
pub fn with_steps(model: Model, steps: Steps) -> FlightConfig {
    FlightConfig {
        steps,
        ..FlightConfig::new(model)
    }
}
