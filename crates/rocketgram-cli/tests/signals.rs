//! The `rocketgram` binary stopped by real signals (sent with `kill`): `nomograms` exits with
//! 130 on SIGINT and 143 on SIGTERM, leaves no `.part` temporary file and no results file;
//! `guide` stops between motors the same way. Unix only (signals).
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::catalog;

fn rocketgram(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_rocketgram"))
        .arg("--catalog")
        .arg(catalog())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn kill(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// Files of `dir` whose name ends with `suffix`.
fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect()
}

/// Waits (at most `limit`) until `ready` holds.
fn wait_for(limit: Duration, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(start.elapsed() < limit, "timed out");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for the child to end (at most `limit`) and returns its exit code and stderr.
fn finish(mut child: Child, limit: Duration) -> (Option<i32>, String) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
            return (status.code(), err);
        }
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("did not stop within {limit:?} of the signal");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn nomograms_stop_cleanly(signal: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("all.mcap");
    let child = rocketgram(&[
        "nomograms",
        "--manufacturer",
        "AeroTech",
        "--threads",
        "1",
        "--no-progress",
        "-o",
        out.to_str().unwrap(),
    ]);
    // The run is under way once its temporary file exists.
    wait_for(Duration::from_secs(60), || {
        !files_ending(dir.path(), ".part").is_empty()
    });
    std::thread::sleep(Duration::from_millis(300));
    kill(&child, signal);
    let (status, stderr) = finish(child, Duration::from_secs(20));
    assert_eq!(status, Some(code), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert_eq!(files_ending(dir.path(), ".part"), Vec::<PathBuf>::new());
    assert!(!out.exists());
}

#[test]
fn nomograms_stop_on_sigint_with_130_and_nothing_left() {
    nomograms_stop_cleanly("-INT", 130);
}

#[test]
fn nomograms_stop_on_sigterm_with_143_and_nothing_left() {
    nomograms_stop_cleanly("-TERM", 143);
}

#[test]
fn guide_stops_on_sigint() {
    // Every motor that fits a 29 mm mount with the largest Monte Carlo run: minutes of work.
    let child = rocketgram(&[
        "guide",
        "--dry-mass",
        "1kg",
        "--diameter",
        "54mm",
        "--mount-diameter",
        "29mm",
        "--cd",
        "0.5",
        "--monte-carlo",
        "100000",
    ]);
    std::thread::sleep(Duration::from_secs(2));
    kill(&child, "-INT");
    let (status, stderr) = finish(child, Duration::from_secs(30));
    assert_eq!(status, Some(130), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
}
