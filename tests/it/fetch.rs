//! `rocketgram catalog fetch` end to end against a local stand-in of the ThrustCurve.org API.
//!
//! The server listens on 127.0.0.1 (port 0) and answers `metadata.json`, `search.json` and
//! `download.json` in the API's documented shapes (thrustcurve-api.yaml), built at test time
//! from the shared real catalogue: null fields left out as the API does, data files Base64.
//! Nothing else is ever contacted. Every server stops by itself after a deadline.
#![allow(clippy::unwrap_used)] // test helpers: a failed unwrap is a failed test

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use base64::Engine as _;
use clap::Parser as _;
use rocketgram_cli::Cli;
use rocketgram_io::catalog::Catalog;
use rocketgram_io::fetch::{FetchEvent, FetchFailure, FetchOptions, FetchReport, fetch_catalog};
use rocketgram_io::metadata::{ManufacturersFile, MotorsFile, SimfilesFile};
use serde_json::{Value, json};

use crate::shared_catalog;

/// The shared catalogue, loaded once: raw metadata JSON and every data file by simfile id.
struct Source {
    motors: BTreeMap<String, Value>,
    simfiles: BTreeMap<String, Value>,
    manufacturers: Value,
    /// simfileId -> (path relative to the catalogue, bytes).
    files: BTreeMap<String, (PathBuf, Vec<u8>)>,
}

fn source() -> &'static Source {
    static SOURCE: OnceLock<Source> = OnceLock::new();
    SOURCE.get_or_init(|| {
        let dir = shared_catalog();
        let read = |name: &str| -> Value {
            serde_json::from_slice(&std::fs::read(dir.join(name)).unwrap()).unwrap()
        };
        let motors =
            serde_json::from_value(read("motors_metadata.json")["motors"].clone()).unwrap();
        let simfiles = serde_json::from_value(read("simfile_to_motor.json")).unwrap();
        let manufacturers = read("manufacturers.json")["manufacturers"].clone();
        let mut files = BTreeMap::new();
        for folder in std::fs::read_dir(&dir).unwrap() {
            let folder = folder.unwrap().path();
            if !folder.is_dir() {
                continue;
            }
            for file in std::fs::read_dir(&folder).unwrap() {
                let path = file.unwrap().path();
                let stem = path.file_stem().unwrap().to_str().unwrap();
                let id = stem.rsplit_once('_').unwrap().1.to_owned();
                let rel = path.strip_prefix(&dir).unwrap().to_owned();
                files.insert(id, (rel, std::fs::read(&path).unwrap()));
            }
        }
        Source {
            motors,
            simfiles,
            manufacturers,
            files,
        }
    })
}

/// Motor ids of one manufacturer (full name as in the metadata).
fn motor_ids(manufacturer: &str) -> BTreeSet<String> {
    source()
        .motors
        .iter()
        .filter(|(_, m)| m["manufacturer"] == manufacturer)
        .map(|(id, _)| id.clone())
        .collect()
}

/// Simfile ids of a set of motors.
fn simfile_ids(motors: &BTreeSet<String>) -> BTreeSet<String> {
    source()
        .simfiles
        .iter()
        .filter(|(_, s)| motors.contains(s["motorId"].as_str().unwrap()))
        .map(|(id, _)| id.clone())
        .collect()
}

/// A JSON object without its null fields ("only fields with values will be returned").
fn without_nulls(v: &Value) -> Value {
    let mut v = v.clone();
    if let Value::Object(map) = &mut v {
        map.retain(|_, x| !x.is_null());
    }
    v
}

/// Faults the server injects.
#[derive(Debug, Clone, Default)]
struct Faults {
    /// The first N requests (any endpoint) answer 503.
    fail_first: usize,
    /// Every request answers this status.
    always: Option<u16>,
    /// After this many answered download requests, every download answers 500.
    downloads_ok: Option<usize>,
    /// The first N download responses are cut off in the middle of the body.
    truncate_downloads: usize,
    /// The first request is answered only after this delay.
    delay_first: Option<Duration>,
    /// Search results announce `dataFiles` 2^64 - 1 for this motor id.
    huge_data_files: Option<String>,
    /// Search results announce one data file for every motor that has any.
    understate_data_files: bool,
    /// The first download result of each response has an integer `simfileId`.
    integer_simfile_id: bool,
    /// The data of this simfile id are not a motor file.
    junk_data: Option<String>,
    /// `metadata.json` redirects to another host.
    redirect: bool,
}

/// Requests the server saw, by endpoint.
#[derive(Debug, Default)]
struct Counts {
    total: AtomicUsize,
    metadata: AtomicUsize,
    search: AtomicUsize,
    download: AtomicUsize,
}

/// A local API server on its own thread; stops when dropped, or by itself after 60 s.
struct Server {
    url: String,
    counts: Arc<Counts>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Server {
    fn start(faults: Faults) -> Self {
        let server = tiny_http::Server::http("127.0.0.1:0").unwrap();
        let port = server.server_addr().to_ip().unwrap().port();
        let counts = Arc::new(Counts::default());
        let stop = Arc::new(AtomicBool::new(false));
        let (c, s) = (Arc::clone(&counts), Arc::clone(&stop));
        let faults = Mutex::new(faults);
        let thread = std::thread::spawn(move || {
            let deadline = Instant::now() + Duration::from_secs(60);
            while !s.load(Ordering::SeqCst) && Instant::now() < deadline {
                if c.total.load(Ordering::SeqCst) > 5_000 {
                    break;
                }
                match server.recv_timeout(Duration::from_millis(20)) {
                    Ok(Some(request)) => handle(request, &c, &mut faults.lock().unwrap()),
                    Ok(None) => {}
                    Err(_) => break,
                }
            }
        });
        Self {
            url: format!("http://127.0.0.1:{port}/api/v1"),
            counts,
            stop,
            thread: Some(thread),
        }
    }

    fn count(&self, which: fn(&Counts) -> &AtomicUsize) -> usize {
        which(&self.counts).load(Ordering::SeqCst)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn json_response(body: &Value, status: u16) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    tiny_http::Response::from_data(serde_json::to_vec(body).unwrap())
        .with_status_code(status)
        .with_header(
            "Content-Type: application/json"
                .parse::<tiny_http::Header>()
                .unwrap(),
        )
}

fn handle(mut request: tiny_http::Request, counts: &Counts, faults: &mut Faults) {
    let n = counts.total.fetch_add(1, Ordering::SeqCst);
    if n == 0 {
        if let Some(d) = faults.delay_first {
            std::thread::sleep(d);
        }
    }
    let mut body = String::new();
    let _ = request.as_reader().read_to_string(&mut body);
    let body: Value = serde_json::from_str(&body).unwrap_or(Value::Null);
    let endpoint = request.url().split('?').next().unwrap_or("").to_owned();
    let method = request.method().as_str().to_owned();
    let counter = match endpoint.as_str() {
        "/api/v1/metadata.json" => Some(&counts.metadata),
        "/api/v1/search.json" => Some(&counts.search),
        "/api/v1/download.json" => Some(&counts.download),
        _ => None,
    };
    let seen = counter.map_or(0, |c| c.fetch_add(1, Ordering::SeqCst));
    if let Some(status) = faults.always {
        let _ = request.respond(json_response(&json!({"error": "no"}), status));
        return;
    }
    if n < faults.fail_first {
        let _ = request.respond(json_response(&json!({"error": "busy"}), 503));
        return;
    }
    if faults.redirect && endpoint == "/api/v1/metadata.json" {
        let _ = request.respond(
            tiny_http::Response::from_data(Vec::new())
                .with_status_code(302)
                .with_header(
                    "Location: http://elsewhere.example/api/v1/metadata.json"
                        .parse::<tiny_http::Header>()
                        .unwrap(),
                ),
        );
        return;
    }
    let is_download = endpoint == "/api/v1/download.json";
    if is_download && faults.downloads_ok.is_some_and(|ok| seen >= ok) {
        let _ = request.respond(json_response(&json!({"error": "broken"}), 500));
        return;
    }
    let (status, answer) = match (method.as_str(), endpoint.as_str()) {
        ("GET", "/api/v1/metadata.json") => (
            200,
            json!({"manufacturers": source().manufacturers, "types": ["SU", "reload", "hybrid"]}),
        ),
        ("POST", "/api/v1/search.json") => tamper_search(search(&body), faults),
        ("POST", "/api/v1/download.json") => tamper_download(download(&body), faults),
        _ => (404, json!({"error": "not found"})),
    };
    if is_download && faults.truncate_downloads > 0 {
        faults.truncate_downloads -= 1;
        let bytes = serde_json::to_vec(&answer).unwrap();
        let mut w = request.into_writer();
        let _ = write!(
            w,
            "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\
             Connection: close\r\n\r\n",
            bytes.len()
        );
        let _ = w.write_all(&bytes[..bytes.len() / 2]);
        let _ = w.flush();
        return;
    }
    let _ = request.respond(json_response(&answer, status));
}

/// The search answer with the faults' hostile counts.
fn tamper_search((status, mut answer): (u16, Value), faults: &Faults) -> (u16, Value) {
    if let Some(results) = answer["results"].as_array_mut() {
        for r in results {
            if faults.huge_data_files.as_deref() == r["motorId"].as_str() {
                r["dataFiles"] = json!(u64::MAX);
            } else if faults.understate_data_files && r["dataFiles"].as_u64() > Some(1) {
                r["dataFiles"] = json!(1);
            }
        }
    }
    (status, answer)
}

/// The download answer with the faults' hostile entries.
fn tamper_download((status, mut answer): (u16, Value), faults: &Faults) -> (u16, Value) {
    if let Some(results) = answer["results"].as_array_mut() {
        if faults.integer_simfile_id {
            if let Some(first) = results.first_mut() {
                first["simfileId"] = json!(12345);
            }
        }
        for r in results {
            if faults.junk_data.as_deref() == r["simfileId"].as_str() {
                r["data"] = json!(base64::engine::general_purpose::STANDARD.encode("<html>nope"));
            }
        }
    }
    (status, answer)
}

fn search(body: &Value) -> (u16, Value) {
    let Some(wanted) = body["manufacturer"].as_str() else {
        return (400, json!({"error": "no criteria"}));
    };
    let results: Vec<Value> = source()
        .motors
        .values()
        .filter(|m| m["manufacturer"] == wanted || m["manufacturerAbbrev"] == wanted)
        .map(without_nulls)
        .collect();
    let mut criteria = json!({"name": "manufacturer", "value": wanted, "matches": results.len()});
    if results.is_empty() {
        criteria["error"] = json!(format!("Invalid manufacturer value \"{wanted}\"."));
    }
    let max = body["maxResults"].as_u64().unwrap_or(20) as usize;
    let matches = results.len();
    let results: Vec<Value> = results.into_iter().take(max).collect();
    (
        200,
        json!({"criteria": [criteria], "matches": matches, "results": results}),
    )
}

fn download(body: &Value) -> (u16, Value) {
    let Some(ids) = body["motorIds"].as_array() else {
        return (400, json!({"error": "motorIds required"}));
    };
    let ids: BTreeSet<&str> = ids.iter().filter_map(Value::as_str).collect();
    let max = body["maxResults"].as_u64().unwrap_or(20) as usize;
    let results: Vec<Value> = source()
        .simfiles
        .iter()
        .filter(|(_, s)| ids.contains(s["motorId"].as_str().unwrap()))
        .take(max)
        .map(|(id, s)| {
            let mut r = without_nulls(s);
            r["simfileId"] = json!(id);
            r["data"] =
                json!(base64::engine::general_purpose::STANDARD.encode(&source().files[id].1));
            r
        })
        .collect();
    (200, json!({"results": results}))
}

fn options(server_url: &str, manufacturer: &str, dest: &Path) -> FetchOptions {
    let mut o = FetchOptions::new(vec![manufacturer.to_owned()], dest);
    o.base_url = server_url.to_owned();
    o.retries = 3;
    o.backoff = Duration::from_millis(5);
    o.timeout = Duration::from_secs(10);
    o
}

fn fetch(o: &FetchOptions) -> (rocketgram_io::Result<FetchReport>, Vec<FetchEvent>) {
    let mut events = Vec::new();
    let r = fetch_catalog(o, &mut |e| events.push(e));
    (r, events)
}

/// Every file under `dir`, relative, except the three metadata files.
fn data_files(dir: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_owned();
                if rel.parent() != Some(Path::new("")) || !rel.to_str().unwrap().ends_with(".json")
                {
                    out.insert(rel);
                }
            }
        }
    }
    out
}

/// The dest holds exactly the source files of `simfiles`, byte for byte, same paths, and the
/// metadata of exactly `motors` and `simfiles`, equal to the source's.
fn assert_tree_matches(dest: &Path, motors: &BTreeSet<String>, simfiles: &BTreeSet<String>) {
    let src = source();
    let expected: BTreeSet<PathBuf> = simfiles.iter().map(|id| src.files[id].0.clone()).collect();
    assert_eq!(data_files(dest), expected);
    for id in simfiles {
        let (rel, bytes) = &src.files[id];
        assert!(
            std::fs::read(dest.join(rel)).unwrap() == *bytes,
            "{} differs",
            rel.display()
        );
    }
    let got: MotorsFile = read_json(&dest.join("motors_metadata.json"));
    let want: MotorsFile = serde_json::from_value(json!({"motors": motors
        .iter()
        .map(|id| (id.clone(), src.motors[id].clone()))
        .collect::<serde_json::Map<_, _>>()}))
    .unwrap();
    assert_eq!(got, want);
    let got: SimfilesFile = read_json(&dest.join("simfile_to_motor.json"));
    let want: SimfilesFile = simfiles
        .iter()
        .map(|id| {
            (
                id.clone(),
                serde_json::from_value(src.simfiles[id].clone()).unwrap(),
            )
        })
        .collect();
    assert_eq!(got, want);
    let got: ManufacturersFile = read_json(&dest.join("manufacturers.json"));
    let want: ManufacturersFile =
        serde_json::from_value(json!({"manufacturers": src.manufacturers})).unwrap();
    assert_eq!(got, want);
}

/// The shared catalogue loaded by the catalogue loader, once.
fn source_catalog() -> &'static Catalog {
    static CATALOG: OnceLock<Catalog> = OnceLock::new();
    CATALOG.get_or_init(|| Catalog::open(&shared_catalog()).unwrap())
}

/// The loader's motors of `folders`, as JSON with the catalogue root cut out of every path.
fn loaded_motors(cat: &Catalog, folders: &BTreeSet<&str>) -> Vec<Value> {
    let root = format!("{}/", cat.root().display());
    cat.motors()
        .iter()
        .filter(|m| folders.contains(m.folder.as_str()))
        .map(|m| {
            serde_json::from_str(&serde_json::to_string(m).unwrap().replace(&root, "")).unwrap()
        })
        .collect()
}

/// The loader reads the fetched tree to exactly the motors it reads from the source folders.
fn assert_loads_like_source(dest: &Path, folders: &[&str]) {
    let folders: BTreeSet<&str> = folders.iter().copied().collect();
    let fetched = Catalog::open(dest).unwrap();
    assert!(fetched.rejected().is_empty(), "{:?}", fetched.rejected());
    let want = loaded_motors(source_catalog(), &folders);
    let got = loaded_motors(&fetched, &folders);
    assert!(!want.is_empty());
    assert_eq!(
        got.len(),
        fetched.motors().len(),
        "no motor outside {folders:?}"
    );
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g, w);
    }
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> T {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn fetch_estes_reproduces_the_source_tree() {
    let server = Server::start(Faults::default());
    let dest = tempfile::tempdir().unwrap();
    let motors = motor_ids("Estes Industries");
    let simfiles = simfile_ids(&motors);
    let (report, events) = fetch(&options(&server.url, "Estes", dest.path()));
    let report = report.unwrap();
    assert_tree_matches(dest.path(), &motors, &simfiles);
    assert_loads_like_source(dest.path(), &["Estes Industries"]);
    assert_eq!(report.motors, motors.len());
    assert_eq!(report.files, simfiles.len());
    assert_eq!(report.downloaded, simfiles.len());
    assert_eq!((report.skipped, report.failed), (0, 0));
    assert_eq!(report.manufacturers, ["Estes Industries"]);
    // One metadata, one search, ceil(motors with files / 20) downloads.
    let with_files = motors
        .iter()
        .filter(|m| source().motors[*m]["dataFiles"] != 0)
        .count();
    assert_eq!(server.count(|c| &c.download), with_files.div_ceil(20));
    assert_eq!(report.requests, server.count(|c| &c.total));
    let last = events.iter().rev().find_map(|e| match e {
        FetchEvent::Progress { done, total, .. } => Some((*done, *total)),
        _ => None,
    });
    assert_eq!(last, Some((simfiles.len(), simfiles.len())));
}

#[test]
fn second_fetch_downloads_nothing() {
    let server = Server::start(Faults::default());
    let dest = tempfile::tempdir().unwrap();
    let o = options(&server.url, "Loki Research", dest.path());
    let first = fetch(&o).0.unwrap();
    let downloads = server.count(|c| &c.download);
    let n = simfile_ids(&motor_ids("Loki Research")).len();
    assert_eq!(first.downloaded, n);
    let modified = std::fs::metadata(dest.path().join("motors_metadata.json"))
        .unwrap()
        .modified()
        .unwrap();
    let second = fetch(&o).0.unwrap();
    assert_eq!(
        server.count(|c| &c.download),
        downloads,
        "no download request"
    );
    assert_eq!(
        (second.downloaded, second.skipped, second.failed),
        (0, n, 0)
    );
    let again = std::fs::metadata(dest.path().join("motors_metadata.json"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(modified, again, "unchanged metadata is not rewritten");
}

#[test]
fn fetch_all_of_aerotech_in_seconds() {
    let server = Server::start(Faults::default());
    let dest = tempfile::tempdir().unwrap();
    let motors = motor_ids("AeroTech");
    let simfiles = simfile_ids(&motors);
    let start = Instant::now();
    let report = fetch(&options(&server.url, "AeroTech", dest.path()))
        .0
        .unwrap();
    let took = start.elapsed();
    assert_eq!(report.downloaded, simfiles.len());
    assert_tree_matches(dest.path(), &motors, &simfiles);
    assert_loads_like_source(dest.path(), &["AeroTech"]);
    assert!(took < Duration::from_secs(20), "{took:?}");
    eprintln!("AeroTech: {} files in {took:?}", report.downloaded);
}

#[test]
fn manufacturers_fetched_one_after_another_share_the_folder() {
    // Punctuated names (folder `Public Missiles Ltd`, `RATT Works`) and fractional
    // common names (`1/2A6` -> `12A6_...`).
    let server = Server::start(Faults::default());
    let dest = tempfile::tempdir().unwrap();
    let mut motors = BTreeSet::new();
    for (given, name) in [
        ("PML", "Public Missiles, Ltd."),
        ("R.A.T.T. Works", "R.A.T.T. Works"),
        ("apogee components", "Apogee Components"),
    ] {
        let report = fetch(&options(&server.url, given, dest.path())).0.unwrap();
        assert_eq!(report.manufacturers, [name]);
        motors.extend(motor_ids(name));
        assert_tree_matches(dest.path(), &motors, &simfile_ids(&motors));
    }
    assert_loads_like_source(
        dest.path(),
        &["Public Missiles Ltd", "RATT Works", "Apogee Components"],
    );
    assert!(dest.path().join("RATT Works").is_dir());
    assert!(dest.path().join("Public Missiles Ltd").is_dir());
}

#[test]
fn transient_errors_are_retried() {
    let server = Server::start(Faults {
        fail_first: 3,
        truncate_downloads: 1,
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let motors = motor_ids("Loki Research");
    let simfiles = simfile_ids(&motors);
    let mut o = options(&server.url, "Loki", dest.path());
    // The cut-off body stalls (the server keeps the socket open) until the request timeout.
    o.timeout = Duration::from_millis(800);
    let (report, events) = fetch(&o);
    let report = report.unwrap();
    assert_tree_matches(dest.path(), &motors, &simfiles);
    assert_eq!(report.failed, 0);
    let retries: Vec<String> = events
        .iter()
        .filter_map(|e| match e {
            FetchEvent::Retry { reason, .. } => Some(reason.clone()),
            _ => None,
        })
        .collect();
    // Three 503s on metadata.json, then one cut-off download body.
    assert_eq!(retries.len(), 4, "{retries:?}");
    assert!(
        retries[..3].iter().all(|r| r.starts_with("HTTP 503")),
        "{retries:?}"
    );
    assert_eq!(report.requests, server.count(|c| &c.total));
}

#[test]
fn a_timeout_is_retried() {
    let server = Server::start(Faults {
        delay_first: Some(Duration::from_millis(1500)),
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let mut o = options(&server.url, "Roadrunner Rocketry", dest.path());
    o.timeout = Duration::from_millis(400);
    let (report, events) = fetch(&o);
    let report = report.unwrap();
    let motors = motor_ids("Roadrunner Rocketry");
    assert_tree_matches(dest.path(), &motors, &simfile_ids(&motors));
    assert!(report.is_complete());
    assert!(
        matches!(&events[0], FetchEvent::Retry { reason, attempt: 2, .. } if reason.contains("no answer")),
        "{:?}",
        events[0]
    );
}

#[test]
fn persistent_503_fails_after_the_retries() {
    let server = Server::start(Faults {
        fail_first: 100,
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let mut o = options(&server.url, "Estes", dest.path());
    o.retries = 2;
    let err = fetch(&o).0.unwrap_err().to_string();
    assert!(
        err.contains(&format!("{}/metadata.json", server.url)),
        "{err}"
    );
    assert!(
        err.contains("HTTP 503") && err.contains("after 3 attempts"),
        "{err}"
    );
    assert_eq!(server.count(|c| &c.total), 3);
    assert!(std::fs::read_dir(dest.path()).unwrap().next().is_none());
}

#[test]
fn permanent_404_is_a_clear_error_without_retries() {
    let server = Server::start(Faults {
        always: Some(404),
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let err = fetch(&options(&server.url, "Estes", dest.path()))
        .0
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!("{}/metadata.json: HTTP 404 Not Found", server.url)),
        "{err}"
    );
    assert_eq!(server.count(|c| &c.total), 1);
}

#[test]
fn unknown_manufacturer_lists_the_known_ones() {
    let server = Server::start(Faults::default());
    let dest = tempfile::tempdir().unwrap();
    let err = fetch(&options(&server.url, "Estus", dest.path()))
        .0
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown manufacturer \"Estus\""), "{err}");
    for m in source().manufacturers.as_array().unwrap() {
        let entry = format!(
            "{} ({})",
            m["name"].as_str().unwrap(),
            m["abbrev"].as_str().unwrap()
        );
        assert!(err.contains(&entry), "{entry} missing in {err}");
    }
    assert_eq!(server.count(|c| &c.search), 0);
}

#[test]
fn offline_names_the_url_and_what_to_do() {
    // A port that was just free and is closed now.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let tmp = tempfile::tempdir().unwrap();
    let dest = tmp.path().join("catalog");
    let o = options(&format!("http://127.0.0.1:{port}/api/v1"), "Estes", &dest);
    let (result, events) = fetch(&o);
    let err = result.unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("http://127.0.0.1:{port}/api/v1/metadata.json: ")),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "cannot reach 127.0.0.1:{port} (connection refused)"
        )),
        "{err}"
    );
    assert!(
        err.contains("check the network connection") && err.contains("--catalog DIR"),
        "{err}"
    );
    assert_eq!(events.len(), 3, "3 retries announced: {events:?}");
    assert!(!dest.exists());
}

#[test]
fn interrupted_fetch_leaves_only_complete_files_and_resumes() {
    let motors = motor_ids("Loki Research");
    let simfiles = simfile_ids(&motors);
    let dest = tempfile::tempdir().unwrap();
    let broken = Server::start(Faults {
        downloads_ok: Some(2),
        ..Faults::default()
    });
    let mut o = options(&broken.url, "Loki", dest.path());
    o.batch_size = 10;
    o.retries = 1;
    let report = fetch(&o).0.unwrap();
    assert_eq!(
        broken.count(|c| &c.download),
        3 + 1,
        "2 good, then 1 + 1 retry"
    );
    assert!(report.failed > 0 && report.downloaded > 0, "{report:?}");
    assert_eq!(report.downloaded + report.failed, simfiles.len());
    assert!(
        matches!(&report.failures[0], FetchFailure::Request { reason, lost, .. }
            if reason.contains("HTTP 500") && *lost > 0 && *lost <= report.failed),
        "{:?}",
        report.failures
    );
    assert!(report.failures[0].to_string().contains("HTTP 500"));
    // Only complete files: each is byte-identical to its source, nothing temporary, and the
    // metadata lists exactly the files present.
    let present = data_files(dest.path());
    assert_eq!(present.len(), report.downloaded);
    let src = source();
    let by_path: BTreeMap<&PathBuf, (&String, &Vec<u8>)> =
        src.files.iter().map(|(id, (p, b))| (p, (id, b))).collect();
    let mut ids = BTreeSet::new();
    for rel in &present {
        let (id, bytes) = by_path
            .get(rel)
            .unwrap_or_else(|| panic!("stray {}", rel.display()));
        assert!(std::fs::read(dest.path().join(rel)).unwrap() == **bytes);
        ids.insert((*id).clone());
    }
    let listed: SimfilesFile = read_json(&dest.path().join("simfile_to_motor.json"));
    assert_eq!(listed.keys().cloned().collect::<BTreeSet<_>>(), ids);
    drop(broken);

    // Resumed against a healthy server: only the missing files are downloaded.
    let healthy = Server::start(Faults::default());
    o.base_url = healthy.url.clone();
    let resumed = fetch(&o).0.unwrap();
    assert_eq!(resumed.downloaded, simfiles.len() - report.downloaded);
    assert_eq!(resumed.skipped, report.downloaded);
    assert_tree_matches(dest.path(), &motors, &simfiles);
}

#[test]
fn cli_fetch_downloads_and_summarises() {
    let server = Server::start(Faults::default());
    let tmp = tempfile::tempdir().unwrap();
    let dest = tmp.path().join("cat");
    let mut out = Vec::new();
    let cli = Cli::parse_from([
        "rocketgram",
        "catalog",
        "fetch",
        "--manufacturer",
        "Estes",
        "--manufacturer",
        "Quest",
        "--dest",
        dest.to_str().unwrap(),
        "--api-url",
        &server.url,
    ]);
    let code = rocketgram_cli::run(cli, &mut out).unwrap();
    let out = String::from_utf8(out).unwrap();
    assert_eq!(code, std::process::ExitCode::SUCCESS, "{out}");
    let mut motors = motor_ids("Estes Industries");
    motors.extend(motor_ids("Quest Aerospace"));
    let simfiles = simfile_ids(&motors);
    assert_tree_matches(&dest, &motors, &simfiles);
    let n = simfiles.len();
    assert!(
        out.contains(&format!(
            "{} motors, {n} data files: {n} downloaded, 0 already present, 0 failed",
            motors.len()
        )),
        "{out}"
    );
    assert!(out.contains("Quest Aerospace: "), "{out}");
}

#[test]
fn cli_fetch_defaults_to_the_catalog_folder_and_fails_on_lost_files() {
    let server = Server::start(Faults {
        downloads_ok: Some(0),
        ..Faults::default()
    });
    let tmp = tempfile::tempdir().unwrap();
    let mut out = Vec::new();
    let cli = Cli::parse_from([
        "rocketgram",
        "--catalog",
        tmp.path().to_str().unwrap(),
        "catalog",
        "fetch",
        "-m",
        "Roadrunner",
        "-m",
        "Estes",
        "--retries",
        "0",
        "--api-url",
        &server.url,
    ]);
    let code = rocketgram_cli::run(cli, &mut out).unwrap();
    let out = String::from_utf8(out).unwrap();
    assert_eq!(code, std::process::ExitCode::FAILURE, "{out}");
    assert!(out.contains("failed: Roadrunner Rocketry: "), "{out}");
    assert_eq!(server.count(|c| &c.download), 1, "--retries 0");
    // The download failure stops the run: Estes is not searched, and says so.
    assert_eq!(server.count(|c| &c.search), 1);
    assert!(
        out.contains("failed: Estes Industries: not fetched"),
        "{out}"
    );
    // Metadata of the motors found is kept in --catalog; no data file was written.
    assert!(tmp.path().join("motors_metadata.json").is_file());
    assert!(data_files(tmp.path()).is_empty());
}

/// Issue 14, item 11 (and the fetch part of 12): a `dataFiles` of 2^64 - 1 is ignored with a
/// warning instead of wrapping the sums; a download entry with an integer `simfileId` is
/// skipped alone instead of failing the batch; data that do not parse as a motor file are not
/// saved; the progress never exceeds its total when the download returns more files than the
/// search announced; a redirect is not followed; a password in the API URL is never printed.
#[test]
fn hostile_counts_entries_and_redirects_are_handled() {
    let motors = motor_ids("Loki Research");
    let simfiles = simfile_ids(&motors);
    let src = source();
    // A motor with two or more files (for the understated count) and one other simfile.
    let huge = motors
        .iter()
        .find(|m| src.motors[*m]["dataFiles"].as_u64() >= Some(1))
        .unwrap()
        .clone();
    let huge_files = simfile_ids(&BTreeSet::from([huge.clone()]));
    let junk = simfiles
        .iter()
        .rev()
        .find(|id| !huge_files.contains(*id))
        .unwrap()
        .clone();
    let server = Server::start(Faults {
        huge_data_files: Some(huge.clone()),
        integer_simfile_id: true,
        junk_data: Some(junk.clone()),
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let (report, events) = fetch(&options(&server.url, "Loki", dest.path()));
    let report = report.unwrap();
    let warnings: Vec<&String> = events
        .iter()
        .filter_map(|e| match e {
            FetchEvent::Warning(w) => Some(w),
            _ => None,
        })
        .collect();
    assert!(
        warnings.iter().any(|w| w.contains(&huge)
            && w.contains(&u64::MAX.to_string())
            && w.contains(&rocketgram_io::fetch::MAX_FILES_PER_MOTOR.to_string())),
        "{warnings:?}"
    );
    let integer_entries = warnings
        .iter()
        .filter(|w| w.contains("not the documented one"))
        .count();
    assert_eq!(integer_entries, server.count(|c| &c.download));
    assert!(
        report.failures.iter().any(|f| matches!(f,
            FetchFailure::File { simfile_id, problem: rocketgram_io::fetch::FileProblem::NotMotorFile(_), .. }
                if *simfile_id == junk)),
        "{:?}",
        report.failures
    );
    // Everything else is there, byte for byte; the junk file and the ignored motor are not.
    let present = data_files(dest.path());
    assert_eq!(
        present.len(),
        simfiles.len() - huge_files.len() - 1 - integer_entries,
        "{report:?}"
    );
    for rel in &present {
        let (id, (_, bytes)) = src.files.iter().find(|(_, (p, _))| p == rel).unwrap();
        assert!(*id != junk && !huge_files.contains(id));
        assert!(std::fs::read(dest.path().join(rel)).unwrap() == *bytes);
    }
    drop(server);

    // More files than announced: the progress stays within its total.
    let server = Server::start(Faults {
        understate_data_files: true,
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let (report, events) = fetch(&options(&server.url, "Loki", dest.path()));
    let report = report.unwrap();
    assert_eq!(report.downloaded, simfiles.len());
    let progress: Vec<(usize, usize)> = events
        .iter()
        .filter_map(|e| match e {
            FetchEvent::Progress { done, total, .. } => Some((*done, *total)),
            _ => None,
        })
        .collect();
    assert!(progress.len() > 1);
    assert!(progress.iter().all(|(d, t)| d <= t), "{progress:?}");
    assert_eq!(
        progress.last().map(|(d, t)| d == t),
        Some(true),
        "{progress:?}"
    );
    drop(server);

    // A redirect to another host: an error naming it, and one request only.
    let server = Server::start(Faults {
        redirect: true,
        ..Faults::default()
    });
    let dest = tempfile::tempdir().unwrap();
    let err = fetch(&options(&server.url, "Loki", dest.path()))
        .0
        .unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("HTTP 302")
            && message.contains("redirects to http://elsewhere.example/api/v1/metadata.json")
            && message.contains("not followed"),
        "{message}"
    );
    assert_eq!(server.count(|c| &c.total), 1);
    drop(server);

    // A password in the API URL is not printed.
    let server = Server::start(Faults {
        always: Some(404),
        ..Faults::default()
    });
    let with_password = server.url.replace("http://", "http://someone:hunter2@");
    let err = fetch(&options(&with_password, "Loki", dest.path()))
        .0
        .unwrap_err();
    let message = err.to_string();
    assert!(
        !message.contains("hunter2") && message.contains("someone:***@127.0.0.1"),
        "{message}"
    );
}

/// Issue 14, item 11: a fetch stopped in the middle (Ctrl-C; here the progress callback
/// panics after the first batch) leaves metadata listing every file it wrote, so the next
/// fetch downloads only the rest.
#[test]
fn a_fetch_stopped_after_a_batch_keeps_its_metadata() {
    let motors = motor_ids("Loki Research");
    let simfiles = simfile_ids(&motors);
    let server = Server::start(Faults::default());
    let dest = tempfile::tempdir().unwrap();
    let mut o = options(&server.url, "Loki", dest.path());
    o.batch_size = 5;
    let mut progress_events = 0;
    let stopped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        fetch_catalog(&o, &mut |e| {
            if matches!(e, FetchEvent::Progress { .. }) {
                progress_events += 1;
                // The first is before any download, the second after the first batch.
                assert!(progress_events < 2, "stop");
            }
        })
    }));
    assert!(stopped.is_err());
    let present = data_files(dest.path());
    assert!(!present.is_empty() && present.len() < simfiles.len());
    let listed: SimfilesFile = read_json(&dest.path().join("simfile_to_motor.json"));
    assert_eq!(listed.len(), present.len());
    let downloads = server.count(|c| &c.download);
    assert_eq!(downloads, 1);
    let resumed = fetch(&o).0.unwrap();
    assert_eq!(resumed.skipped, present.len());
    assert_eq!(resumed.downloaded, simfiles.len() - present.len());
    assert_tree_matches(dest.path(), &motors, &simfiles);
}

/// HTTPS works as built (rustls with ureq's default provider): a TLS request to the plain-HTTP
/// test server gets to the handshake, which fails as it must, as an `Http` error naming the URL
/// (a missing crypto provider would panic before sending a byte).
#[test]
fn https_requests_reach_the_tls_handshake() {
    let server = Server::start(Faults::default());
    let https = server.url.replacen("http://", "https://", 1);
    let dest = tempfile::tempdir().unwrap();
    let mut o = options(&https, "Estes", dest.path());
    o.retries = 0;
    let (result, _) = fetch(&o);
    let err = result.unwrap_err();
    assert!(matches!(err, rocketgram_io::Error::Http { .. }), "{err:?}");
    let text = err.to_string();
    assert!(text.contains("https://127.0.0.1"), "{text}");
    assert!(
        server.count(|c| &c.total) == 0,
        "no HTTP request was understood"
    );
}
