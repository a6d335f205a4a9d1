//! The whole AeroTech folder of the real catalogue to one MCAP file, end to end through the
//! CLI's library entry (`rocketgram_cli::run` of `rocketgram nomograms --manufacturer AeroTech`:
//! catalogue load, every nomogram at the default grid and lines, `atmosphere` model, the
//! results file in a temporary folder), on all cores and with `--threads 1`. After the group it
//! prints the peak memory of the process and the parallel efficiency `t1 / (n tn)`, twice: from
//! the medians of the two settings, and from [`PAIRS`] runs that alternate the two settings.
//! The machine's speed drifts by tens of per cent within minutes, and the two settings are
//! measured minutes apart, so the medians carry that drift into their ratio; the two runs of a
//! pair see nearly the same machine.
//!
//! Run: `cargo bench -p rocketgram-benches --bench catalogue` (11 runs per setting:
//! one warm-up, ten samples).
//! Issue-6 targets (2 cores): under 10 s wall, efficiency above 85 %, peak memory under 300 MB.
//! Quick mode (`ROCKETGRAM_BENCH_QUICK=1`): a handful of motors instead of the folder.

use std::cell::RefCell;
use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use criterion::{BenchmarkId, SamplingMode};
use rocketgram_benches as rb;
use rocketgram_cli::Cli;
use rocketgram_tests::cases;

/// The motors of the quick run: the `apex` group's short, medium and long burner.
const QUICK_MOTORS: [&str; 3] = [cases::SHORT, cases::MEDIUM, cases::LONG];

/// Criterion's minimum number of samples.
const SAMPLES: usize = 10;

/// Alternating pairs (one thread, then all cores) for the paired efficiency; one in quick mode.
const PAIRS: usize = 5;

/// The command line of one run.
fn args(catalog: &Path, out: &Path, threads: Option<usize>) -> Vec<String> {
    let mut a: Vec<String> = ["rocketgram", "--catalog"].map(String::from).to_vec();
    a.push(catalog.display().to_string());
    a.extend(["nomograms", "--manufacturer", cases::MANUFACTURER].map(String::from));
    if rb::quick() {
        for m in QUICK_MOTORS {
            a.extend(["--motor".to_owned(), m.to_owned()]);
        }
    }
    if let Some(n) = threads {
        a.extend(["--threads".to_owned(), n.to_string()]);
    }
    a.extend(["--out".to_owned(), out.display().to_string()]);
    a
}

/// One end-to-end run: its wall time and what the command printed.
fn run_once(args: &[String]) -> Result<(Duration, String), String> {
    let cli = Cli::try_parse_from(args).map_err(|e| format!("bad command line: {e}"))?;
    let mut printed = Vec::new();
    let start = Instant::now();
    let code = rocketgram_cli::run(cli, &mut printed).map_err(|e| format!("{e:#}"))?;
    let elapsed = start.elapsed();
    let text = String::from_utf8_lossy(&printed).into_owned();
    if code != ExitCode::SUCCESS {
        return Err(format!("`{}` failed:\n{text}", args.join(" ")));
    }
    Ok((elapsed, text))
}

fn median_s(times: &[Duration]) -> f64 {
    let mut s: Vec<f64> = times.iter().map(Duration::as_secs_f64).collect();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

fn main() {
    let catalog = rb::or_exit("catalogue", rocketgram_tests::catalog::dir());
    let tmp = rb::or_exit(
        "catalogue",
        tempfile::tempdir().map_err(|e| format!("no temporary folder: {e}")),
    );
    let out = tmp.path().join("aerotech.mcap");
    let n = rayon::current_num_threads();
    let settings = [("all_cores", None), ("one_thread", Some(1))];
    let mut c = rb::criterion();
    let mut medians = Vec::new();
    let mut group = c.benchmark_group("catalogue");
    // One run per sample: the warm-up stops after its first run, the measurement time is
    // short enough for one run per sample (criterion then warns that it wanted more time).
    group
        .sample_size(SAMPLES)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_millis(1));
    for (name, threads) in settings {
        let args = args(&catalog, &out, threads);
        let times = RefCell::new(Vec::new());
        let printed = RefCell::new(String::new());
        group.bench_function(BenchmarkId::new(cases::MANUFACTURER, name), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let (t, text) = rb::or_exit("catalogue", run_once(&args));
                    times.borrow_mut().push(t);
                    *printed.borrow_mut() = text;
                    total += t;
                }
                total
            });
        });
        eprint!("catalogue/{name}: {}", printed.borrow());
        medians.push(median_s(&times.borrow()));
    }
    group.finish();
    let (t_n, t_1) = (medians[0], medians[1]);
    let pairs = if rb::quick() { 1 } else { PAIRS };
    let mut paired: Vec<f64> = (0..pairs)
        .map(|_| {
            let run =
                |threads| rb::or_exit("catalogue", run_once(&args(&catalog, &out, threads))).0;
            let t1 = run(Some(1)).as_secs_f64();
            let tn = run(None).as_secs_f64();
            rb::parallel_efficiency(t1, tn, n)
        })
        .collect();
    paired.sort_by(f64::total_cmp);
    let rss = rb::peak_rss_bytes().map_or_else(
        || "unknown (no /proc/self/status)".to_owned(),
        |b| format!("{:.0} MB", b as f64 / 1e6),
    );
    println!(
        "catalogue: {} {} median {t_n:.2} s on {n} threads, {t_1:.2} s on 1 thread; parallel \
         efficiency t1 / (n tn) = {:.1} %; peak RSS (VmHWM) {rss}",
        cases::MANUFACTURER,
        if rb::quick() {
            "(quick: 3 motors)"
        } else {
            "folder"
        },
        100.0 * rb::parallel_efficiency(t_1, t_n, n)
    );
    println!(
        "catalogue: paired efficiency over {pairs} alternating runs: median {:.1} % (from {:.1} \
         to {:.1} %)",
        100.0 * paired[paired.len() / 2],
        100.0 * paired[0],
        100.0 * paired[paired.len() - 1]
    );
    c.final_summary();
}
