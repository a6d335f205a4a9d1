//! Issue 14, item 3: a system that cannot start another thread gets an error, never a panic.
//! The binary runs `nomograms` under every small limit on the number of threads
//! (`RLIMIT_NPROC`, set by util-linux's `prlimit`; as root, whom the limit does not bind, the
//! run is made as `nobody` with `setpriv`), so each place that starts threads fails in turn:
//! rayon's global pool, the command's worker, the batch's pool and its feeder threads.
#![cfg(target_os = "linux")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Command;

mod common;

/// One C6 data file of the real catalogue: the smallest catalogue that runs a batch.
const C6_FILE: &str = "Estes Industries/C6_5f4294d20002e900000004e7.eng";

fn is_root() -> bool {
    let out = Command::new("id").arg("-u").output().unwrap();
    String::from_utf8_lossy(&out.stdout).trim() == "0"
}

/// `rocketgram nomograms` on the folder `dir`, with at most `nproc` threads if given; its exit
/// code and stderr.
fn nomograms(dir: &Path, nproc: Option<usize>, n: usize) -> (Option<i32>, String) {
    let binary = dir.join("rocketgram");
    let args = [
        "--catalog".to_owned(),
        dir.join("cat").display().to_string(),
        "nomograms".to_owned(),
        "--motor".to_owned(),
        "C6".to_owned(),
        "--grid".to_owned(),
        "8".to_owned(),
        "--threads".to_owned(),
        "4".to_owned(),
        "--no-progress".to_owned(),
        "-o".to_owned(),
        dir.join(format!("out-{n}.mcap")).display().to_string(),
    ];
    let mut line: Vec<String> = Vec::new();
    if let Some(n) = nproc {
        line.extend([
            "prlimit".to_owned(),
            format!("--nproc={n}"),
            "--".to_owned(),
        ]);
    }
    if is_root() {
        let nobody = [
            "setpriv",
            "--reuid=65534",
            "--regid=65534",
            "--clear-groups",
            "--",
        ];
        line.extend(nobody.map(str::to_owned));
    }
    line.push(binary.display().to_string());
    let mut command = Command::new(&line[0]);
    command.args(&line[1..]).args(args);
    let out = command
        .output()
        .expect("prlimit and setpriv (util-linux) run");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn every_thread_limit_gives_an_error_or_a_result_never_a_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // Open to `nobody`: the folder, a copy of the binary and a one-motor catalogue.
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o777)).unwrap();
    std::fs::copy(env!("CARGO_BIN_EXE_rocketgram"), dir.join("rocketgram")).unwrap();
    std::fs::create_dir_all(dir.join("cat/Estes")).unwrap();
    std::fs::copy(
        common::catalog().join(C6_FILE),
        dir.join("cat/Estes/C6.eng"),
    )
    .unwrap();
    for path in [
        dir.join("cat"),
        dir.join("cat/Estes"),
        dir.join("cat/Estes/C6.eng"),
    ] {
        let mode = if path.is_dir() { 0o755 } else { 0o644 };
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
    }

    let (code, err) = nomograms(dir, None, 0);
    assert_eq!(code, Some(0), "without a limit the run succeeds: {err}");

    // Threads started by a run: the main one, the global pool (one per core), the command's
    // worker, the batch's pool (4) and its feeders (4); a few more limits for margin.
    let cores = std::thread::available_parallelism().map_or(2, usize::from);
    let mut failures = Vec::new();
    for nproc in 1..=cores + 14 {
        let (code, err) = nomograms(dir, Some(nproc), nproc);
        assert!(!err.contains("panicked"), "RLIMIT_NPROC {nproc}: {err}");
        match code {
            Some(0) => {}
            Some(1) => {
                assert!(err.contains("cannot start"), "RLIMIT_NPROC {nproc}: {err}");
                assert!(
                    !dir.join(format!("out-{nproc}.mcap")).exists(),
                    "nothing written"
                );
                failures.push(err);
            }
            other => panic!("RLIMIT_NPROC {nproc}: exit {other:?}: {err}"),
        }
    }
    for place in [
        "cannot start the worker threads",
        "cannot start a worker thread:",
        "cannot start a worker thread of the batch",
    ] {
        assert!(
            failures.iter().any(|e| e.contains(place)),
            "no limit made `{place}` happen: {failures:#?}"
        );
    }
}
