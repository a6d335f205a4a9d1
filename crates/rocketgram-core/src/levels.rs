//! Round target values for level lines: multiples of a 1-2-5 step spanning a surface's range.
//!
//! Between 2 and 5 the step 2.5 is also tried (250 m, 25 s): consecutive 1-2-5 steps differ by
//! up to 2.5x, so a range that needs 16 lines at step 2 would get only 6 at step 5; with 2.5
//! the finest step within 15 lines always leaves at least 8.

/// The 1-2-5 steps (times a power of ten) in ascending order around `span`.
fn candidate_steps(span: f64) -> Vec<f64> {
    let decade = span.log10().floor() as i32;
    (decade - 3..=decade + 1)
        .flat_map(|e| [1.0, 2.0, 2.5, 5.0].map(|m| m * 10f64.powi(e)))
        .collect()
}

/// Multiples of `step` strictly inside `(min, max)`.
fn multiples(min: f64, max: f64, step: f64) -> Vec<f64> {
    let first = (min / step).floor() as i64 + 1;
    let last = (max / step).ceil() as i64 - 1;
    (first..=last)
        .map(|k| k as f64 * step)
        .filter(|&v| v > min && v < max)
        .collect()
}

/// Round level values strictly inside `(min, max)`: multiples of one 1-2-(2.5)-5 step, as many
/// as possible without exceeding `max_count`. Consecutive steps differ by at most 2x, so with
/// `max_count = 15` a range gets at least 7 lines, and 8 or more unless the range is tiny
/// against its round values.
/// Empty when the range is empty or not finite.
#[must_use]
pub fn round_levels(min: f64, max: f64, max_count: usize) -> Vec<f64> {
    if !(min.is_finite() && max.is_finite()) || max <= min {
        return Vec::new();
    }
    // Ascending steps give descending counts: the finest step within `max_count` wins.
    candidate_steps(max - min)
        .into_iter()
        .map(|step| multiples(min, max, step))
        .find(|levels| levels.len() <= max_count)
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_125_multiple(values: &[f64]) -> bool {
        if values.len() < 2 {
            return true;
        }
        let step = values[1] - values[0];
        let mantissa = step / 10f64.powf(step.log10().floor());
        [1.0, 2.0, 5.0, 10.0]
            .iter()
            .any(|m| (mantissa - m).abs() < 1e-9)
            && values
                .iter()
                .all(|v| ((v / step).round() - v / step).abs() < 1e-9)
    }

    #[test]
    fn apogee_range_gets_round_meters() {
        // 37 m .. 1480 m: step 100 gives 14 lines (100 .. 1400).
        let l = round_levels(37.0, 1480.0, 15);
        assert_eq!(l.first().copied(), Some(100.0));
        assert_eq!(l.len(), 14);
        assert!(is_125_multiple(&l));
    }

    #[test]
    fn counts_stay_in_range_across_scales() {
        for &(lo, hi) in &[
            (0.3, 7.9),
            (2.0, 11.0),
            (150.0, 2900.0),
            (1e-3, 0.02),
            (12.0, 13.1),
        ] {
            let l = round_levels(lo, hi, 15);
            assert!((8..=15).contains(&l.len()), "{lo}..{hi}: {l:?}");
            assert!(l.iter().all(|&v| v > lo && v < hi));
            assert!(is_125_multiple(&l), "{l:?}");
        }
    }

    #[test]
    fn empty_or_bad_range_gives_nothing() {
        assert!(round_levels(5.0, 5.0, 15).is_empty());
        assert!(round_levels(f64::NAN, 5.0, 15).is_empty());
    }
}
