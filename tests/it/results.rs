//! The results file (MCAP, JSON messages with a derived JSON Schema): round trip of real
//! nomograms, compression, the schema against real messages, atomic writes, reader errors.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;

use rocketgram_core::nomogram::{NomogramOptions, nomogram};
use rocketgram_core::{FlightConfig, FlightModel, LaunchSite};
use rocketgram_io::catalog::{Catalog, CatalogMotor};
use rocketgram_io::compute::nomogram_record;
use rocketgram_io::results::{
    MESSAGE_ENCODING, NOMOGRAM_TOPIC, NomogramRecord, NomogramWriter, READS_VERSIONS, RecordKind,
    ResultsFile, SCHEMA_NAME, SCHEMA_VERSION, read_contents, read_results, record_schema,
};
use rocketgram_io::{Error, MessageAt};
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::shared_catalog;

fn catalog() -> &'static Catalog {
    static CATALOG: OnceLock<Catalog> = OnceLock::new();
    CATALOG.get_or_init(|| Catalog::open(&shared_catalog()).unwrap())
}

fn coarse() -> NomogramOptions {
    NomogramOptions {
        mass_points: 24,
        k_points: 24,
        extra_apogee_m: vec![1234.0],
        ..NomogramOptions::default()
    }
}

/// A small, a middle and a large motor of the real catalogue.
fn motors() -> Vec<&'static CatalogMotor> {
    let cat = catalog();
    vec![
        cat.find_in("C6", Some("Estes")).unwrap(),
        cat.find_in("J350W", Some("AeroTech")).unwrap(),
        cat.find_in("M1297W", Some("AeroTech")).unwrap(),
    ]
}

/// Records of the three motors, computed once.
fn records() -> &'static [NomogramRecord] {
    static RECORDS: OnceLock<Vec<NomogramRecord>> = OnceLock::new();
    RECORDS.get_or_init(|| {
        let site = LaunchSite {
            altitude_m: 1400.0,
            temperature_offset_k: 5.0,
        };
        motors()
            .iter()
            .map(|m| nomogram_record(m, &site, &FlightConfig::default(), &coarse()).unwrap())
            .collect()
    })
}

fn write_all(path: &Path, records: &[NomogramRecord]) {
    let mut w = NomogramWriter::create(path).unwrap();
    for (i, r) in records.iter().enumerate() {
        let at = w.write(r).unwrap();
        assert_eq!(at.index as usize, i);
        assert_eq!(at.log_time_ns, i as u64 * 1_000_000_000);
    }
    let done = w.finish().unwrap();
    assert_eq!(done.messages as usize, records.len());
    assert_eq!(done.bytes, std::fs::metadata(path).unwrap().len());
}

#[test]
fn real_nomograms_read_back_equal_with_their_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.mcap");
    let written = records();
    write_all(&path, written);
    let read = read_results(&path).unwrap();
    assert_eq!(read.len(), 3);
    // Bit-exact: every f64 of the surfaces and lines survives the JSON round trip.
    assert_eq!(read, written);

    let site = LaunchSite {
        altitude_m: 1400.0,
        temperature_offset_k: 5.0,
    };
    for (record, motor) in read.iter().zip(motors()) {
        let curve = motor.selected();
        assert_eq!(record.schema_version, SCHEMA_VERSION);
        assert_eq!(record.motor.designation, motor.designation);
        assert_eq!(record.motor.manufacturer, motor.manufacturer);
        assert_eq!(record.motor.motor_id, motor.motor_id);
        assert_eq!(record.motor.simfile_id, curve.simfile_id);
        // The file name carries the simfile id: `<commonName>_<simfileId>.<ext>`.
        let id = curve.simfile_id.as_deref().unwrap();
        assert!(
            record.motor.source_file.contains(id),
            "{}",
            record.motor.source_file
        );
        let sha = Sha256::digest(std::fs::read(&curve.path).unwrap());
        let hex: String = sha.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(record.motor.source_sha256, hex);
        assert_eq!(record.motor.total_impulse_ns, curve.total_impulse_ns);
        // The nomogram is what the core computes for this motor, site and options.
        let m = motor.to_motor();
        let model = FlightModel::new(&m, &site, &FlightConfig::default()).unwrap();
        assert_eq!(record.nomogram, nomogram(&m, &model, &coarse()).unwrap());
        assert_eq!(record.site.density_kg_m3, model.site_density_kg_m3());
        assert_eq!(record.nomogram.delay_lines.len(), m.delays.seconds.len());
        assert!(
            record
                .nomogram
                .apogee_lines
                .iter()
                .any(|l| l.target == 1234.0)
        );
        // Flag counts and worst fidelity agree with the data they summarise.
        let flags = &record.nomogram.surfaces.flags;
        assert_eq!(
            record.flagged_points.no_liftoff,
            flags.iter().filter(|&&f| f & 4 != 0).count()
        );
        let worst = record
            .lines()
            .flat_map(|l| &l.pieces)
            .map(|p| p.max_rel_deviation)
            .fold(0.0, f64::max);
        assert_eq!(record.worst_rel_deviation, worst);
        assert!(
            worst > 0.0 && worst < 1e-2,
            "{} worst {worst}",
            record.motor.designation
        );
    }
}

#[test]
fn chunks_are_zstd_compressed_and_the_summary_is_stable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.mcap");
    write_all(&path, records());
    let file = ResultsFile::open(&path).unwrap();
    let summary = file.summary().unwrap();
    assert!(summary.chunks >= 1);
    assert!(
        summary.chunk_compression.iter().all(|c| c == "zstd"),
        "{:?}",
        summary.chunk_compression
    );
    let json_bytes: usize = records()
        .iter()
        .map(|r| serde_json::to_vec(r).unwrap().len())
        .sum();
    let file_bytes = std::fs::metadata(&path).unwrap().len() as usize;
    assert!(
        file_bytes * 2 < json_bytes,
        "file {file_bytes} B vs JSON {json_bytes} B"
    );
    assert!(summary.compressed_bytes < summary.uncompressed_bytes);
    // Sizes depend on the zstd version: the snapshot holds the structure only.
    insta::assert_json_snapshot!(
        "mcap_summary",
        serde_json::json!({ "channels": summary.channels, "messages": summary.messages })
    );
}

#[test]
fn json_schema_snapshot() {
    insta::assert_json_snapshot!("nomogram_record_schema", record_schema());
}

/// Checks `value` against the subset of JSON Schema that schemars emits (inlined: no `$ref`).
fn check(value: &Value, schema: &Value, path: &str, errors: &mut Vec<String>) {
    if schema == &Value::Bool(true) {
        return;
    }
    if let Some(any) = schema.get("anyOf").or_else(|| schema.get("oneOf")) {
        let ok = any.as_array().unwrap().iter().any(|s| {
            let mut e = Vec::new();
            check(value, s, path, &mut e);
            e.is_empty()
        });
        if !ok {
            errors.push(format!("{path}: matches no alternative"));
        }
        return;
    }
    if let Some(c) = schema.get("const") {
        if c != value {
            errors.push(format!("{path}: {value} is not {c}"));
        }
    }
    if let Some(e) = schema.get("enum") {
        if !e.as_array().unwrap().contains(value) {
            errors.push(format!("{path}: {value} not in {e}"));
        }
    }
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().map(|v| v.as_str().unwrap()).collect(),
            _ => panic!("{path}: odd type {t}"),
        };
        let actual = match value {
            Value::Null => "null",
            Value::Bool(_) => "boolean",
            Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
            Value::Number(_) => "number",
            Value::String(_) => "string",
            Value::Array(_) => "array",
            Value::Object(_) => "object",
        };
        let ok = types.contains(&actual) || (actual == "integer" && types.contains(&"number"));
        if !ok {
            errors.push(format!("{path}: {actual} where the schema says {types:?}"));
            return;
        }
    }
    match value {
        Value::Object(map) => {
            let props = schema.get("properties").and_then(Value::as_object);
            for req in schema
                .get("required")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
            {
                if !map.contains_key(req.as_str().unwrap()) {
                    errors.push(format!("{path}: required {req} missing"));
                }
            }
            for (k, v) in map {
                match props.and_then(|p| p.get(k)) {
                    Some(s) => check(v, s, &format!("{path}.{k}"), errors),
                    None => errors.push(format!("{path}.{k}: not in the schema")),
                }
            }
        }
        Value::Array(items) => {
            let prefix = schema.get("prefixItems").and_then(Value::as_array);
            for (i, v) in items.iter().enumerate() {
                let s = prefix
                    .and_then(|p| p.get(i))
                    .or_else(|| schema.get("items"));
                match s {
                    Some(s) => check(v, s, &format!("{path}[{i}]"), errors),
                    None => errors.push(format!("{path}[{i}]: no item schema")),
                }
            }
            let len = items.len() as u64;
            if schema
                .get("minItems")
                .and_then(Value::as_u64)
                .is_some_and(|m| len < m)
                || schema
                    .get("maxItems")
                    .and_then(Value::as_u64)
                    .is_some_and(|m| len > m)
            {
                errors.push(format!("{path}: {len} items outside minItems/maxItems"));
            }
        }
        _ => {}
    }
}

#[test]
fn every_field_of_real_messages_is_in_the_schema() {
    let schema = record_schema();
    assert!(
        !schema.to_string().contains("$ref"),
        "Foxglove needs inlined subschemas"
    );
    for record in records() {
        let value = serde_json::to_value(record).unwrap();
        let mut errors = Vec::new();
        check(&value, &schema, "$", &mut errors);
        assert!(
            errors.is_empty(),
            "{}: {errors:#?}",
            record.motor.designation
        );
    }
    // The checker is not vacuous: a stray field, a wrong type and a missing field are caught.
    let mut value = serde_json::to_value(&records()[0]).unwrap();
    value["motor"]["colour"] = Value::from("red");
    value["site"]["altitude_m"] = Value::from("high");
    value["options"]
        .as_object_mut()
        .unwrap()
        .remove("mass_points");
    let mut errors = Vec::new();
    check(&value, &schema, "$", &mut errors);
    assert_eq!(errors.len(), 3, "{errors:#?}");
}

#[test]
fn a_writer_dropped_without_finish_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.mcap");
    {
        let mut w = NomogramWriter::create(&path).unwrap();
        w.write(&records()[0]).unwrap();
        // The temporary file and the lock file exist beside the target while writing...
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        assert!(dir.path().join("out.mcap.lock").exists());
        assert!(!path.exists());
    }
    // ...and is gone after the drop; the target never appeared.
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

    // A finished file replaces an older one, leaving exactly one file.
    std::fs::write(&path, b"old").unwrap();
    write_all(&path, &records()[..1]);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    assert_eq!(read_results(&path).unwrap().len(), 1);
}

#[test]
fn the_writer_refuses_non_finite_numbers_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let mut record = records()[0].clone();
    record.nomogram.surfaces.apex_time_s[5] = f64::NAN;
    let mut w = NomogramWriter::create(&dir.path().join("nan.mcap")).unwrap();
    let err = w.write(&record).unwrap_err();
    assert!(
        matches!(&err, Error::NonFinite { designation, field, .. }
            if designation == &record.motor.designation && field == "nomogram.surfaces.apex_time_s"),
        "{err:?}"
    );
    let e = err.to_string();
    assert!(
        e.contains("nomogram.surfaces.apex_time_s") && e.contains(&record.motor.designation),
        "{e}"
    );
    assert_eq!(w.messages(), 0);
}

/// Writes raw messages on the nomogram topic with the real schema, for the reader's errors.
fn write_raw(path: &Path, messages: &[Vec<u8>]) {
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(path).unwrap(),
    ))
    .unwrap();
    let schema = serde_json::to_vec(&record_schema()).unwrap();
    let sid = w.add_schema(SCHEMA_NAME, "jsonschema", &schema).unwrap();
    let cid = w
        .add_channel(sid, NOMOGRAM_TOPIC, MESSAGE_ENCODING, &Default::default())
        .unwrap();
    for (i, data) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: cid,
            sequence: i as u32,
            log_time: i as u64,
            publish_time: i as u64,
        };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn reader_errors_name_the_file_message_and_motor() {
    let dir = tempfile::tempdir().unwrap();

    let not_mcap = dir.path().join("x.mcap");
    std::fs::write(&not_mcap, "{\"json\": true}").unwrap();
    let err = read_results(&not_mcap).unwrap_err();
    assert!(
        matches!(&err, Error::NotMcap { path } if path == &not_mcap),
        "{err:?}"
    );
    let e = err.to_string();
    assert!(
        e.contains("x.mcap") && e.contains("not an MCAP file"),
        "{e}"
    );

    let good = serde_json::to_value(&records()[1]).unwrap();
    let mut future = good.clone();
    future["schema_version"] = Value::from(SCHEMA_VERSION + 1);
    let mut broken = good.clone();
    broken["nomogram"]["surfaces"]["apogee_m"] = Value::from("lots");
    let versioned = dir.path().join("v.mcap");
    write_raw(
        &versioned,
        &[
            serde_json::to_vec(&good).unwrap(),
            serde_json::to_vec(&future).unwrap(),
        ],
    );
    let err = read_results(&versioned).unwrap_err();
    let expected_at = MessageAt {
        kind: RecordKind::Nomogram,
        index: 1,
        motor: Some("J350W".to_owned()),
    };
    assert!(
        matches!(&err, Error::SchemaVersion { at, found, readable, .. }
            if *at == expected_at && *found == SCHEMA_VERSION + 1 && *readable == READS_VERSIONS),
        "{err:?}"
    );
    let e = err.to_string();
    assert!(
        e.contains("message 1 (motor J350W)")
            && e.contains(&format!("schema version {}", SCHEMA_VERSION + 1)),
        "{e}"
    );

    let malformed = dir.path().join("m.mcap");
    write_raw(
        &malformed,
        &[
            serde_json::to_vec(&broken).unwrap(),
            b"{\"schema_version\": 1, \"motor\": ".to_vec(),
        ],
    );
    let file = ResultsFile::open(&malformed).unwrap();
    let errors: Vec<String> = file
        .records()
        .unwrap()
        .map(|r| r.unwrap_err().to_string())
        .collect();
    assert!(
        errors[0].contains("message 0 (motor J350W): malformed record"),
        "{}",
        errors[0]
    );
    assert!(
        errors[0].contains("apogee_m")
            || errors[0].contains("lots")
            || errors[0].contains("invalid type"),
        "{}",
        errors[0]
    );
    assert!(
        errors[1].contains("message 1: malformed record"),
        "{}",
        errors[1]
    );

    // A record edited into a motor the core rejects (loaded mass below the propellant's).
    let mut invalid = good.clone();
    invalid["motor"]["loaded_mass_kg"] = Value::from(0.001);
    let edited = dir.path().join("e.mcap");
    write_raw(&edited, &[serde_json::to_vec(&invalid).unwrap()]);
    let err = read_results(&edited).unwrap_err();
    assert!(
        matches!(&err, Error::InvalidRecord { at, source, .. }
            if at.index == 0 && at.motor.as_deref() == Some("J350W")
                && matches!(**source, rocketgram_core::Error::OutOfRange { name: "propellant mass", .. })),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .contains("message 0 (motor J350W): propellant mass"),
        "{err}"
    );
}

/// A nomogram topic on a channel with another schema is refused, naming what was found.
#[test]
fn reader_refuses_a_channel_with_another_schema() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("other.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let sid = w.add_schema("other.Schema", "jsonschema", b"{}").unwrap();
    let cid = w
        .add_channel(sid, NOMOGRAM_TOPIC, "cbor", &Default::default())
        .unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: cid,
        sequence: 0,
        log_time: 0,
        publish_time: 0,
    };
    w.write_to_known_channel(&header, b"{}").unwrap();
    w.finish().unwrap();
    let err = read_results(&path).unwrap_err();
    assert!(
        matches!(&err, Error::WrongChannel { at, encoding, schema, .. }
            if at.index == 0 && encoding == "cbor" && schema == "other.Schema"),
        "{err:?}"
    );
    let e = err.to_string();
    assert!(
        e.contains(
            "message 0: topic /nomogram has encoding `cbor` and schema `other.Schema`; \
             expected `json` and `rocketgram.NomogramRecord`"
        ),
        "{e}"
    );
}

// ---- `rocketgram nomograms` ----

fn cli(args: &[&str]) -> (std::process::ExitCode, String) {
    use clap::Parser;
    let mut out = Vec::new();
    let code = rocketgram_cli::run(rocketgram_cli::Cli::parse_from(args), &mut out).unwrap();
    (code, String::from_utf8(out).unwrap())
}

fn index_of(path: &Path) -> Value {
    let index = format!("{}.json", path.display());
    serde_json::from_slice(&std::fs::read(index).unwrap()).unwrap()
}

#[test]
fn cli_nomograms_writes_the_selection_in_catalogue_order() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("n.mcap");
    let catalog_dir = shared_catalog();
    let (code, text) = cli(&[
        "rocketgram",
        "--catalog",
        catalog_dir.to_str().unwrap(),
        "nomograms",
        "--motor",
        "J350W",
        "--motor",
        "H128W",
        "--motor",
        "J350W",
        "--grid",
        "16",
        "--site-altitude",
        "4600ft",
        "--apogee-line",
        "1000m",
        "--delay-tolerance",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--json-index",
    ]);
    assert_eq!(code, std::process::ExitCode::SUCCESS, "{text}");
    assert!(text.contains("2 of 2 motors done, 0 failed"), "{text}");
    let records = read_results(&out).unwrap();
    // Catalogue order (by class: H before J), the duplicate once.
    let cat = catalog();
    let pos = |d: &str| {
        cat.motors()
            .iter()
            .position(|m| m.designation == d)
            .unwrap()
    };
    assert!(pos("H128W") < pos("J350W"));
    let names: Vec<&str> = records
        .iter()
        .map(|r| r.motor.designation.as_str())
        .collect();
    assert_eq!(names, ["H128W", "J350W"]);
    for r in &records {
        assert_eq!(r.options.mass_points, 16);
        assert_eq!(r.options.k_points, 16);
        assert_eq!(r.site.altitude_m, 4600.0 * 0.3048);
        assert_eq!(r.options.delay_tolerance_s, 2.0);
        assert!(
            r.nomogram
                .apogee_lines
                .iter()
                .any(|l| l.target == 1000.0 && !l.pieces.is_empty())
        );
        for d in &r.nomogram.delay_lines {
            assert_eq!(d.early_edge.target, d.delay_s - 2.0);
        }
    }
    let index = index_of(&out);
    assert_eq!(index["motors_done"], 2);
    assert_eq!(index["motors_failed"], 0);
    for (i, (entry, r)) in index["motors"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&records)
        .enumerate()
    {
        assert_eq!(entry["designation"], r.motor.designation.as_str());
        assert_eq!(entry["status"], "ok");
        assert_eq!(entry["message_index"], i);
        assert_eq!(entry["log_time_ns"], i as u64 * 1_000_000_000);
        assert_eq!(entry["lines"], r.drawn_lines());
        assert_eq!(
            entry["worst_rel_deviation"].as_f64().unwrap(),
            r.worst_rel_deviation
        );
    }
}

#[test]
fn cli_nomograms_isolates_a_failing_motor_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    let maker = dir.path().join("cat/Acme");
    std::fs::create_dir_all(&maker).unwrap();
    // Accepted by the parser (finite, positive numbers), but 1e300 N on 20 g overflows the
    // flight: the engine reports a diverged integration.
    std::fs::write(
        maker.join("X1e300_1.eng"),
        "X1e300 29 100 P 0.01 0.02 Acme\n0.0 1e300\n1.0 1e300\n1.1 0\n",
    )
    .unwrap();
    std::fs::write(
        maker.join("F20_2.eng"),
        "F20 29 100 4-7 0.03 0.08 Acme\n0.0 20\n1.0 20\n1.1 0\n",
    )
    .unwrap();
    let out = dir.path().join("n.mcap");
    let cat = dir.path().join("cat");
    let (code, text) = cli(&[
        "rocketgram",
        "--catalog",
        cat.to_str().unwrap(),
        "nomograms",
        "--grid",
        "8",
        "--threads",
        "2",
        "-o", // the short form of --out
        out.to_str().unwrap(),
        "--json-index",
    ]);
    assert_eq!(code, std::process::ExitCode::FAILURE, "{text}");
    assert!(
        text.contains("failed: X1e300 (Acme): integration diverged"),
        "{text}"
    );
    assert!(text.contains("1 of 2 motors done, 1 failed"), "{text}");
    let records = read_results(&out).unwrap();
    assert_eq!(records.len(), 1);
    assert_eq!(records[0].motor.designation, "F20");
    assert_eq!(records[0].motor.delays_s, [4.0, 7.0]);
    // The results file itself names the missing motor and the error.
    let contents = read_contents(&out).unwrap();
    assert_eq!(contents.nomograms, records);
    assert_eq!(contents.failures.len(), 1);
    let f = &contents.failures[0];
    assert_eq!(
        (f.designation.as_str(), f.manufacturer.as_str()),
        ("X1e300", "Acme")
    );
    assert_eq!(f.source_file, "X1e300_1.eng");
    assert_eq!(f.schema_version, SCHEMA_VERSION);
    assert!(f.error.contains("diverged"), "{}", f.error);
    let index = index_of(&out);
    let motors = index["motors"].as_array().unwrap();
    let failed = motors
        .iter()
        .find(|m| m["designation"] == "X1e300")
        .unwrap();
    assert_eq!(failed["status"], "failed");
    assert!(failed["error"].as_str().unwrap().contains("diverged"));
    assert!(failed["message_index"].is_null());
    let ok = motors.iter().find(|m| m["designation"] == "F20").unwrap();
    assert_eq!(ok["message_index"], 0);
    // Nothing but the two outputs is left in the output folder.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

#[test]
fn cli_nomograms_output_does_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let catalog_dir = shared_catalog();
    let run = |threads: &str| {
        let out = dir.path().join(format!("t{threads}.mcap"));
        let (code, text) = cli(&[
            "rocketgram",
            "--catalog",
            catalog_dir.to_str().unwrap(),
            "nomograms",
            "--manufacturer",
            "Estes",
            "--grid",
            "10",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, std::process::ExitCode::SUCCESS, "{text}");
        std::fs::read(out).unwrap()
    };
    let one = run("1");
    assert_eq!(one, run("3"));
    let n = catalog()
        .select(&rocketgram_io::catalog::Filter {
            manufacturer: Some("Estes".into()),
            class: None,
            diameter_mm: None,
        })
        .len();
    assert!(n >= 4, "enough motors to finish out of order: {n}");
    let path = dir.path().join("t1.mcap");
    assert_eq!(read_results(&path).unwrap().len(), n);
}

#[test]
fn a_batch_stopped_by_its_callback_writes_no_file_and_says_how_far_it_got() {
    use rocketgram_io::batch::{BatchSetup, write_nomograms};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stopped.mcap");
    let setup = BatchSetup {
        site: LaunchSite::default(),
        config: FlightConfig::default(),
        options: NomogramOptions {
            mass_points: 8,
            k_points: 8,
            ..NomogramOptions::default()
        },
        threads: Some(2),
    };
    let mut seen = Vec::new();
    let err = write_nomograms(
        &motors(),
        &setup,
        &out,
        &AtomicBool::new(false),
        &mut |i, result| {
            assert!(result.is_ok(), "{result:?}");
            seen.push(i);
            if i == 1 {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        },
    )
    .unwrap_err();
    assert_eq!(
        seen,
        [0, 1],
        "called in order, and not again after the stop"
    );
    assert!(
        matches!(
            err,
            rocketgram_io::Error::Cancelled {
                done: 2,
                total: 3,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("stopped.mcap"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// Issue 14: a stop flag set while a motor is under way ends that motor between grid rows,
/// not at its end. One motor on a 1024 × 1024 grid on one thread is a million flights (4 s or
/// more); the flag is set after 200 ms, and the run must end cancelled, with nothing written,
/// within 2 s of it (a grid row is about a thousand flights).
#[test]
fn a_stop_flag_ends_the_motor_under_way() {
    use rocketgram_io::batch::{BatchSetup, write_nomograms};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stopped.mcap");
    let setup = BatchSetup {
        site: LaunchSite::default(),
        config: FlightConfig::default(),
        options: NomogramOptions {
            mass_points: 1024,
            k_points: 1024,
            ..NomogramOptions::default()
        },
        threads: Some(1),
    };
    let stop = AtomicBool::new(false);
    let motor = catalog().find_in("M1297W", Some("AeroTech")).unwrap();
    let (err, after_stop) = std::thread::scope(|scope| {
        let setter = scope.spawn(|| {
            std::thread::sleep(std::time::Duration::from_millis(200));
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
            std::time::Instant::now()
        });
        let err = write_nomograms(&[motor], &setup, &out, &stop, &mut |_, r| {
            panic!("no motor is finished: {r:?}")
        })
        .unwrap_err();
        (err, setter.join().unwrap().elapsed())
    });
    assert!(
        after_stop < std::time::Duration::from_secs(2),
        "the motor under way ran on for {after_stop:?} after the stop"
    );
    assert!(
        matches!(
            err,
            rocketgram_io::Error::Cancelled {
                done: 0,
                total: 1,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// `-o aerotech.pdf` in the plain binary (no drawing) is refused before any work, saying how
/// to get the drawing command; nothing is written.
#[test]
fn cli_nomograms_refuses_a_pdf_output_in_the_binary_and_names_the_package() {
    use clap::Parser;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("aerotech.PDF");
    let argv = [
        "rocketgram",
        "nomograms",
        "--motor",
        "J350W",
        "-o",
        out.to_str().unwrap(),
    ];
    let mut text = Vec::new();
    let err = rocketgram_cli::run(rocketgram_cli::Cli::parse_from(argv), &mut text).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains(rocketgram_cli::NEEDS_PYTHON), "{msg}");
    assert!(msg.contains("pip install 'rocketgram[plot]'"), "{msg}");
    assert!(
        msg.contains("--out FILE.mcap writes the results file alone"),
        "{msg}"
    );
    // `render` is refused the same way.
    let argv = [
        "rocketgram",
        "render",
        "x.mcap",
        "-o",
        out.to_str().unwrap(),
    ];
    let err = rocketgram_cli::run(rocketgram_cli::Cli::parse_from(argv), &mut text).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("`rocketgram render`: drawing (PDF pages with matplotlib, web sites) runs in the Python package"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// A host that draws: records what it was asked to draw and answers with `status`.
struct Recorder {
    drawn: Vec<rocketgram_cli::Drawing>,
    status: rocketgram_cli::Exit,
}

impl rocketgram_cli::Host for Recorder {
    fn can_draw(&self) -> bool {
        true
    }
    fn draw(&mut self, drawing: &rocketgram_cli::Drawing) -> anyhow::Result<rocketgram_cli::Exit> {
        self.drawn.push(drawing.clone());
        Ok(self.status)
    }
}

/// With a PDF, `nomograms` computes the results file (kept as --results), then hands the
/// host the `render` of it with the page options (the rocket file and units too) and the
/// global `--catalog`, and fails when the drawing fails.
#[test]
fn cli_nomograms_to_pdf_computes_the_results_file_then_hands_over_render() {
    use clap::Parser;
    use rocketgram_cli::{Cli, Exit, run_with};
    let dir = tempfile::tempdir().unwrap();
    let pdf = dir.path().join("two.pdf");
    let kept = dir.path().join("kept.mcap");
    let png = dir.path().join("png");
    let catalog_dir = shared_catalog();
    let argv = [
        "rocketgram",
        "--catalog",
        catalog_dir.to_str().unwrap(),
        "nomograms",
        "--motor",
        "J350W",
        "--motor",
        "H128W",
        "--grid",
        "8",
        "-o",
        pdf.to_str().unwrap(),
        "--results",
        kept.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--dpi",
        "99",
        "--no-progress",
        "--rocket",
        "my.toml",
        "--units",
        "imperial",
    ];
    for status in [Exit::Success, Exit::Failure] {
        let mut host = Recorder {
            drawn: Vec::new(),
            status,
        };
        let mut text = Vec::new();
        let exit = run_with(Cli::parse_from(argv), &mut text, &mut host).unwrap();
        assert_eq!(exit, status, "the drawing's status is the command's");
        let names: Vec<String> = read_results(&kept)
            .unwrap()
            .into_iter()
            .map(|r| r.motor.designation)
            .collect();
        assert_eq!(names, ["H128W", "J350W"]);
        let [drawing] = host.drawn.as_slice() else {
            panic!("{:?}", host.drawn)
        };
        assert_eq!(drawing.command, "render");
        assert_eq!(
            drawing.args,
            serde_json::json!({
                "results": kept.to_str().unwrap(),
                "out": pdf.to_str().unwrap(),
                "motors": [],
                "manufacturer": null,
                "png": png.to_str().unwrap(),
                "dpi": 99,
                "jobs": null,
                "no_progress": true,
                "rocket": "my.toml",
                "units": "imperial",
                "catalog": catalog_dir.to_str().unwrap(),
            })
        );
        assert!(
            String::from_utf8(text)
                .unwrap()
                .contains("2 of 2 motors done, 0 failed")
        );
        // The PDF is the host's to write; nothing else appears.
        assert!(!pdf.exists() && !png.exists());
    }
    // Page options without a PDF, and a results file that would overwrite the PDF, are usage
    // mistakes caught before any work.
    let mcap = dir.path().join("n.mcap");
    for bad in [
        vec![
            "--motor",
            "J350W",
            "-o",
            mcap.to_str().unwrap(),
            "--png",
            "p",
        ],
        vec![
            "--motor",
            "J350W",
            "-o",
            pdf.to_str().unwrap(),
            "--results",
            pdf.to_str().unwrap(),
        ],
        vec![
            "--motor",
            "J350W",
            "-o",
            mcap.to_str().unwrap(),
            "--rocket",
            "my.toml",
        ],
    ] {
        let mut argv = vec!["rocketgram", "nomograms"];
        argv.extend(bad);
        let mut host = Recorder {
            drawn: Vec::new(),
            status: Exit::Success,
        };
        let err = run_with(Cli::parse_from(argv), &mut Vec::new(), &mut host).unwrap_err();
        assert!(err.to_string().contains("--results"), "{err}");
        assert!(host.drawn.is_empty());
    }
    assert!(!mcap.exists());
}

/// The exit statuses of the whole command line: 0 done, 1 failure, 2 bad usage (clap's).
#[test]
fn main_with_exit_statuses() {
    use rocketgram_cli::{Binary, Exit, main_with};
    let catalog_dir = shared_catalog();
    let cat = catalog_dir.to_str().unwrap();
    assert_eq!(
        main_with(["rocketgram", "--version"], &mut Binary),
        Exit::Success
    );
    assert_eq!(
        main_with(["rocketgram", "flight", "--mass"], &mut Binary),
        Exit::Usage
    );
    assert_eq!(
        main_with(["rocketgram", "nomograms", "--grid", "1"], &mut Binary),
        Exit::Usage
    );
    assert_eq!(
        main_with(
            [
                "rocketgram",
                "--catalog",
                cat,
                "catalog",
                "show",
                "J350W",
                "--json"
            ],
            &mut Binary
        ),
        Exit::Success
    );
    assert_eq!(
        main_with(
            ["rocketgram", "--catalog", cat, "catalog", "show", "Z9999"],
            &mut Binary
        ),
        Exit::Failure
    );
    assert_eq!(
        main_with(
            ["rocketgram", "render", "x.mcap", "-o", "x.pdf"],
            &mut Binary
        ),
        Exit::Failure
    );
}

/// A results file of one real motor (Estes C6) on a 6 x 6 grid, and what it holds.
fn small_results_file(path: &Path) -> rocketgram_io::results::Contents {
    let options = NomogramOptions {
        mass_points: 6,
        k_points: 6,
        ..NomogramOptions::default()
    };
    let motor = catalog().find_in("C6", Some("Estes")).unwrap();
    let record = nomogram_record(
        motor,
        &LaunchSite::default(),
        &FlightConfig::default(),
        &options,
    )
    .unwrap();
    write_all(path, std::slice::from_ref(&record));
    read_contents(path).unwrap()
}

/// Whether `e` is one of the reader's refusals of a file (`ResultsFileError` in Python).
fn is_refusal(e: &Error) -> bool {
    matches!(
        e,
        Error::NotMcap { .. }
            | Error::ResultsCorrupt { .. }
            | Error::ResultsRead { .. }
            | Error::NoSummary { .. }
            | Error::WrongChannel { .. }
            | Error::SchemaVersion { .. }
            | Error::MalformedRecord { .. }
            | Error::InvalidRecord { .. }
    )
}

/// Opens, reads every record and the summary of `path`.
fn read_everything(
    path: &Path,
) -> rocketgram_io::Result<(
    rocketgram_io::results::Contents,
    rocketgram_io::results::FileSummary,
)> {
    let file = ResultsFile::open(path)?;
    Ok((file.contents()?, file.summary()?))
}

/// Issue 14, items 1 and 2: a flipped bit once aborted the process (an allocation of a size
/// read from a corrupt zstd chunk) or decoded to other numbers (chunk CRCs were not checked).
/// Every bit of the first 512 bytes of the chunk and a seeded sample of 3000 bits of the whole
/// file are flipped one at a time: each flip must be refused with a reader error (the data
/// section, summary and chunk CRCs cover every byte), never abort, never read as other numbers.
#[test]
fn every_bit_flip_of_a_results_file_is_refused_or_harmless() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.mcap");
    let original = small_results_file(&path);
    let summary = ResultsFile::open(&path).unwrap().summary().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let chunk = mcap::Summary::read(&bytes).unwrap().unwrap().chunk_indexes[0].clone();
    let chunk_start = chunk.chunk_start_offset as usize;
    let chunk_end = chunk_start + chunk.chunk_length as usize;
    let mut bits: Vec<usize> = (chunk_start * 8..(chunk_start + 512).min(chunk_end) * 8).collect();
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..3000 {
        // xorshift64*
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let r = state.wrapping_mul(0x2545_F491_4F6C_DD1D);
        bits.push((r % (bytes.len() as u64 * 8)) as usize);
    }
    let flipped = dir.path().join("flipped.mcap");
    let (mut refused, mut harmless) = (0, 0);
    let mut chunk_named = 0;
    for &bit in &bits {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        std::fs::write(&flipped, &b).unwrap();
        match read_everything(&flipped) {
            Ok((contents, s)) => {
                assert!(
                    contents == original && s == summary,
                    "bit {bit} (byte {}) decodes to other contents",
                    bit / 8
                );
                harmless += 1;
            }
            Err(e) => {
                assert!(is_refusal(&e), "bit {bit}: not a reader error: {e:?}");
                if matches!(e, Error::ResultsCorrupt { .. }) {
                    chunk_named += 1;
                }
                refused += 1;
            }
        }
    }
    assert_eq!(refused + harmless, bits.len());
    // Every byte is under a CRC, so nothing is harmless, and all but the magic is caught by the
    // integrity check.
    assert_eq!(harmless, 0, "{harmless} flips read as the original");
    assert!(
        chunk_named > bits.len() * 9 / 10,
        "{chunk_named} of {refused}"
    );
}

/// The CRCs name what they cover: the data section CRC for any byte of the data section; a
/// chunk's own CRC, naming the chunk, in a file without a data section CRC; the summary CRC.
#[test]
fn crc_mismatches_name_the_data_section_the_chunk_and_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.mcap");
    small_results_file(&path);
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunk = &summary.chunk_indexes[0];
    let flipped = dir.path().join("flipped.mcap");
    let error = |b: &[u8]| {
        std::fs::write(&flipped, b).unwrap();
        read_everything(&flipped).unwrap_err()
    };
    // A byte of the chunk's compressed data, near its end.
    let in_chunk = (chunk.chunk_start_offset + chunk.chunk_length - 8) as usize;
    let mut b = bytes.clone();
    b[in_chunk] ^= 0x10;
    let e = error(&b);
    assert!(
        matches!(
            &e,
            Error::ResultsCorrupt {
                place: rocketgram_io::Place::DataSection,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("data section: CRC mismatch"), "{e}");

    // Footer: opcode, length, summary start (8), summary offset start (8), CRC (4); magic (8).
    let footer = bytes.len() - 8 - 29;
    let summary_start =
        u64::from_le_bytes(bytes[footer + 9..footer + 17].try_into().unwrap()) as usize;
    // The data end record (opcode 0x0f, length 4, CRC) right before the summary: CRC 0 means
    // "not available", so only the chunk's own CRC is left to catch a flip. Some flips zstd
    // itself detects ("Data corruption detected"); the others decode to other bytes, which
    // the chunk CRC must catch, naming the chunk.
    let data_end = summary_start - 13;
    assert_eq!(bytes[data_end], 0x0f);
    let (mut by_crc, mut by_zstd) = (0, 0);
    let compressed_end = (chunk.chunk_start_offset + chunk.chunk_length) as usize;
    for at in compressed_end - 200..compressed_end {
        let mut b = bytes.clone();
        b[data_end + 9..data_end + 13].copy_from_slice(&[0; 4]);
        b[at] ^= 0x10;
        let e = error(&b);
        assert!(
            matches!(&e, Error::ResultsCorrupt { place: rocketgram_io::Place::Chunk { index: 0, offset }, .. }
                if *offset == chunk.chunk_start_offset),
            "byte {at}: {e:?}"
        );
        let e = e.to_string();
        assert!(
            e.contains(&format!("chunk 0 (at byte {})", chunk.chunk_start_offset)),
            "{e}"
        );
        if e.contains("CRC mismatch") {
            by_crc += 1;
        } else {
            by_zstd += 1;
        }
    }
    assert!(
        by_crc > 0,
        "{by_crc} flips caught by the chunk CRC, {by_zstd} by zstd"
    );

    // A byte of the summary (the first channel's topic is in it).
    let mut b = bytes.clone();
    b[summary_start + 20] ^= 0x01;
    let e = error(&b);
    assert!(
        matches!(
            &e,
            Error::ResultsCorrupt {
                place: rocketgram_io::Place::Summary,
                ..
            }
        ),
        "{e:?}"
    );
}

/// Sizes read from a file never make the reader allocate them: a record inside a chunk
/// claiming 2^62 bytes (the abort of issue 14, item 1, in a file without CRCs to catch it) and
/// a chunk claiming more than `MAX_CHUNK_BYTES` uncompressed are refused, naming the chunk.
#[test]
fn a_chunk_claiming_more_than_the_limit_is_refused_before_allocating() {
    use rocketgram_io::results::MAX_CHUNK_BYTES;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plain.mcap");
    let payload = serde_json::to_vec(&serde_json::json!({"marker": "PAYLOAD-MARKER"})).unwrap();
    {
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .calculate_chunk_crcs(false)
            .calculate_data_section_crc(false)
            .create(std::io::BufWriter::new(
                std::fs::File::create(&path).unwrap(),
            ))
            .unwrap();
        let schema = serde_json::to_vec(&record_schema()).unwrap();
        let sid = w.add_schema(SCHEMA_NAME, "jsonschema", &schema).unwrap();
        let cid = w
            .add_channel(sid, NOMOGRAM_TOPIC, MESSAGE_ENCODING, &Default::default())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: cid,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, &payload).unwrap();
        w.finish().unwrap();
    }
    let bytes = std::fs::read(&path).unwrap();
    let chunk = mcap::Summary::read(&bytes).unwrap().unwrap().chunk_indexes[0].clone();
    let marker = bytes
        .windows(14)
        .position(|w| w == b"PAYLOAD-MARKER")
        .unwrap();
    let data = marker - b"{\"marker\":\"".len();
    // Message record: opcode, length (8), channel (2), sequence (4), log and publish time (16).
    let record = data - 22 - 9;
    assert_eq!(bytes[record], 0x05);
    let patched = dir.path().join("patched.mcap");
    let refusal = |b: &[u8]| {
        std::fs::write(&patched, b).unwrap();
        read_everything(&patched).unwrap_err()
    };

    let mut b = bytes.clone();
    b[record + 1..record + 9].copy_from_slice(&(1u64 << 62).to_le_bytes());
    let e = refusal(&b);
    assert!(
        matches!(&e, Error::ResultsCorrupt { place: rocketgram_io::Place::Chunk { index: 0, offset }, .. }
            if *offset == chunk.chunk_start_offset),
        "{e:?}"
    );

    // Chunk header: start and end time (16 bytes), then the uncompressed size.
    let size_at = chunk.chunk_start_offset as usize + 9 + 16;
    for claimed in [MAX_CHUNK_BYTES as u64 + 1, 4_000_000_000_000_000_000] {
        let mut b = bytes.clone();
        b[size_at..size_at + 8].copy_from_slice(&claimed.to_le_bytes());
        let e = refusal(&b).to_string();
        assert!(
            e.contains(&format!("chunk 0 (at byte {})", chunk.chunk_start_offset))
                && e.contains(&format!("claims {claimed} uncompressed bytes"))
                && e.contains(&MAX_CHUNK_BYTES.to_string()),
            "{e}"
        );
    }
}

/// Issue 14, item 8: options the core refuses (`mass_points = 1`, where `nomogram()` raises)
/// are refused before anything is written, and a run in which every motor fails (here a mass
/// range below every motor's loaded mass) keeps an existing results file and says so; without
/// one it writes nothing.
#[test]
fn a_run_that_cannot_write_a_nomogram_keeps_the_old_file() {
    use rocketgram_io::batch::{BatchSetup, write_nomograms};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("good.mcap");
    small_results_file(&out);
    let good = std::fs::read(&out).unwrap();
    let setup = |options: NomogramOptions| BatchSetup {
        site: LaunchSite::default(),
        config: FlightConfig::default(),
        options,
        threads: Some(1),
    };
    let c6 = [catalog().find_in("C6", Some("Estes")).unwrap()];
    let mut calls = 0;
    let grid_of_one = setup(NomogramOptions {
        mass_points: 1,
        ..NomogramOptions::default()
    });
    let err = write_nomograms(
        &c6,
        &grid_of_one,
        &out,
        &AtomicBool::new(false),
        &mut |_, _| {
            calls += 1;
            std::ops::ControlFlow::Continue(())
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            &err,
            Error::Core(rocketgram_core::Error::OutOfRange {
                name: "mass grid points",
                ..
            })
        ),
        "{err:?}"
    );
    assert_eq!(calls, 0);
    assert_eq!(std::fs::read(&out).unwrap(), good);

    let too_light = setup(NomogramOptions {
        mass_points: 6,
        k_points: 6,
        mass_range_kg: Some((0.001, 0.002)),
        ..NomogramOptions::default()
    });
    let mut failed = 0;
    let err = write_nomograms(
        &c6,
        &too_light,
        &out,
        &AtomicBool::new(false),
        &mut |_, r| {
            failed += usize::from(r.is_err());
            std::ops::ControlFlow::Continue(())
        },
    )
    .unwrap_err();
    assert_eq!(failed, 1);
    assert!(
        matches!(
            &err,
            Error::AllFailed {
                motors: 1,
                kept: true,
                ..
            }
        ),
        "{err:?}"
    );
    let message = err.to_string();
    assert!(
        message.contains("good.mcap")
            && message.contains("the existing file is unchanged")
            && message.contains("all 1 motors failed"),
        "{message}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), good);

    let fresh = dir.path().join("fresh.mcap");
    let err = write_nomograms(
        &c6,
        &too_light,
        &fresh,
        &AtomicBool::new(false),
        &mut |_, _| std::ops::ControlFlow::Continue(()),
    )
    .unwrap_err();
    assert!(
        matches!(&err, Error::AllFailed { kept: false, .. }),
        "{err:?}"
    );
    assert!(!fresh.exists());
    // Nothing but the good file, no temporary file left.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// Issue 14, item 6: an output path holding a symbolic link, a FIFO or a folder is refused
/// before anything is written and left as it was (a device node was once replaced by a regular
/// file); a regular file is replaced.
#[cfg(unix)]
#[test]
fn atomic_writes_refuse_non_regular_targets() {
    use rocketgram_io::SkipReason;
    use rocketgram_io::atomic::write_atomic;
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.txt");
    std::fs::write(&target, "target").unwrap();
    let link = dir.path().join("link.mcap");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let fifo = dir.path().join("fifo.mcap");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let folder = dir.path().join("folder.mcap");
    std::fs::create_dir(&folder).unwrap();
    for (path, what) in [
        (&link, None),
        (&fifo, Some("a FIFO")),
        (&folder, Some("a folder")),
    ] {
        let e = write_atomic(path, b"new").unwrap_err();
        match (&e, what) {
            (
                Error::NotRegularTarget {
                    found: SkipReason::Link,
                    ..
                },
                None,
            ) => {}
            (
                Error::NotRegularTarget {
                    found: SkipReason::NotRegular(w),
                    ..
                },
                Some(what),
            ) if *w == what => {}
            _ => panic!("{}: {e:?}", path.display()),
        }
        let e = NomogramWriter::create(path).unwrap_err();
        assert!(matches!(e, Error::NotRegularTarget { .. }), "{e:?}");
        assert!(
            e.to_string().contains("not a regular file") || e.to_string().contains("link"),
            "{e}"
        );
    }
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "target");
    assert!(folder.is_dir());
    write_atomic(&target, b"replaced").unwrap();
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "replaced");
    // The four entries above, no temporary file left.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
}

/// The umask of this process, from `/proc/self/status` (Linux).
#[cfg(target_os = "linux")]
fn umask() -> u32 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("Umask:")).unwrap();
    u32::from_str_radix(line["Umask:".len()..].trim(), 8).unwrap()
}

/// Issue 14, item 10: every atomic write (motor files, metadata, the JSON index, the results
/// file) gets the mode of a new file, `0666` less the umask, not the temporary file's `0600`.
#[cfg(target_os = "linux")]
#[test]
fn atomic_writes_get_the_umask_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let expected = 0o666 & !umask();
    let plain = dir.path().join("plain.json");
    rocketgram_io::atomic::write_atomic(&plain, b"{}").unwrap();
    let results = dir.path().join("results.mcap");
    write_all(&results, &records()[..1]);
    // Replacing keeps the rule too.
    rocketgram_io::atomic::write_atomic(&plain, b"[]").unwrap();
    for path in [&plain, &results] {
        let mode = std::fs::metadata(path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, expected, "{}: {mode:o}", path.display());
    }
}

/// Two runs on one output: the second is refused while the first writes (before, both exited
/// 0 and the last rename won), with a message naming the lock file and the process; once the
/// first is done the path is free again, and a lock left by a killed run is taken over.
#[test]
fn a_second_run_on_the_same_output_is_refused() {
    use rocketgram_io::atomic::OutputLock;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shared.mcap");
    let first = NomogramWriter::create(&out).unwrap();
    let lock = OutputLock::lock_path(&out);
    assert_eq!(lock, dir.path().join("shared.mcap.lock"));
    let e = NomogramWriter::create(&out).unwrap_err();
    assert!(
        matches!(&e, Error::Locked { pid: Some(p), lock: l, .. } if *p == std::process::id() && *l == lock),
        "{e:?}"
    );
    let message = e.to_string();
    assert!(
        message.contains("another rocketgram run")
            && message.contains("shared.mcap.lock")
            && message.contains(&std::process::id().to_string()),
        "{message}"
    );
    first.finish().unwrap();
    assert!(!lock.exists());
    let second = NomogramWriter::create(&out).unwrap();
    drop(second);
    assert!(!lock.exists());

    // A lock whose process is gone (pid above Linux's pid_max).
    if cfg!(target_os = "linux") {
        std::fs::write(&lock, "4194305\n").unwrap();
        let w = NomogramWriter::create(&out).unwrap();
        assert_eq!(
            std::fs::read_to_string(&lock).unwrap().trim(),
            std::process::id().to_string()
        );
        w.finish().unwrap();
    }
    // Just the results file.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    // In a folder that does not exist yet, the lock is taken after the folder is made.
    let nested = dir.path().join("new/folder/out.mcap");
    let w = NomogramWriter::create(&nested).unwrap();
    assert!(OutputLock::lock_path(&nested).exists());
    w.finish().unwrap();
    assert_eq!(
        std::fs::read_dir(nested.parent().unwrap()).unwrap().count(),
        1
    );
}
