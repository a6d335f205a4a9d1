//! The download from the ThrustCurve.org API (v1, `thrustcurve-api.yaml`).
//!
//! Three calls, all JSON:
//! - `GET metadata.json`: the manufacturer list, to resolve the names asked for and to write
//!   `manufacturers.json`;
//! - `POST search.json` `{"manufacturer", "availability": "all", "maxResults"}`: every motor of
//!   one manufacturer (current and out of production), written to `motors_metadata.json`;
//! - `POST download.json` `{"motorIds": [..], "data": "file", "maxResults"}`: the data files of a
//!   batch of motors in both formats, Base64 in `data`, written as
//!   `<folder>/<commonName>_<simfileId>.<eng|rse>` and listed in `simfile_to_motor.json`.
//!
//! Folder and file names go through [`sanitize_name`]. Every file is written atomically, only
//! once it parses as a motor file, and the metadata files after each batch and at the end,
//! merged with those already in the destination, so an interrupted fetch (Ctrl-C included)
//! leaves only complete files and a second fetch downloads only what is missing. Nothing from
//! the server is trusted further than it checks out: counts are bounded
//! ([`MAX_FILES_PER_MOTOR`]), entries are decoded one by one, redirects are not followed, and a
//! password in the API URL never appears in a message.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Duration;

use base64::Engine as _;
use serde::Deserialize;
use serde::de::DeserializeOwned;

use crate::atomic::write_atomic;
use crate::error::{Error, Result};
use crate::metadata::{
    DataSource, MANUFACTURERS_FILE, MOTORS_FILE, ManufacturerMeta, ManufacturersFile, MotorMeta,
    MotorsFile, SIMFILES_FILE, SimfileMeta, SimfilesFile, read_json_if_present,
};

/// The public ThrustCurve.org API.
pub const DEFAULT_BASE_URL: &str = "https://www.thrustcurve.org/api/v1";

/// `maxResults` of a search: above any manufacturer's motor count (AeroTech has about 300).
const SEARCH_MAX_RESULTS: usize = 10_000;
/// Longest wait between two attempts, whatever the backoff or `Retry-After` say.
const MAX_WAIT: Duration = Duration::from_secs(30);
/// Largest API response read (a batch of data files is a few hundred kB).
const MAX_RESPONSE_BYTES: u64 = 64 * 1024 * 1024;
/// The most data files one motor may announce (`dataFiles`), 1000: the catalogue's record is
/// under 20. A search result announcing more is ignored with a warning, so no count from the
/// server can overflow a sum or ask for an absurd `maxResults` (test
/// `fetch::hostile_counts_entries_and_redirects_are_handled`).
pub const MAX_FILES_PER_MOTOR: usize = 1000;

/// What to download and how.
#[derive(Debug, Clone)]
pub struct FetchOptions {
    /// API root, e.g. [`DEFAULT_BASE_URL`]; other values serve mirrors and tests.
    pub base_url: String,
    /// Manufacturers by full name, abbreviation or folder name (case-insensitive).
    pub manufacturers: Vec<String>,
    /// Catalogue folder written to (created if missing).
    pub dest: PathBuf,
    /// Further attempts after a transient failure (connection error, timeout, HTTP 429/5xx).
    pub retries: u32,
    /// Limit of one request, response body included.
    pub timeout: Duration,
    /// Wait before the first retry; doubled for each further one.
    pub backoff: Duration,
    /// Motors per `download.json` request.
    pub batch_size: usize,
}

impl FetchOptions {
    /// Options with the defaults: the public API, 3 retries, 60 s timeout, 0.5 s backoff,
    /// 20 motors per download request.
    pub fn new(manufacturers: Vec<String>, dest: impl Into<PathBuf>) -> Self {
        Self {
            base_url: DEFAULT_BASE_URL.to_owned(),
            manufacturers,
            dest: dest.into(),
            retries: 3,
            timeout: Duration::from_secs(60),
            backoff: Duration::from_millis(500),
            batch_size: 20,
        }
    }
}

/// Progress of a fetch, for display.
#[derive(Debug, Clone, PartialEq)]
pub enum FetchEvent {
    /// A manufacturer's motors were found.
    Manufacturer {
        /// Full name.
        name: String,
        /// Motors the search returned.
        motors: usize,
        /// Data files those motors have.
        files: usize,
        /// Of those, files already in the destination.
        present: usize,
    },
    /// Data files of the current manufacturer handled so far.
    Progress {
        /// Full name.
        manufacturer: String,
        /// Files downloaded, skipped or failed.
        done: usize,
        /// All files of the manufacturer.
        total: usize,
    },
    /// A request failed transiently and is tried again.
    Retry {
        /// The URL.
        url: String,
        /// The attempt that comes next (2 = first retry).
        attempt: u32,
        /// Wait before it.
        wait: Duration,
        /// Why the previous attempt failed.
        reason: String,
    },
    /// Something odd in a response that does not stop the fetch.
    Warning(String),
}

/// What a fetch did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FetchReport {
    /// Manufacturers fetched (full names).
    pub manufacturers: Vec<String>,
    /// Motors found.
    pub motors: usize,
    /// Data files of those motors, as the search counts them.
    pub files: usize,
    /// Data files written.
    pub downloaded: usize,
    /// Data files already present, not downloaded again.
    pub skipped: usize,
    /// Data files not obtained because a request or a file failed.
    pub failed: usize,
    /// Why, one entry per failure.
    pub failures: Vec<FetchFailure>,
    /// HTTP requests sent, retries included.
    pub requests: usize,
}

/// What a fetch could not obtain, and why; the fetch goes on (or resumes on the next run).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FetchFailure {
    /// A download request failed: its data files and those of the manufacturer's later
    /// batches were not downloaded.
    Request {
        /// The manufacturer being fetched.
        manufacturer: String,
        /// What went wrong (the request's URL and the reason).
        reason: String,
        /// Data files not downloaded because of it.
        lost: usize,
    },
    /// A manufacturer not fetched because a request for an earlier one failed.
    NotFetched {
        /// The manufacturer.
        manufacturer: String,
    },
    /// A data file of a response that cannot be used; it is skipped.
    File {
        /// ThrustCurve.org simfile id of the file.
        simfile_id: String,
        /// ThrustCurve.org motor id it belongs to.
        motor_id: String,
        /// What is wrong with it.
        problem: FileProblem,
    },
}

/// Why a downloaded data file is skipped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileProblem {
    /// Its simfile id is not an identifier (it would not be a safe file name).
    BadId,
    /// Its format is neither RASP nor RockSim.
    UnknownFormat(String),
    /// The response has no data for it.
    NoData,
    /// Its data are not valid Base64.
    BadBase64(String),
    /// Its data are empty.
    Empty,
    /// Its data do not parse as a motor file of its format (the parser's message).
    NotMotorFile(String),
}

impl std::fmt::Display for FetchFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Request {
                manufacturer,
                reason,
                lost,
            } => write!(
                f,
                "{manufacturer}: {reason}; {lost} data files not downloaded"
            ),
            Self::NotFetched { manufacturer } => {
                write!(f, "{manufacturer}: not fetched after the failure above")
            }
            Self::File {
                simfile_id,
                motor_id,
                problem,
            } => match problem {
                FileProblem::BadId => write!(
                    f,
                    "motor {motor_id}: simfileId {simfile_id:?} is not an identifier; file skipped"
                ),
                FileProblem::UnknownFormat(format) => write!(
                    f,
                    "data file {simfile_id}: format {format:?} is neither RASP nor RockSim; skipped"
                ),
                FileProblem::NoData => {
                    write!(f, "data file {simfile_id}: the response has no data")
                }
                FileProblem::BadBase64(e) => {
                    write!(f, "data file {simfile_id}: data is not valid Base64 ({e})")
                }
                FileProblem::Empty => write!(f, "data file {simfile_id}: the data is empty"),
                FileProblem::NotMotorFile(e) => {
                    write!(
                        f,
                        "data file {simfile_id}: not a readable motor file ({e}); not saved"
                    )
                }
            },
        }
    }
}

impl FetchReport {
    /// Whether every data file of every manufacturer asked for was obtained.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.failed == 0 && self.failures.is_empty()
    }
}

/// A name made safe as a folder or file name: keeps ASCII letters, digits, space, `-` and `_`,
/// drops every other character, collapses runs of spaces and trims.
///
/// This reproduces the folder names of ThrustCurve.org's own tree (`Public Missiles, Ltd.` →
/// `Public Missiles Ltd`, `R.A.T.T. Works` → `RATT Works`) and its file names (`1/8A0.3` →
/// `18A03`), and can never yield a path separator or `..`.
#[must_use]
pub fn sanitize_name(name: &str) -> String {
    let kept: String = name
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .collect();
    kept.split(' ')
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// File extension of an API data format (`RASP` → `eng`, `RockSim` → `rse`).
#[must_use]
pub fn format_extension(format: &str) -> Option<&'static str> {
    match format {
        "RASP" => Some("eng"),
        "RockSim" => Some("rse"),
        _ => None,
    }
}

/// Downloads the data files and metadata of `options.manufacturers` into `options.dest`.
///
/// Files already present are skipped; metadata is merged with what `dest` holds. A failed
/// download request stops the downloads (the files it would have brought count as failed in
/// the report) but keeps everything completed so far, metadata included, so that running the
/// fetch again resumes.
///
/// # Errors
/// [`Error::Http`] when the API cannot be reached or answers the metadata or a search with an
/// error, [`Error::UnknownManufacturer`] for a name the API does not know, [`Error::Io`] when
/// `dest` cannot be written.
pub fn fetch_catalog(
    options: &FetchOptions,
    progress: &mut dyn FnMut(FetchEvent),
) -> Result<FetchReport> {
    let mut client = Client::new(options)?;
    if options.manufacturers.is_empty() {
        return Err(Error::Http {
            url: client.url("search.json"),
            reason: "no manufacturer given".to_owned(),
        });
    }
    let known = client.get_json::<MetadataResponse>("metadata.json", progress)?;
    let known = known.manufacturers;
    if known.is_empty() {
        return Err(Error::Http {
            url: client.url("metadata.json"),
            reason: "the API lists no manufacturers".to_owned(),
        });
    }
    let mut wanted: Vec<&ManufacturerMeta> = Vec::new();
    for given in &options.manufacturers {
        let found = resolve_manufacturer(given, &known)?;
        if !wanted.iter().any(|m| m.name == found.name) {
            wanted.push(found);
        }
    }

    let mut state = State::load(options, client, known.clone())?;
    let mut result = Ok(());
    for (i, manufacturer) in wanted.iter().enumerate() {
        match state.fetch_manufacturer(manufacturer, progress) {
            Ok(Flow::Continue) => {}
            Ok(Flow::Stop) => {
                for rest in &wanted[i + 1..] {
                    state.report.failures.push(FetchFailure::NotFetched {
                        manufacturer: rest.name.clone(),
                    });
                }
                break;
            }
            Err(e) => {
                result = Err(e);
                break;
            }
        }
    }
    // Metadata last, and also after an error, so that it lists every file written.
    if !state.report.manufacturers.is_empty() {
        state.write_metadata()?;
    }
    state.report.requests = state.client.requests;
    result.map(|()| state.report)
}

/// Whether to go on with the next manufacturer.
enum Flow {
    Continue,
    Stop,
}

/// Matches a name against the API's list: full name, abbreviation or sanitised folder name,
/// ignoring case.
fn resolve_manufacturer<'a>(
    given: &str,
    known: &'a [ManufacturerMeta],
) -> Result<&'a ManufacturerMeta> {
    let g = given.trim();
    known
        .iter()
        .find(|m| {
            m.name.eq_ignore_ascii_case(g)
                || m.abbrev.eq_ignore_ascii_case(g)
                || sanitize_name(&m.name).eq_ignore_ascii_case(&sanitize_name(g))
        })
        .ok_or_else(|| Error::UnknownManufacturer {
            given: given.to_owned(),
            known: known
                .iter()
                .map(|m| format!("{} ({})", m.name, m.abbrev))
                .collect(),
        })
}

/// `metadata.json` response, the part used.
#[derive(Debug, Deserialize)]
struct MetadataResponse {
    #[serde(default)]
    manufacturers: Vec<ManufacturerMeta>,
}

/// `search.json` response; results kept raw so that one odd motor does not fail the rest.
#[derive(Debug, Deserialize)]
struct SearchResponse {
    #[serde(default)]
    criteria: Vec<Criterion>,
    matches: Option<usize>,
    #[serde(default)]
    results: Vec<serde_json::Value>,
    error: Option<String>,
}

/// One search criterion echoed back, with its error if any.
#[derive(Debug, Deserialize)]
struct Criterion {
    name: Option<String>,
    error: Option<String>,
}

/// The fields of a search result a download needs.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct SearchHit {
    motor_id: String,
    manufacturer: Option<String>,
    manufacturer_abbrev: Option<String>,
    common_name: Option<String>,
    designation: Option<String>,
    #[serde(default)]
    data_files: usize,
}

/// `download.json` response; results kept raw so that one odd entry does not fail the batch.
#[derive(Debug, Deserialize)]
struct DownloadResponse {
    #[serde(default)]
    results: Vec<serde_json::Value>,
    error: Option<String>,
}

/// One data file of a download.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct DownloadResult {
    motor_id: String,
    simfile_id: String,
    format: String,
    source: Option<DataSource>,
    license: Option<String>,
    data: Option<String>,
    info_url: Option<String>,
    data_url: Option<String>,
}

/// A motor to download: id, file stem and the number of data files the search announced.
struct Wanted {
    motor_id: String,
    stem: String,
    files: usize,
}

/// The destination's metadata being merged, the client and the running report.
struct State<'o> {
    options: &'o FetchOptions,
    client: Client,
    motors: MotorsFile,
    simfiles: SimfilesFile,
    manufacturers: ManufacturersFile,
    /// The manufacturers the API lists (`metadata.json`).
    known: Vec<ManufacturerMeta>,
    report: FetchReport,
}

impl<'o> State<'o> {
    fn load(
        options: &'o FetchOptions,
        client: Client,
        known: Vec<ManufacturerMeta>,
    ) -> Result<Self> {
        let dest = &options.dest;
        Ok(Self {
            options,
            client,
            known,
            motors: read_json_if_present(&dest.join(MOTORS_FILE))?.unwrap_or_default(),
            simfiles: read_json_if_present(&dest.join(SIMFILES_FILE))?.unwrap_or_default(),
            manufacturers: read_json_if_present(&dest.join(MANUFACTURERS_FILE))?
                .unwrap_or_default(),
            report: FetchReport::default(),
        })
    }

    fn fetch_manufacturer(
        &mut self,
        manufacturer: &ManufacturerMeta,
        progress: &mut dyn FnMut(FetchEvent),
    ) -> Result<Flow> {
        let body = serde_json::json!({
            "manufacturer": manufacturer.name,
            "availability": "all",
            "maxResults": SEARCH_MAX_RESULTS,
        });
        let url = self.client.url("search.json");
        let search: SearchResponse = self.client.post_json("search.json", &body, progress)?;
        let rejected = search
            .criteria
            .iter()
            .filter_map(|c| {
                c.error
                    .as_ref()
                    .map(|e| format!("{}: {e}", c.name.as_deref().unwrap_or("?")))
            })
            .chain(search.error.clone())
            .collect::<Vec<_>>();
        if !rejected.is_empty() {
            return Err(Error::Http {
                url,
                reason: format!("the API rejected the search: {}", rejected.join("; ")),
            });
        }
        if let Some(matches) = search.matches.filter(|&m| m > search.results.len()) {
            progress(FetchEvent::Warning(format!(
                "{}: the search matched {matches} motors but returned {}; the rest is missing",
                manufacturer.name,
                search.results.len()
            )));
        }

        let folder = folder_name(manufacturer);
        let dir = self.options.dest.join(&folder);
        let mut wanted = Vec::new();
        let (mut motors, mut files, mut present) = (0, 0, 0);
        for value in search.results {
            let hit = match SearchHit::deserialize(&value) {
                Ok(hit) => hit,
                Err(e) => {
                    progress(FetchEvent::Warning(format!(
                        "{}: a search result without a usable motorId ({e}); ignored",
                        manufacturer.name
                    )));
                    continue;
                }
            };
            let same_maker = hit.manufacturer.as_deref() == Some(manufacturer.name.as_str())
                || hit.manufacturer_abbrev.as_deref() == Some(manufacturer.abbrev.as_str());
            if !same_maker {
                progress(FetchEvent::Warning(format!(
                    "motor {} is by {:?}, not {}; ignored",
                    hit.motor_id, hit.manufacturer, manufacturer.name
                )));
                continue;
            }
            if hit.data_files > MAX_FILES_PER_MOTOR {
                progress(FetchEvent::Warning(format!(
                    "motor {}: the search announces {} data files, more than the \
                     {MAX_FILES_PER_MOTOR} a motor may have; ignored",
                    hit.motor_id, hit.data_files
                )));
                continue;
            }
            match MotorMeta::deserialize(&value) {
                Ok(meta) => {
                    self.motors.motors.insert(hit.motor_id.clone(), meta);
                }
                Err(e) => progress(FetchEvent::Warning(format!(
                    "motor {}: metadata not recorded ({e}); its files are still downloaded",
                    hit.motor_id
                ))),
            }
            motors += 1;
            files += hit.data_files;
            if hit.data_files == 0 {
                continue;
            }
            let stem = [&hit.common_name, &hit.designation]
                .into_iter()
                .flatten()
                .map(|n| sanitize_name(n).replace(' ', ""))
                .find(|s| !s.is_empty())
                .unwrap_or_else(|| sanitize_name(&hit.motor_id));
            if self.files_present(&dir, &stem, &hit.motor_id) >= hit.data_files {
                present += hit.data_files;
            } else {
                wanted.push(Wanted {
                    motor_id: hit.motor_id,
                    stem,
                    files: hit.data_files,
                });
            }
        }
        self.report.manufacturers.push(manufacturer.name.clone());
        self.report.motors += motors;
        self.report.files += files;
        self.report.skipped += present;
        progress(FetchEvent::Manufacturer {
            name: manufacturer.name.clone(),
            motors,
            files,
            present,
        });

        let mut done = present;
        let show = |done, progress: &mut dyn FnMut(FetchEvent)| {
            progress(FetchEvent::Progress {
                manufacturer: manufacturer.name.clone(),
                done,
                total: files,
            });
        };
        show(done, progress);
        let batch_size = self.options.batch_size.max(1);
        let batches: Vec<&[Wanted]> = wanted.chunks(batch_size).collect();
        for (i, batch) in batches.iter().enumerate() {
            let outcome = self.download_batch(&dir, batch, progress)?;
            // The files of this batch are listed at once, so a fetch stopped later (Ctrl-C)
            // leaves metadata for what it wrote and the next one asks only for the rest.
            self.write_metadata()?;
            match outcome {
                Ok(handled) => done += handled,
                Err(error) => {
                    let lost: usize = batches[i..]
                        .iter()
                        .flat_map(|b| b.iter())
                        .map(|w| w.files)
                        .sum();
                    self.report.failed += lost;
                    self.report.failures.push(FetchFailure::Request {
                        manufacturer: manufacturer.name.clone(),
                        reason: error.to_string(),
                        lost,
                    });
                    show(done + lost, progress);
                    return Ok(Flow::Stop);
                }
            }
            show(done, progress);
        }
        Ok(Flow::Continue)
    }

    /// Data files of `motor_id` listed in the metadata and present on disk as
    /// `dir/<stem>_<simfileId>.<ext>`.
    fn files_present(&self, dir: &Path, stem: &str, motor_id: &str) -> usize {
        self.simfiles
            .iter()
            .filter(|(_, s)| s.motor_id == motor_id)
            .filter(|(id, s)| {
                format_extension(&s.format)
                    .is_some_and(|ext| dir.join(format!("{stem}_{id}.{ext}")).is_file())
            })
            .count()
    }

    /// Downloads one batch. The outer error is fatal (disk); the inner one a failed request
    /// ([`Error::Http`]), which stops the downloads. `Ok(Ok(n))`: `n` files handled (written,
    /// present or failed).
    fn download_batch(
        &mut self,
        dir: &Path,
        batch: &[Wanted],
        progress: &mut dyn FnMut(FetchEvent),
    ) -> Result<Result<usize>> {
        let expected: usize = batch.iter().map(|w| w.files).sum();
        let body = serde_json::json!({
            "motorIds": batch.iter().map(|w| w.motor_id.as_str()).collect::<Vec<_>>(),
            "data": "file",
            // Room for files added since the search counted them.
            "maxResults": expected * 2 + 10,
        });
        let url = self.client.url("download.json");
        let response: DownloadResponse =
            match self.client.post_json("download.json", &body, progress) {
                Ok(r) => r,
                Err(e) => return Ok(Err(e)),
            };
        if let Some(error) = response.error.filter(|e| !e.is_empty()) {
            if response.results.is_empty() {
                return Ok(Err(Error::Http {
                    url,
                    reason: format!("the API answered: {error}"),
                }));
            }
            progress(FetchEvent::Warning(format!(
                "{url}: the API answered: {error}"
            )));
        }
        let by_id: BTreeMap<&str, &Wanted> =
            batch.iter().map(|w| (w.motor_id.as_str(), w)).collect();
        let mut got: BTreeMap<&str, usize> = BTreeMap::new();
        let mut seen = BTreeSet::new();
        let mut files = Vec::with_capacity(response.results.len());
        for value in response.results {
            match DownloadResult::deserialize(&value) {
                Ok(file) => files.push(file),
                Err(e) => progress(FetchEvent::Warning(format!(
                    "{url}: a data file entry that is not the documented one ({e}); ignored"
                ))),
            }
        }
        for file in &files {
            let Some(wanted) = by_id.get(file.motor_id.as_str()) else {
                progress(FetchEvent::Warning(format!(
                    "{url}: data file {} of motor {} that was not asked for; ignored",
                    file.simfile_id, file.motor_id
                )));
                continue;
            };
            if !seen.insert(file.simfile_id.as_str()) {
                continue;
            }
            *got.entry(wanted.motor_id.as_str()).or_default() += 1;
            match self.save_file(dir, wanted, file)? {
                Saved::Written => self.report.downloaded += 1,
                Saved::Present => self.report.skipped += 1,
                Saved::Failed(problem) => {
                    self.report.failed += 1;
                    self.report.failures.push(FetchFailure::File {
                        simfile_id: file.simfile_id.clone(),
                        motor_id: wanted.motor_id.clone(),
                        problem,
                    });
                }
            }
        }
        let mut handled = 0;
        for w in batch {
            let n = got.get(w.motor_id.as_str()).copied().unwrap_or(0);
            if n < w.files {
                progress(FetchEvent::Warning(format!(
                    "motor {} ({}): the search lists {} data files, the download returned {n}",
                    w.motor_id, w.stem, w.files
                )));
            }
            // The files announced: more returned (added since the search) are written and
            // counted in the report, but the progress stays within the announced total.
            handled += w.files;
        }
        Ok(Ok(handled))
    }

    /// Writes one downloaded file unless it is already there, and records its metadata.
    fn save_file(&mut self, dir: &Path, wanted: &Wanted, file: &DownloadResult) -> Result<Saved> {
        let id = &file.simfile_id;
        let valid_id =
            !id.is_empty() && id.len() <= 64 && id.chars().all(|c| c.is_ascii_alphanumeric());
        if !valid_id {
            return Ok(Saved::Failed(FileProblem::BadId));
        }
        let Some(ext) = format_extension(&file.format) else {
            return Ok(Saved::Failed(FileProblem::UnknownFormat(
                file.format.clone(),
            )));
        };
        let path = dir.join(format!("{}_{id}.{ext}", wanted.stem));
        if path.is_file() {
            self.record(file);
            return Ok(Saved::Present);
        }
        let Some(data) = file.data.as_deref() else {
            return Ok(Saved::Failed(FileProblem::NoData));
        };
        let compact: Vec<u8> = data.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
        let bytes = match base64::engine::general_purpose::STANDARD.decode(&compact) {
            Ok(b) => b,
            Err(e) => {
                return Ok(Saved::Failed(FileProblem::BadBase64(e.to_string())));
            }
        };
        if bytes.is_empty() {
            return Ok(Saved::Failed(FileProblem::Empty));
        }
        // Only a file the catalogue can read is saved.
        if let Some(format) = crate::parsed::FileFormat::from_path(&path) {
            if let Err(e) = crate::motor_file::parse_motor_bytes(&bytes, format, &path) {
                return Ok(Saved::Failed(FileProblem::NotMotorFile(e.to_string())));
            }
        }
        write_atomic(&path, &bytes)?;
        self.record(file);
        Ok(Saved::Written)
    }

    fn record(&mut self, file: &DownloadResult) {
        self.simfiles.insert(
            file.simfile_id.clone(),
            SimfileMeta {
                motor_id: file.motor_id.clone(),
                format: file.format.clone(),
                source: file.source.unwrap_or(DataSource::Unknown),
                license: file.license.clone(),
                info_url: file.info_url.clone(),
                data_url: file.data_url.clone(),
            },
        );
    }

    /// Writes the three metadata files, each only if its content changed.
    fn write_metadata(&mut self) -> Result<()> {
        let mut list: Vec<ManufacturerMeta> = self.known.clone();
        for m in &self.manufacturers.manufacturers {
            if !list.iter().any(|k| k.name == m.name) {
                list.push(m.clone());
            }
        }
        self.manufacturers.manufacturers = list;
        let dest = &self.options.dest;
        write_json_if_changed(&dest.join(SIMFILES_FILE), &self.simfiles)?;
        write_json_if_changed(&dest.join(MOTORS_FILE), &self.motors)?;
        write_json_if_changed(&dest.join(MANUFACTURERS_FILE), &self.manufacturers)
    }
}

/// Outcome of one data file.
enum Saved {
    Written,
    Present,
    Failed(FileProblem),
}

/// The folder of a manufacturer: its sanitised name, else its abbreviation.
fn folder_name(m: &ManufacturerMeta) -> String {
    [&m.name, &m.abbrev]
        .into_iter()
        .map(|n| sanitize_name(n))
        .find(|s| !s.is_empty())
        .unwrap_or_else(|| "Unknown".to_owned())
}

/// Pretty JSON written atomically, unless the file already holds exactly that.
fn write_json_if_changed<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let bytes = serde_json::to_vec_pretty(value).map_err(|source| Error::Json {
        path: path.to_owned(),
        source,
    })?;
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(());
    }
    write_atomic(path, &bytes)
}

/// Why one attempt failed, and whether another may succeed.
struct Failure {
    reason: String,
    transient: bool,
    /// The server could not be reached at all (connection refused, DNS, connect timeout).
    unreachable: bool,
    retry_after: Option<Duration>,
}

/// A blocking JSON client with retries.
struct Client {
    agent: ureq::Agent,
    base: String,
    /// `base` as errors show it, without a password ([`redact`]).
    shown: String,
    host: String,
    retries: u32,
    backoff: Duration,
    timeout: Duration,
    requests: usize,
}

impl Client {
    fn new(options: &FetchOptions) -> Result<Self> {
        let base = options.base_url.trim_end_matches('/').to_owned();
        let host = base
            .strip_prefix("https://")
            .or_else(|| base.strip_prefix("http://"))
            .and_then(|rest| rest.split('/').next())
            // Without `user:password@`.
            .and_then(|authority| authority.rsplit('@').next())
            .filter(|h| !h.is_empty())
            .ok_or_else(|| Error::Http {
                url: redact(&options.base_url),
                reason: "the API URL must start with http:// or https:// and name a host"
                    .to_owned(),
            })?
            .to_owned();
        let loopback = {
            let name = host.rsplit_once(':').map_or(host.as_str(), |(h, _)| h);
            name == "localhost" || name.starts_with("127.") || name == "[::1]"
        };
        let mut config = ureq::Agent::config_builder()
            .timeout_global(Some(options.timeout))
            .timeout_connect(Some(options.timeout.min(Duration::from_secs(15))))
            .http_status_as_error(false)
            // A redirect is an error naming where it points: nothing is fetched from a host
            // other than the one named without the user knowing.
            .max_redirects(0)
            .user_agent(concat!(
                "rocketgram/",
                env!("CARGO_PKG_VERSION"),
                " (motor catalogue download)"
            ));
        if loopback {
            // A mirror or test server on this machine: never through a proxy from the env.
            config = config.proxy(None);
        }
        Ok(Self {
            agent: config.build().into(),
            shown: redact(&base),
            base,
            host,
            retries: options.retries,
            backoff: options.backoff,
            timeout: options.timeout,
            requests: 0,
        })
    }

    /// The URL of `endpoint` as messages show it ([`redact`]).
    fn url(&self, endpoint: &str) -> String {
        format!("{}/{endpoint}", self.shown)
    }

    fn get_json<T: DeserializeOwned>(
        &mut self,
        endpoint: &str,
        progress: &mut dyn FnMut(FetchEvent),
    ) -> Result<T> {
        let url = self.url(endpoint);
        let bytes = self.send(&url, None, progress)?;
        parse_json(&url, &bytes)
    }

    fn post_json<T: DeserializeOwned>(
        &mut self,
        endpoint: &str,
        body: &serde_json::Value,
        progress: &mut dyn FnMut(FetchEvent),
    ) -> Result<T> {
        let url = self.url(endpoint);
        let body = body.to_string().into_bytes();
        let bytes = self.send(&url, Some(&body), progress)?;
        parse_json(&url, &bytes)
    }

    /// Sends a request, retrying transient failures with exponential backoff.
    fn send(
        &mut self,
        url: &str,
        body: Option<&[u8]>,
        progress: &mut dyn FnMut(FetchEvent),
    ) -> Result<Vec<u8>> {
        // `url` is as shown; the request goes to the real one.
        let real = format!(
            "{}{}",
            self.base,
            url.strip_prefix(&self.shown).unwrap_or(url)
        );
        let mut attempt = 0;
        loop {
            attempt += 1;
            self.requests += 1;
            let mut failure = match self.attempt(&real, body) {
                Ok(bytes) => return Ok(bytes),
                Err(f) => f,
            };
            failure.reason = failure.reason.replace(&self.base, &self.shown);
            if !failure.transient || attempt > self.retries {
                let reason = if failure.unreachable {
                    format!(
                        "cannot reach {} ({}): check the network connection, or use an \
                         existing catalogue with --catalog DIR",
                        self.host, failure.reason
                    )
                } else if failure.transient && self.retries > 0 {
                    format!("{} (after {attempt} attempts)", failure.reason)
                } else {
                    failure.reason
                };
                return Err(Error::Http {
                    url: url.to_owned(),
                    reason,
                });
            }
            let doubling = 1u32 << (attempt - 1).min(16);
            let wait = failure
                .retry_after
                .unwrap_or_else(|| self.backoff.saturating_mul(doubling))
                .min(MAX_WAIT);
            progress(FetchEvent::Retry {
                url: url.to_owned(),
                attempt: attempt + 1,
                wait,
                reason: failure.reason,
            });
            std::thread::sleep(wait);
        }
    }

    fn attempt(&self, url: &str, body: Option<&[u8]>) -> std::result::Result<Vec<u8>, Failure> {
        let response = match body {
            Some(b) => self
                .agent
                .post(url)
                .header("Content-Type", "application/json")
                .header("Accept", "application/json")
                .send(b),
            None => self
                .agent
                .get(url)
                .header("Accept", "application/json")
                .call(),
        };
        let mut response = response.map_err(|e| self.classify(&e, true))?;
        let status = response.status();
        if status.is_success() {
            return response
                .body_mut()
                .with_config()
                .limit(MAX_RESPONSE_BYTES)
                .read_to_vec()
                .map_err(|e| self.classify(&e, false));
        }
        let code = status.as_u16();
        let retry_after = response
            .headers()
            .get("retry-after")
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.trim().parse::<u64>().ok())
            .map(Duration::from_secs);
        let text = response
            .body_mut()
            .with_config()
            .limit(4096)
            .read_to_string()
            .unwrap_or_default();
        let text: String = text.trim().chars().take(200).collect();
        let mut reason = format!(
            "HTTP {code} {}",
            status.canonical_reason().unwrap_or("error")
        );
        if status.is_redirection() {
            let to = response
                .headers()
                .get("location")
                .and_then(|v| v.to_str().ok())
                .map_or_else(|| "?".to_owned(), redact);
            reason.push_str(&format!(
                ": the server redirects to {to}; redirects are not followed (use that URL as \
                 the API URL if it is right)"
            ));
        } else if !text.is_empty() {
            reason.push_str(&format!(": {text}"));
        }
        Err(Failure {
            reason,
            transient: code == 429 || code >= 500,
            unreachable: false,
            retry_after,
        })
    }

    /// `before_response`: the error came before any response header arrived.
    fn classify(&self, e: &ureq::Error, before_response: bool) -> Failure {
        use std::io::ErrorKind as K;
        let (transient, unreachable, reason) = match e {
            ureq::Error::Io(io) => {
                // Kinds that mean a connection existed; any other (refused, unreachable, and
                // name lookup, which the resolver reports as an uncategorised error) means
                // the server was never reached.
                let connected = matches!(
                    io.kind(),
                    K::ConnectionReset
                        | K::ConnectionAborted
                        | K::BrokenPipe
                        | K::UnexpectedEof
                        | K::WriteZero
                        | K::InvalidData
                );
                let unreachable = before_response && !connected;
                let reason = match io.kind() {
                    K::ConnectionRefused => "connection refused".to_owned(),
                    _ => io.to_string(),
                };
                (true, unreachable, reason)
            }
            ureq::Error::Timeout(t) => {
                let unreachable = matches!(t, ureq::Timeout::Connect | ureq::Timeout::Resolve);
                (
                    true,
                    unreachable,
                    format!("no answer within {:.0} s ({t})", self.timeout.as_secs_f64()),
                )
            }
            ureq::Error::HostNotFound => (true, true, "host not found".to_owned()),
            ureq::Error::ConnectionFailed => (true, true, "connection failed".to_owned()),
            ureq::Error::Protocol(p) => (true, false, format!("broken response: {p}")),
            other => (false, false, other.to_string()),
        };
        Failure {
            reason,
            transient,
            unreachable,
            retry_after: None,
        }
    }
}

/// `url` without the password of a `user:password@` part (shown as `user:***@`), for messages.
fn redact(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else {
        return url.to_owned();
    };
    let end = rest.find('/').unwrap_or(rest.len());
    let (authority, path) = rest.split_at(end);
    match authority.rsplit_once('@') {
        Some((user, host)) => {
            let user = user.split_once(':').map_or(user, |(u, _)| u);
            format!("{scheme}://{user}:***@{host}{path}")
        }
        None => url.to_owned(),
    }
}

/// Parses an API response, naming the URL when it is not the JSON expected.
fn parse_json<T: DeserializeOwned>(url: &str, bytes: &[u8]) -> Result<T> {
    serde_json::from_slice(bytes).map_err(|e| Error::Http {
        url: url.to_owned(),
        reason: format!("the response is not the JSON the API documents: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sanitize_reproduces_thrustcurve_folder_and_file_names() {
        // Pairs from the real tree: metadata name -> folder / file stem.
        assert_eq!(
            sanitize_name("Public Missiles, Ltd."),
            "Public Missiles Ltd"
        );
        assert_eq!(sanitize_name("R.A.T.T. Works"), "RATT Works");
        assert_eq!(
            sanitize_name("Rocketvision Flight-Star"),
            "Rocketvision Flight-Star"
        );
        assert_eq!(sanitize_name("1/8A0.3"), "18A03");
        assert_eq!(sanitize_name("1/2A6"), "12A6");
        assert_eq!(sanitize_name("../.."), "");
        assert_eq!(sanitize_name("  a ,  b "), "a b");
    }

    #[test]
    fn manufacturer_resolves_by_name_abbrev_or_folder() {
        let known = vec![
            ManufacturerMeta {
                name: "Public Missiles, Ltd.".into(),
                abbrev: "PML".into(),
            },
            ManufacturerMeta {
                name: "Estes Industries".into(),
                abbrev: "Estes".into(),
            },
        ];
        for given in ["Public Missiles, Ltd.", "pml", "Public Missiles Ltd"] {
            assert_eq!(resolve_manufacturer(given, &known).unwrap().abbrev, "PML");
        }
        let err = resolve_manufacturer("Estus", &known)
            .unwrap_err()
            .to_string();
        assert!(err.contains("\"Estus\""), "{err}");
        assert!(err.contains("Estes Industries (Estes)"), "{err}");
    }

    #[test]
    fn bad_base_url_is_rejected() {
        let mut o = FetchOptions::new(vec!["Estes".into()], "x");
        o.base_url = "ftp://example.org".into();
        let err = fetch_catalog(&o, &mut |_| {}).unwrap_err().to_string();
        assert!(err.contains("http://"), "{err}");
    }
}
