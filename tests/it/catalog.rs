//! The catalogue on the real ThrustCurve.org download: counts against `catalog-survey.md`,
//! grouping and selection against the metadata JSON read independently here, lookups, the
//! fallback without metadata, error paths, and the `rocketgram catalog` commands in-process.

// Helpers outside #[test] functions unwrap too: a failure is a test failure.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::OnceLock;

use clap::Parser;
use rocketgram_cli::{Cli, run};
use rocketgram_core::ImpulseClass;
use rocketgram_io::catalog::{Catalog, locate_catalog};
use rocketgram_io::lookup::{Hint, LookupError, MatchedBy};
use rocketgram_io::metadata::DataSource;
use rocketgram_io::{Error, FileFormat, WarningKind};
use serde_json::Value;

use crate::shared_catalog;

fn catalog() -> &'static Catalog {
    static CATALOG: OnceLock<Catalog> = OnceLock::new();
    CATALOG.get_or_init(|| Catalog::open(&shared_catalog()).expect("the shared catalogue loads"))
}

fn json(name: &str) -> Value {
    let text = std::fs::read_to_string(shared_catalog().join(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// simfile id -> (motor id, source, format), straight from `simfile_to_motor.json`.
fn simfiles() -> BTreeMap<String, (String, String, String)> {
    json("simfile_to_motor.json")
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| {
            let s = |f: &str| v[f].as_str().unwrap().to_owned();
            (k.clone(), (s("motorId"), s("source"), s("format")))
        })
        .collect()
}

/// Metadata of the motors that have at least one file in the catalogue.
fn motors_with_files() -> Vec<Value> {
    let sims = simfiles();
    let mut ids: Vec<&String> = Vec::new();
    for folder in std::fs::read_dir(shared_catalog()).unwrap().flatten() {
        if !folder.path().is_dir() {
            continue;
        }
        for f in std::fs::read_dir(folder.path()).unwrap().flatten() {
            let name = f.file_name().to_string_lossy().into_owned();
            let sid = name.rsplit_once('_').unwrap().1.split('.').next().unwrap();
            ids.push(&sims[sid].0);
        }
    }
    ids.sort();
    ids.dedup();
    let meta = json("motors_metadata.json");
    ids.iter()
        .map(|id| meta["motors"][id.as_str()].clone())
        .collect()
}

/// The class a ThrustCurve common name starts with (`1/2A3` -> 1/2A, `J350` -> J).
fn class_of_common_name(name: &str) -> ImpulseClass {
    for f in ["1/8A", "1/4A", "1/2A"] {
        if name.starts_with(f) {
            return f.parse().unwrap();
        }
    }
    name[..1].parse().unwrap()
}

fn cli(args: &[&str]) -> (anyhow::Result<ExitCode>, String) {
    let dir = shared_catalog();
    let mut argv = vec!["rocketgram", "--catalog", dir.to_str().unwrap()];
    argv.extend_from_slice(args);
    let mut out = Vec::new();
    let r = run(Cli::parse_from(argv), &mut out);
    (r, String::from_utf8(out).unwrap())
}

#[test]
fn whole_catalogue_counts_match_the_survey() {
    let cat = catalog();
    let s = cat.stats();
    // catalog-survey.md §1: 1035 .eng + 913 .rse, 1075 motors, every file a valid motor file.
    assert_eq!(s.motor_files, 1948);
    assert_eq!(s.loaded + s.rejected_motor_files, s.motor_files);
    assert_eq!(s.rejected_motor_files, 0, "{:?}", cat.rejected().first());
    assert_eq!(s.rejected_metadata_files, 0);
    assert_eq!(s.motors, 1075);
    assert_eq!(s.motors_with_metadata, 1075);
    let formats = |f: FileFormat| {
        cat.motors()
            .iter()
            .flat_map(rocketgram_io::catalog::CatalogMotor::curves)
            .filter(|c| c.format == f)
            .count()
    };
    assert_eq!(
        (formats(FileFormat::Rasp), formats(FileFormat::RockSim)),
        (1035, 913)
    );
    for (folder, files, motors) in [
        ("AeroTech", 601, 307),
        ("Cesaroni Technology", 558, 296),
        ("Gorilla Rocket Motors", 45, 45),
        ("Public Missiles Ltd", 3, 3),
        ("RATT Works", 9, 9),
        ("Southern Cross Rocketry", 3, 3),
    ] {
        let of: Vec<_> = cat.motors().iter().filter(|m| m.folder == folder).collect();
        let curves: usize = of.iter().map(|m| m.curves().len()).sum();
        assert_eq!((curves, of.len()), (files, motors), "{folder}");
    }
    // Files per motor (survey §1): 264 x 1, 757 x 2, 46 x 3, 8 x 4.
    let mut per_motor = BTreeMap::new();
    for m in cat.motors() {
        *per_motor.entry(m.curves().len()).or_insert(0) += 1;
    }
    assert_eq!(
        per_motor,
        BTreeMap::from([(1, 264), (2, 757), (3, 46), (4, 8)])
    );
}

#[test]
fn every_motor_matches_its_metadata_and_selection_follows_the_rule() {
    let sims = simfiles();
    let meta = json("motors_metadata.json");
    let rank = |source: &str, format: &str| {
        let s = ["cert", "mfr", "user"]
            .iter()
            .position(|x| *x == source)
            .unwrap_or(3);
        (s, usize::from(format != "RockSim"))
    };
    for m in catalog().motors() {
        let id = m.motor_id.as_deref().unwrap();
        let md = &meta["motors"][id];
        assert_eq!(m.designation, md["designation"].as_str().unwrap());
        assert_eq!(m.manufacturer, md["manufacturer"].as_str().unwrap());
        assert_eq!(m.common_name, md["commonName"].as_str().unwrap());
        assert_eq!(
            m.impulse_class,
            class_of_common_name(&m.common_name),
            "{id}"
        );
        assert_eq!(m.diameter_mm, md["diameter"].as_f64().unwrap());
        for c in m.curves() {
            assert_eq!(sims[c.simfile_id.as_deref().unwrap()].0, id);
        }
        // The expected selection, computed here from simfile_to_motor.json alone.
        let expected = m
            .curves()
            .iter()
            .map(|c| {
                let sid = c.simfile_id.clone().unwrap();
                let (_, source, format) = &sims[&sid];
                (rank(source, format), sid)
            })
            .min()
            .unwrap()
            .1;
        assert_eq!(m.selected().simfile_id.as_deref(), Some(expected.as_str()));
        assert_eq!(m.curves().iter().filter(|c| c.selected).count(), 1);
    }
}

#[test]
fn j350w_two_curves_the_user_rocksim_one_selected() {
    let cat = catalog();
    let m = cat.find("J350W").unwrap();
    assert_eq!(m.motor_id.as_deref(), Some("5f4294d2000231000000010d")); // survey §6
    let files: Vec<String> = m
        .curves()
        .iter()
        .map(|c| c.path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // Both files are `user` data in simfile_to_motor.json, so the RockSim one wins.
    let sims = simfiles();
    assert_eq!(sims["5f4294d20002e900000003c0"].1, "user");
    assert_eq!(sims["5f4294d20002e900000002a9"].1, "user");
    assert_eq!(
        files,
        [
            "J350_5f4294d20002e900000003c0.rse",
            "J350_5f4294d20002e900000002a9.eng"
        ]
    );
    assert_eq!(m.selected().source, DataSource::User);
    // Metadata delays `4,6,8,10,12,14`.
    assert_eq!(m.delays_raw, "4,6,8,10,12,14");
    assert_eq!(m.delays.seconds, [4.0, 6.0, 8.0, 10.0, 12.0, 14.0]);
    // Derived values of the selected curve vs its own header (Itot 649.559, burn-time 1.5,
    // peakThrust 845.603) and the core motor: masses from the header (propWt 375 g, initWt 665 g).
    let c = m.selected();
    assert!(
        (c.total_impulse_ns - 649.559).abs() < 0.01,
        "{}",
        c.total_impulse_ns
    );
    assert!((c.burn_time_s - 1.5).abs() < 1e-9);
    assert!((c.peak_thrust_n - 845.603).abs() < 1e-3);
    assert!((c.average_thrust_n - 649.559 / 1.5).abs() < 0.01);
    assert_eq!(c.impulse_class.to_string(), "J");
    let motor = m.to_motor();
    assert_eq!(
        (motor.designation.as_str(), motor.manufacturer.as_str()),
        ("J350W", "AeroTech")
    );
    assert!((motor.propellant_mass_kg - 0.375).abs() < 1e-9);
    assert!((motor.loaded_mass_kg - 0.665).abs() < 1e-9);
    assert!(motor.mass_curve.is_some());
    assert_eq!(motor.validate(), Ok(()));
}

#[test]
fn lookups_by_name_class_diameter_and_manufacturer() {
    let cat = catalog();
    let with_files = motors_with_files();
    assert_eq!(with_files.len(), 1075);
    assert_eq!(cat.find("j350w-old").unwrap().designation, "J350W-OLD");
    // Common name J350: every motor the metadata calls so.
    let j350: Vec<String> = with_files
        .iter()
        .filter(|m| m["commonName"] == "J350")
        .map(|m| {
            format!(
                "{} ({})",
                m["designation"].as_str().unwrap(),
                m["manufacturer"].as_str().unwrap()
            )
        })
        .collect();
    assert!(j350.len() >= 3, "{j350:?}");
    assert_eq!(cat.by_common_name("J350").len(), j350.len());
    let err = cat.find("J350").unwrap_err();
    let Error::MotorLookup(LookupError::Ambiguous {
        matched_by,
        candidates,
        hint,
        ..
    }) = &err
    else {
        panic!("{err:?}")
    };
    assert_eq!(*matched_by, MatchedBy::CommonName);
    assert_eq!(candidates.len(), j350.len());
    assert_eq!(*hint, Hint::FullDesignationOrManufacturer);
    let msg = err.to_string();
    for name in &j350 {
        assert!(msg.contains(name.as_str()), "{name} missing in: {msg}");
    }
    // io names no command-line flag; the command line adds it (`rocketgram_cli::hint`).
    assert!(
        msg.ends_with("give the full designation, or name the manufacturer") && !msg.contains("--"),
        "{msg}"
    );
    assert_eq!(rocketgram_cli::hint(&err), Some(" (--manufacturer NAME)"));
    // Same designation from four manufacturers: --manufacturer chooses.
    let c6 = with_files
        .iter()
        .filter(|m| m["designation"] == "C6")
        .count();
    assert_eq!(cat.by_designation("C6").len(), c6);
    assert!(c6 > 1);
    let err = cat.find("C6").unwrap_err();
    assert!(
        matches!(&err, Error::MotorLookup(LookupError::Ambiguous { hint: Hint::NameManufacturer,
            candidates, .. }) if candidates.len() == c6),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .ends_with("name the manufacturer to choose one"),
        "{err}"
    );
    assert_eq!(
        cat.find_in("C6", Some("estes")).unwrap().manufacturer,
        "Estes Industries"
    );
    // Nothing: the closest names.
    let msg = cat.find("J350X").unwrap_err().to_string();
    assert!(
        msg.contains("no motor named `J350X`") && msg.contains("J350W"),
        "{msg}"
    );
    // Class and diameter, counted from the metadata.
    let j: ImpulseClass = "J".parse().unwrap();
    let expected_j = with_files
        .iter()
        .filter(|m| class_of_common_name(m["commonName"].as_str().unwrap()) == j)
        .count();
    assert_eq!(cat.by_class(j).len(), expected_j);
    let half_a: ImpulseClass = "1/2A".parse().unwrap();
    let expected_half_a = with_files
        .iter()
        .filter(|m| m["commonName"].as_str().unwrap().starts_with("1/2A"))
        .count();
    assert!(expected_half_a > 0);
    assert_eq!(cat.by_class(half_a).len(), expected_half_a);
    let d38 = with_files
        .iter()
        .filter(|m| (m["diameter"].as_f64().unwrap() - 38.0).abs() <= 0.6)
        .count();
    assert_eq!(cat.by_diameter(38.0).len(), d38);
    assert_eq!(cat.by_diameter(38.1).len(), d38);
    // Folder names and metadata names both find the motors (survey §1).
    for name in ["Public Missiles Ltd", "Public Missiles, Ltd.", "PML"] {
        assert_eq!(cat.by_manufacturer(name).len(), 3, "{name}");
    }
    for name in ["RATT Works", "R.A.T.T. Works", "ratt"] {
        assert_eq!(cat.by_manufacturer(name).len(), 9, "{name}");
    }
    assert_eq!(cat.by_manufacturer("aerotech").len(), 307);
    assert!(
        cat.by_manufacturer("RATT Works")
            .iter()
            .all(|m| m.manufacturer == "R.A.T.T. Works")
    );
}

#[test]
fn metadata_impulse_mismatches_are_warned() {
    let cat = catalog();
    let meta = json("motors_metadata.json");
    let mut expected = 0;
    let mut warned = 0;
    for m in cat.motors() {
        let tot = meta["motors"][m.motor_id.as_deref().unwrap()]["totImpulseNs"]
            .as_f64()
            .unwrap();
        for c in m.curves() {
            let off = (c.file.curve.total_impulse_ns() / tot - 1.0).abs() > 0.10;
            let has = c
                .catalog_warnings
                .iter()
                .any(|w| w.kind == WarningKind::ImpulseMismatch);
            assert_eq!(off, has, "{}", c.path.display());
            expected += usize::from(off);
            warned += usize::from(has);
        }
    }
    // Survey §4: |ΔI| > 10 % vs metadata in 39 .eng and 28 .rse curves.
    assert_eq!(expected, 39 + 28);
    assert_eq!(
        cat.stats().catalog_warnings,
        [(WarningKind::ImpulseMismatch, warned)]
    );
    // RATT Works K600: 613.6 N s in the file vs 2170 N s in the metadata.
    let k600 = cat.find_in("K600", Some("RATT")).unwrap();
    let c = k600.selected();
    assert!(
        c.path
            .ends_with("RATT Works/K600_692f10f500b9e000020f7816.eng")
    );
    let w = &c.catalog_warnings[0];
    assert!(w.message.contains("2170"), "{}", w.message);
}

fn copy(from: &Path, to: &Path, rel: &str) {
    let dest = to.join(rel);
    std::fs::create_dir_all(dest.parent().unwrap()).unwrap();
    std::fs::copy(from.join(rel), dest).unwrap();
}

#[test]
fn without_metadata_motors_form_from_the_files() {
    let shared = shared_catalog();
    let tmp = tempfile::tempdir().unwrap();
    for f in [
        "AeroTech/J350_5f4294d20002e900000002a7.eng",
        "AeroTech/J350_5f4294d20002e900000002a9.eng",
        "AeroTech/J350_5f4294d20002e900000003b7.rse",
        "AeroTech/J350_5f4294d20002e900000003c0.rse",
    ] {
        copy(&shared, tmp.path(), f);
    }
    for f in std::fs::read_dir(shared.join("Public Missiles Ltd"))
        .unwrap()
        .flatten()
    {
        copy(
            &shared,
            tmp.path(),
            &format!("Public Missiles Ltd/{}", f.file_name().to_string_lossy()),
        );
    }
    let cat = Catalog::open(tmp.path()).unwrap();
    assert_eq!(cat.stats().motors_with_metadata, 0);
    // Survey §6: the J350W-OLD files say `J350W` inside, the J350W files `J350W-L`.
    let old = cat.find("J350W").unwrap();
    let new = cat.find("J350W-L").unwrap();
    for (m, ids) in [(old, ["2a7", "3b7"]), (new, ["2a9", "3c0"])] {
        assert_eq!(m.motor_id, None);
        assert_eq!(m.manufacturer, "AeroTech");
        assert_eq!(m.common_name, "J350"); // from the file names
        assert_eq!(m.impulse_class.to_string(), "J");
        let mut got: Vec<String> = m
            .curves()
            .iter()
            .map(|c| c.simfile_id.clone().unwrap()[21..].to_owned())
            .collect();
        got.sort();
        assert_eq!(got, ids);
        assert_eq!(m.selected().format, FileFormat::RockSim);
        assert_eq!(m.selected().source, DataSource::Unknown);
    }
    // J350W-L.rse says delays="14" (survey §6); without metadata the selected file's delays.
    assert_eq!(new.delays_raw, "14");
    let pml = cat.by_manufacturer("Public Missiles Ltd");
    assert_eq!(pml.len(), 3);
    assert!(pml.iter().all(|m| m.manufacturer == "Public Missiles Ltd"));
    assert_eq!(cat.motors().len(), 5);
}

#[test]
fn corrupt_files_are_reported_and_the_rest_loads() {
    let shared = shared_catalog();
    let tmp = tempfile::tempdir().unwrap();
    copy(
        &shared,
        tmp.path(),
        "AeroTech/J350_5f4294d20002e900000003c0.rse",
    );
    copy(
        &shared,
        tmp.path(),
        "AeroTech/J350_5f4294d20002e900000002a9.eng",
    );
    copy(
        &shared,
        tmp.path(),
        "RATT Works/K600_692f10f500b9e000020f7816.eng",
    );
    let bad_eng = tmp.path().join("AeroTech/X1_00000000000000000000000a.eng");
    let bad_rse = tmp.path().join("AeroTech/X2_00000000000000000000000b.rse");
    std::fs::write(&bad_eng, "X1 38 100 P 0.1 0.2 AT\n0.5 not-a-number\n").unwrap();
    std::fs::write(&bad_rse, "<engine-database><engine-list><engine").unwrap();
    let cat = Catalog::open(tmp.path()).unwrap();
    let s = cat.stats();
    assert_eq!((s.motor_files, s.loaded, s.rejected_motor_files), (5, 3, 2));
    let mut rejected: Vec<&PathBuf> = cat.rejected().iter().map(|r| &r.path).collect();
    rejected.sort();
    assert_eq!(rejected, [&bad_eng, &bad_rse]);
    for r in cat.rejected() {
        assert!(matches!(r.error, Error::Parse { .. }), "{}", r.error);
        assert!(
            r.error.to_string().contains(&*r.path.to_string_lossy()),
            "{}",
            r.error
        );
    }
    assert_eq!(cat.motors().len(), 2);
}

#[test]
fn empty_folder_is_no_catalog_and_locate_prefers_the_option() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("AeroTech")).unwrap();
    let err = Catalog::open(tmp.path()).unwrap_err();
    assert!(matches!(err, Error::NoCatalog { .. }));
    let msg = err.to_string();
    assert!(msg.contains(&*tmp.path().to_string_lossy()), "{msg}");
    assert!(!msg.contains("rocketgram catalog fetch"), "{msg}");
    // The command line says how to get a catalogue.
    let line = rocketgram_cli::error_line(&anyhow::Error::from(err));
    assert!(
        line.contains("rocketgram catalog fetch --manufacturer AeroTech --dest catalog/"),
        "{line}"
    );
    let shared = shared_catalog();
    let env = shared.as_os_str();
    assert_eq!(locate_catalog(None, Some(env), tmp.path()).unwrap(), shared);
    assert_eq!(
        locate_catalog(Some(&shared), Some("nowhere".as_ref()), tmp.path()).unwrap(),
        shared
    );
    let err = locate_catalog(Some(tmp.path()), Some(env), tmp.path()).unwrap_err();
    assert!(matches!(err, Error::NoCatalog { .. }), "{err}");
}

#[test]
fn cli_list_filters_and_json() {
    let (r, text) = cli(&[
        "catalog",
        "list",
        "--manufacturer",
        "AeroTech",
        "--class",
        "J",
        "--diameter",
        "38",
        "--json",
    ]);
    assert_eq!(r.unwrap(), ExitCode::SUCCESS);
    let rows: Vec<Value> = serde_json::from_str(&text).unwrap();
    let expected = motors_with_files()
        .iter()
        .filter(|m| {
            m["manufacturer"] == "AeroTech"
                && class_of_common_name(m["commonName"].as_str().unwrap()).to_string() == "J"
                && (m["diameter"].as_f64().unwrap() - 38.0).abs() <= 0.6
        })
        .count();
    assert_eq!(rows.len(), expected);
    assert!(rows.iter().any(|r| r["designation"] == "J350W"));
    for row in &rows {
        assert_eq!(row["manufacturer"], "AeroTech");
        assert_eq!(row["class"], "J");
        assert!((row["diameter_mm"].as_f64().unwrap() - 38.0).abs() <= 0.6);
        for field in ["total_impulse_ns", "average_thrust_n", "burn_time_s"] {
            assert!(row[field].as_f64().unwrap() > 0.0, "{field}");
        }
        assert!(row["curves"].as_u64().unwrap() >= 1);
    }
    // 1.5 in = 38.1 mm is the same mount; the table has a header, one line per motor, a footer.
    let (r, table) = cli(&[
        "catalog",
        "list",
        "--manufacturer",
        "aerotech",
        "--class",
        "j",
        "--diameter",
        "1.5in",
    ]);
    assert_eq!(r.unwrap(), ExitCode::SUCCESS);
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[0].starts_with("designation"));
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("J350W ") && l.contains("4,6,8,10,12,14"))
    );
    assert!(table.contains(&format!("{expected} motors")), "{table}");
    assert_eq!(lines.len(), expected + 3); // header, rows, footer, tolerance line
    // A bad unit is a clap error naming the units.
    let err = Cli::try_parse_from(["rocketgram", "catalog", "list", "--diameter", "38furlongs"])
        .unwrap_err();
    assert!(err.to_string().contains("unknown length unit"), "{err}");
    let (r, _) = cli(&["catalog", "list", "--manufacturer", "Acme"]);
    assert!(
        r.unwrap_err()
            .to_string()
            .contains("no manufacturer `Acme`")
    );
}

#[test]
fn cli_show_and_check() {
    let (r, text) = cli(&["catalog", "show", "J350W"]);
    assert_eq!(r.unwrap(), ExitCode::SUCCESS);
    assert!(text.contains("J350_5f4294d20002e900000002a9.eng"), "{text}");
    let selected = text
        .lines()
        .find(|l| l.trim_start().starts_with('*'))
        .unwrap();
    assert!(
        selected.contains("J350_5f4294d20002e900000003c0.rse"),
        "{selected}"
    );
    assert!(text.contains("4,6,8,10,12,14"), "{text}");
    assert!(text.contains("5f4294d2000231000000010d"));

    let (r, text) = cli(&["catalog", "show", "j350w", "--json"]);
    assert_eq!(r.unwrap(), ExitCode::SUCCESS);
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["designation"], "J350W");
    assert_eq!(v["manufacturer"], "AeroTech");
    assert_eq!(v["curves"].as_array().unwrap().len(), 2);
    assert_eq!(v["curves"][0]["selected"], true);
    assert_eq!(v["curves"][0]["simfile_id"], "5f4294d20002e900000003c0");
    assert_eq!(v["curves"][0]["source"], "user");
    assert_eq!(v["delays"]["seconds"].as_array().unwrap().len(), 6);

    let (r, _) = cli(&["catalog", "show", "J350"]);
    let msg = format!("{:#}", r.unwrap_err());
    assert!(
        msg.contains("J350W-OLD (AeroTech)") && msg.contains("J350W (AeroTech)"),
        "{msg}"
    );

    let (r, text) = cli(&["catalog", "check"]);
    assert_eq!(r.unwrap(), ExitCode::SUCCESS, "{text}");
    assert!(text.contains("motor files found   1948"), "{text}");
    assert!(text.contains("rejected            0"), "{text}");
    assert!(text.contains("motors              1075"), "{text}");
    assert!(text.contains("ImpulseMismatch"), "{text}");
}

#[test]
fn cli_check_fails_on_a_rejected_file() {
    let shared = shared_catalog();
    let tmp = tempfile::tempdir().unwrap();
    copy(
        &shared,
        tmp.path(),
        "AeroTech/J350_5f4294d20002e900000003c0.rse",
    );
    let bad = tmp.path().join("AeroTech/bad.eng");
    std::fs::write(&bad, "nothing here").unwrap();
    let mut out = Vec::new();
    let cli = Cli::parse_from([
        "rocketgram",
        "--catalog",
        tmp.path().to_str().unwrap(),
        "catalog",
        "check",
    ]);
    let code = run(cli, &mut out).unwrap();
    assert_eq!(code, ExitCode::FAILURE);
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("rejected            1"), "{text}");
    assert!(text.contains(&*bad.to_string_lossy()), "{text}");
}

/// Issue 14, item 7: links below a catalogue folder are not followed (ten `lN -> .` links once
/// made `catalog check` run for minutes, `self -> .` plus `up -> ..` counted one file as 54
/// curves), motor-named entries that are not regular files are skipped with a reason (a FIFO
/// blocked the load forever, a link to `/dev/zero` read until memory ran out), and a motor file
/// larger than `MAX_MOTOR_FILE_BYTES` is refused after reading one byte more than that.
#[cfg(unix)]
#[test]
fn non_regular_files_and_links_are_skipped_and_large_files_capped() {
    use rocketgram_io::SkipReason;
    use rocketgram_io::motor_file::{MAX_MOTOR_FILE_BYTES, read_motor_file};
    use std::os::unix::fs::symlink;
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("cat");
    let test = root.join("Test");
    std::fs::create_dir_all(&test).unwrap();
    std::fs::copy(crate::fixture("eng_basic.eng"), test.join("C7.eng")).unwrap();
    symlink(".", test.join("self")).unwrap();
    symlink("..", test.join("up")).unwrap();
    for n in 0..10 {
        symlink(".", root.join(format!("l{n}"))).unwrap();
    }
    symlink("/dev/zero", test.join("zero.eng")).unwrap();
    symlink("C7.eng", test.join("again.eng")).unwrap();
    let fifo = test.join("x.eng");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let big = test.join("big.eng");
    let mut text = std::fs::read(crate::fixture("eng_basic.eng")).unwrap();
    text.resize(MAX_MOTOR_FILE_BYTES as usize + 1, b'\n');
    std::fs::write(&big, &text).unwrap();

    // In a thread, so a walk that blocks fails the test instead of hanging it.
    let (tx, rx) = std::sync::mpsc::channel();
    let dir = root.clone();
    std::thread::spawn(move || tx.send(Catalog::open(&dir)).unwrap());
    let cat = rx
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("the catalogue loads within a minute")
        .unwrap();
    let curves: usize = cat.motors().iter().map(|m| m.curves().len()).sum();
    assert_eq!((cat.motors().len(), curves), (1, 1));
    let stats = cat.stats();
    assert_eq!((stats.motor_files, stats.loaded), (2, 1), "{stats:?}");

    let mut rejected: Vec<(String, String)> = cat
        .rejected()
        .iter()
        .map(|r| {
            let name = r.path.strip_prefix(&root).unwrap().display().to_string();
            let why = match &r.error {
                Error::Skipped {
                    reason: SkipReason::Link,
                    ..
                } => "link".to_owned(),
                Error::Skipped {
                    reason: SkipReason::NotRegular(what),
                    ..
                } => (*what).to_owned(),
                Error::TooLarge { limit, .. } => format!("larger than {limit}"),
                e => format!("{e:?}"),
            };
            (name, why)
        })
        .collect();
    rejected.sort();
    let mut expected: Vec<(String, String)> = (0..10)
        .map(|n| (format!("l{n}"), "link".to_owned()))
        .chain(
            [
                ("Test/again.eng", "link".to_owned()),
                (
                    "Test/big.eng",
                    format!("larger than {MAX_MOTOR_FILE_BYTES}"),
                ),
                ("Test/self", "link".to_owned()),
                ("Test/up", "link".to_owned()),
                ("Test/x.eng", "a FIFO".to_owned()),
                ("Test/zero.eng", "link".to_owned()),
            ]
            .map(|(a, b)| (a.to_owned(), b)),
        )
        .collect();
    expected.sort();
    assert_eq!(rejected, expected);
    let message = cat
        .rejected()
        .iter()
        .find(|r| r.path == fifo)
        .unwrap()
        .error
        .to_string();
    assert!(
        message.contains("x.eng") && message.contains("a FIFO, not a regular file"),
        "{message}"
    );

    // Read directly, a link is followed to what it names: a device or a FIFO is refused
    // without reading (or opening) it.
    for (path, what) in [(test.join("zero.eng"), "a device"), (fifo, "a FIFO")] {
        let e = read_motor_file(&path).unwrap_err();
        assert!(
            matches!(e, Error::Skipped { reason: SkipReason::NotRegular(w), .. } if w == what),
            "{e:?}"
        );
    }
    assert_eq!(read_motor_file(&test.join("again.eng")).unwrap().name, "C7");

    // `catalog check` counts what it lists: one rejected motor file (big.eng), fifteen entries
    // skipped, every one of them named, and exit status 1.
    assert_eq!((stats.rejected_motor_files, stats.skipped_entries), (1, 15));
    let mut out = Vec::new();
    let cli = Cli::parse_from([
        "rocketgram",
        "--catalog",
        root.to_str().unwrap(),
        "catalog",
        "check",
    ]);
    assert_eq!(run(cli, &mut out).unwrap(), ExitCode::FAILURE);
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("rejected            1\n"), "{text}");
    assert!(text.contains("skipped             15 (links"), "{text}");
    for (name, _) in &expected {
        assert!(
            text.contains(&*root.join(name).to_string_lossy()),
            "{name}: {text}"
        );
    }
}
