//! Shared set-up of the criterion benches: the quick (CI-sized) mode, criterion's settings,
//! exiting with a message, peak memory and parallel efficiency.
//!
//! What the benches time comes from the reference kit (`rocketgram_tests`, `tests/src`): the
//! real catalogue (`catalog`), the `apex` bench's rockets, the `surface` and `nomogram` bench
//! problems (`cases`), each of them checked against the adaptive reference or the true surface
//! by a test of `tests/it`. Benches never fall back to made-up data: a number measured on a
//! synthetic curve would not say how fast the real catalogue runs. When the catalogue is missing
//! they stop with a message naming where they looked ([`or_exit`]).

use std::time::Duration;

use criterion::Criterion;

/// Environment variable that selects the quick (CI-sized) run of every group.
pub const QUICK_ENV: &str = "ROCKETGRAM_BENCH_QUICK";

/// Whether `ROCKETGRAM_BENCH_QUICK` asks for the quick run (set and not `0` or empty).
#[must_use]
pub fn quick() -> bool {
    std::env::var_os(QUICK_ENV).is_some_and(|v| !v.is_empty() && v != "0")
}

/// Criterion configured for the mode: the defaults, or in quick mode 0.1 s warm-up, 0.3 s
/// measurement and 10 samples, compared with and saved as the baseline `quick` (so that quick
/// and full runs are not compared with each other); command-line options
/// (`cargo bench -- ...`) override both.
#[must_use]
pub fn criterion() -> Criterion {
    let c = Criterion::default();
    let c = if quick() {
        c.warm_up_time(Duration::from_millis(100))
            .measurement_time(Duration::from_millis(300))
            .sample_size(10)
            .save_baseline("quick".to_owned())
    } else {
        c
    };
    c.configure_from_args()
}

/// The value, or print the message as `<bench>: <message>` and exit with status 2.
pub fn or_exit<T>(bench: &str, result: Result<T, String>) -> T {
    match result {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{bench}: {e}");
            std::process::exit(2);
        }
    }
}

/// Peak resident set size of this process (`VmHWM` of `/proc/self/status`), bytes; `None`
/// where that file is missing (not Linux).
#[must_use]
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// Parallel efficiency `t1 / (n tn)` from the time on one thread and on `n` threads.
#[must_use]
pub fn parallel_efficiency(t1_s: f64, tn_s: f64, n: usize) -> f64 {
    t1_s / (n as f64 * tn_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn efficiency_is_one_for_perfect_speed_up_and_half_for_none() {
        // Perfect: n threads take 1/n of the time. None: the same time on 2 threads.
        assert!((parallel_efficiency(8.0, 4.0, 2) - 1.0).abs() < 1e-15);
        assert!((parallel_efficiency(8.0, 8.0, 2) - 0.5).abs() < 1e-15);
    }
}
