//! Catalogue logic on tiny hand-made catalogues, with a test double for the file parsers: a
//! "motor file" here is one line `name;manufacturer;diameter mm;impulse N s;delays;prop kg;total kg`
//! and its curve is a 1 s rectangle of that impulse.

use std::path::Path;

use rocketgram_core::{ImpulseClass, ThrustCurve};

use super::*;
use crate::metadata::DataSource;

fn fake_read(path: &Path) -> Result<MotorFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    let f: Vec<&str> = text.trim().split(';').collect();
    let bad = || Error::parse(path, crate::Location::Line(1), "fake: bad line");
    if f.len() != 7 {
        return Err(bad());
    }
    let num = |s: &str| s.parse::<f64>().map_err(|_| bad());
    let impulse = num(f[3])?;
    Ok(MotorFile {
        path: path.to_owned(),
        format: FileFormat::from_path(path).ok_or_else(bad)?,
        name: f[0].to_owned(),
        manufacturer: f[1].to_owned(),
        diameter_mm: num(f[2])?,
        length_mm: 100.0,
        delays_raw: f[4].to_owned(),
        delays: crate::delays::parse_delays(f[4]),
        propellant_mass_kg: num(f[5])?,
        total_mass_kg: num(f[6])?,
        curve: ThrustCurve::new(&[(0.0, impulse), (1.0, impulse), (1.0, 0.0)])?,
        mass_curve: None,
        header_impulse_ns: None,
        warnings: Vec::new(),
    })
}

fn write(dir: &Path, rel: &str, text: &str) {
    let p = dir.join(rel);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, text).unwrap();
}

const PML: &str = "Public Missiles Ltd";

/// A PML motor G80T with three files (user eng, user rse, cert eng) and metadata, plus an
/// AeroTech G80T, an AeroTech G80-OLD and a file the metadata does not know.
fn tiny_catalog() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        &format!("{PML}/G80_aa01.eng"),
        "G80T;PML;29;150;7;0.05;0.1",
    );
    write(
        d,
        &format!("{PML}/G80_aa02.rse"),
        "G80T;PML;29;100;7;0.06;0.12",
    );
    write(
        d,
        &format!("{PML}/G80_aa03.eng"),
        "G80;PML;29;100;7;0.07;0.14",
    );
    write(d, "AeroTech/G80_bb01.eng", "G80T;AT;29;108;4-7-10;0.05;0.1");
    write(d, "AeroTech/G80_bb02.eng", "G80T;AT;29;120;4-7-10;0.05;0.1");
    write(
        d,
        "AeroTech/G80_bb03.eng",
        "G80-OLD;AT;29;115;4-7-10;0.05;0.1",
    );
    write(d, "AeroTech/H99_cc01.eng", "H99X;AT;38;300;P;0.1;0.2");
    write(d, "AeroTech/notes.txt", "not a motor file");
    let motor = |id: &str, maker: &str, abbrev: &str, des: &str, common: &str, delays: &str| {
        format!(
            r#""{id}": {{"motorId": "{id}", "manufacturer": "{maker}", "manufacturerAbbrev": "{abbrev}",
            "designation": "{des}", "commonName": "{common}", "impulseClass": "G", "diameter": 29.0,
            "length": 124.0, "type": "reload", "avgThrustN": 80.0, "maxThrustN": 100.0,
            "totImpulseNs": 100.0, "burnTimeS": 1.2, "dataFiles": 3, "delays": "{delays}",
            "someNewField": 1}}"#
        )
    };
    write(
        d,
        metadata::MOTORS_FILE,
        &format!(
            r#"{{"motors": {{ {}, {}, {} }} }}"#,
            motor(
                "m1",
                "Public Missiles, Ltd.",
                "PML",
                "G80T",
                "G80",
                "6,10,14"
            ),
            motor("m2", "AeroTech", "AeroTech", "G80T", "G80", "4,7,10"),
            motor("m3", "AeroTech", "AeroTech", "G80-OLD", "G80", "4,7,10")
        ),
    );
    let sim = |sid: &str, mid: &str, fmt: &str, source: &str| {
        format!(r#""{sid}": {{"motorId": "{mid}", "format": "{fmt}", "source": "{source}"}}"#)
    };
    write(
        d,
        metadata::SIMFILES_FILE,
        &format!(
            "{{ {} }}",
            [
                sim("aa01", "m1", "RASP", "user"),
                sim("aa02", "m1", "RockSim", "user"),
                sim("aa03", "m1", "RASP", "cert"),
                sim("bb01", "m2", "RASP", "mfr"),
                sim("bb02", "m2", "RASP", "mfr"),
                sim("bb03", "m3", "RASP", "cert"),
            ]
            .join(",")
        ),
    );
    write(
        d,
        metadata::MANUFACTURERS_FILE,
        r#"{"manufacturers": [{"name": "Public Missiles, Ltd.", "abbrev": "PML"},
            {"name": "AeroTech", "abbrev": "AeroTech"}]}"#,
    );
    dir
}

fn open(dir: &Path) -> Catalog {
    Catalog::open_with(dir, fake_read).unwrap()
}

fn file_name(c: &CatalogCurve) -> &str {
    c.path.file_name().unwrap().to_str().unwrap()
}

#[test]
fn groups_by_motor_id_and_selects_by_source_then_format() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    let stats = cat.stats();
    assert_eq!(
        (stats.motor_files, stats.loaded, stats.rejected_motor_files),
        (7, 7, 0)
    );
    assert_eq!((stats.motors, stats.motors_with_metadata), (4, 3));
    let pml = cat.find_in("G80T", Some("PML")).unwrap();
    assert_eq!(pml.motor_id.as_deref(), Some("m1"));
    assert_eq!(pml.manufacturer, "Public Missiles, Ltd.");
    assert_eq!(pml.folder, PML);
    let order: Vec<&str> = pml.curves().iter().map(file_name).collect();
    // cert first; of the two user files the RockSim one.
    assert_eq!(order, ["G80_aa03.eng", "G80_aa02.rse", "G80_aa01.eng"]);
    assert!(pml.selected().selected && !pml.curves()[1].selected);
    assert_eq!(pml.selected().source, DataSource::Cert);
    // metadata delays win over the file's `7`.
    assert_eq!(pml.delays_raw, "6,10,14");
    // Same source and format: the smaller simfile id.
    let at = cat.find_in("G80T", Some("aerotech")).unwrap();
    let order: Vec<&str> = at.curves().iter().map(file_name).collect();
    assert_eq!(order, ["G80_bb01.eng", "G80_bb02.eng"]);
}

#[test]
fn metadata_impulse_mismatch_is_warned_per_curve() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    let pml = cat.find_in("G80T", Some("PML")).unwrap();
    let warned: Vec<&str> = pml
        .curves()
        .iter()
        .filter(|c| c.warnings().any(|w| w.kind == WarningKind::ImpulseMismatch))
        .map(file_name)
        .collect();
    // 150 vs 100 N s is 50 % off; the 100 N s curves match.
    assert_eq!(warned, ["G80_aa01.eng"]);
    // AeroTech: 108 (8 %) and 120 (20 %).
    let at = cat.find_in("G80T", Some("AeroTech")).unwrap();
    let n: Vec<usize> = at
        .curves()
        .iter()
        .map(|c| c.catalog_warnings.len())
        .collect();
    assert_eq!(n, [0, 1]);
    assert_eq!(
        cat.stats().catalog_warnings,
        [(WarningKind::ImpulseMismatch, 3)] // aa01, bb02, bb03 (115 %)
    );
}

#[test]
fn manufacturer_spellings_all_find_the_motor() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    for name in [
        "Public Missiles Ltd",
        "Public Missiles, Ltd.",
        "pml",
        "PUBLIC MISSILES LTD.",
    ] {
        let found = cat.by_manufacturer(name);
        assert_eq!(found.len(), 1, "{name}");
        assert_eq!(found[0].motor_id.as_deref(), Some("m1"));
    }
    assert_eq!(cat.by_manufacturer("AeroTech").len(), 3);
    assert!(cat.by_manufacturer("Estes").is_empty());
}

#[test]
fn find_rules_and_messages() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    // Designation ignoring `-` and case.
    assert_eq!(cat.find("g80old").unwrap().designation, "G80-OLD");
    // Same designation from two manufacturers: ask for the manufacturer (in words: the
    // command line and Python add their own spelling of it).
    let err = cat.find("G80T").unwrap_err().to_string();
    assert!(err.contains("G80T (Public Missiles, Ltd.)"), "{err}");
    assert!(err.contains("G80T (AeroTech)"), "{err}");
    assert!(
        err.ends_with("; name the manufacturer to choose one"),
        "{err}"
    );
    // Common name G80: all three.
    let err = cat.find("G80").unwrap_err().to_string();
    assert!(
        err.contains("3 motors") && err.contains("G80-OLD (AeroTech)"),
        "{err}"
    );
    // Within AeroTech the common name is still ambiguous between G80T and G80-OLD.
    let err = cat
        .find_in("G80", Some("AeroTech"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("2 motors") && err.contains("full designation"),
        "{err}"
    );
    // Prefix, unique.
    assert_eq!(cat.find("H9").unwrap().designation, "H99X");
    // Nothing: closest names.
    let err = cat.find("H98X").unwrap_err().to_string();
    assert!(
        err.contains("no motor named `H98X`") && err.contains("H99X"),
        "{err}"
    );
    let err = cat.find_in("G80T", Some("Estes")).unwrap_err().to_string();
    assert!(err.contains("no manufacturer `Estes`"), "{err}");
    assert!(cat.find(" - ").is_err());
}

#[test]
fn filters_by_class_and_diameter() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    let g: ImpulseClass = "G".parse().unwrap();
    assert_eq!(cat.by_class(g).len(), 3);
    assert_eq!(cat.by_diameter(38.1).len(), 1); // 1.5 in
    assert_eq!(cat.by_diameter(38.7).len(), 0);
    let f = Filter {
        manufacturer: Some("AT".into()), // the in-file token is no manufacturer name
        ..Filter::default()
    };
    assert!(cat.select(&f).is_empty());
    let f = Filter {
        manufacturer: Some("AeroTech".into()),
        class: Some(g),
        diameter_mm: Some(29.0),
    };
    assert_eq!(cat.select(&f).len(), 2);
}

#[test]
fn file_unknown_to_metadata_stands_on_its_own() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    let h = cat.find("H99X").unwrap();
    assert_eq!(h.motor_id, None);
    assert_eq!(h.manufacturer, "AeroTech"); // via manufacturers.json by folder
    assert_eq!(h.common_name, "H99"); // the file name's part
    assert_eq!(h.impulse_class.to_string(), "H");
    assert_eq!(h.selected().source, DataSource::Unknown);
    assert_eq!(h.delays_raw, "P");
}

#[test]
fn to_motor_takes_masses_from_the_file_and_names_from_metadata() {
    let dir = tiny_catalog();
    let cat = open(dir.path());
    let m = cat.find_in("G80T", Some("PML")).unwrap().to_motor();
    // selected file G80_aa03.eng says in-file name `G80`, 0.07 / 0.14 kg.
    assert_eq!(m.designation, "G80T");
    assert_eq!(m.manufacturer, "Public Missiles, Ltd.");
    assert_eq!((m.propellant_mass_kg, m.loaded_mass_kg), (0.07, 0.14));
    assert!((m.length_m - 0.124).abs() < 1e-12); // metadata length, not the file's 100 mm
    assert_eq!(m.curve.total_impulse_ns(), 100.0);
}

#[test]
fn without_metadata_motors_form_from_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "Acme/X10_01.eng", "X10-T;ACM;24;30;3-5;0.01;0.03");
    write(d, "Acme/X10_02.rse", "x10t;ACM;24;31;3,5;0.01;0.03");
    write(d, "Acme/Y20_03.eng", "Y20;ACM;24;60;0;0.02;0.05");
    write(d, "Other/Y20_04.eng", "Y20;OTH;24;61;0;0.02;0.05");
    let cat = open(d);
    assert_eq!(cat.motors().len(), 3);
    let x = cat.find("X10T").unwrap();
    assert_eq!(x.curves().len(), 2);
    assert_eq!(x.selected().format, FileFormat::RockSim);
    assert_eq!(
        (x.designation.as_str(), x.manufacturer.as_str()),
        ("x10t", "Acme")
    );
    assert_eq!(x.manufacturer_abbrev, "ACM");
    assert_eq!(x.delays_raw, "3,5");
    assert_eq!(x.impulse_class.to_string(), "X"); // the file name's `X10`
    assert_eq!(cat.by_designation("Y20").len(), 2);
    assert_eq!(cat.by_manufacturer("other").len(), 1);
}

#[test]
fn bad_files_are_reported_and_the_rest_loads() {
    let dir = tiny_catalog();
    write(dir.path(), "AeroTech/Z1_dd01.eng", "garbage");
    write(dir.path(), "AeroTech/Z2_dd02.rse", "1;2;3");
    write(dir.path(), metadata::MANUFACTURERS_FILE, "{ not json");
    let cat = open(dir.path());
    let s = cat.stats();
    assert_eq!((s.motor_files, s.loaded, s.rejected_motor_files), (9, 7, 2));
    assert_eq!(s.rejected_metadata_files, 1);
    let mut names: Vec<String> = cat
        .rejected()
        .iter()
        .map(|r| r.path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["Z1_dd01.eng", "Z2_dd02.rse", "manufacturers.json"]);
    let json_err = cat
        .rejected()
        .iter()
        .find(|r| r.path.ends_with(metadata::MANUFACTURERS_FILE))
        .unwrap();
    assert!(matches!(json_err.error, Error::Json { .. }));
    assert_eq!(cat.motors().len(), 4);
}

#[test]
fn no_motor_files_is_no_catalog() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "AeroTech/readme.txt", "x");
    write(dir.path(), metadata::MOTORS_FILE, r#"{"motors": {}}"#);
    let err = Catalog::open_with(dir.path(), fake_read).unwrap_err();
    assert!(
        matches!(&err, Error::NoCatalog { dir: d, chosen_by: None } if d == dir.path()),
        "{err}"
    );
    let msg = err.to_string();
    assert!(msg.contains(&dir.path().display().to_string()), "{msg}");
    // The hint to download one names command-line flags: the command line adds it, not io.
    assert!(!msg.contains("--"), "{msg}");
    let missing = dir.path().join("nope");
    assert!(matches!(
        Catalog::open_with(&missing, fake_read),
        Err(Error::Io { .. })
    ));
}

#[test]
fn locate_order() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    write(r, "a/AeroTech/X_1.eng", "x");
    write(r, "b/AeroTech/X_1.eng", "x");
    write(r, "catalog/AeroTech/X_1.rse", "x");
    std::fs::create_dir_all(r.join("empty")).unwrap();
    let a = Path::new("a");
    let b = std::ffi::OsStr::new("b");
    assert_eq!(locate_catalog(Some(a), Some(b), r).unwrap(), r.join("a"));
    assert_eq!(locate_catalog(None, Some(b), r).unwrap(), r.join("b"));
    assert_eq!(
        locate_catalog(None, Some(std::ffi::OsStr::new("")), r).unwrap(),
        r.join("catalog")
    );
    assert_eq!(locate_catalog(None, None, r).unwrap(), r.join("catalog"));
    // A given folder is used or is an error, never replaced by the default.
    let err = locate_catalog(Some(Path::new("missing")), None, r).unwrap_err();
    assert!(
        matches!(&err, Error::Io { path, source } if path == &r.join("missing")
            && source.kind() == std::io::ErrorKind::NotFound),
        "{err}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("missing") && msg.contains("no such catalogue folder (the folder given)"),
        "{msg}"
    );
    let err = locate_catalog(None, Some(std::ffi::OsStr::new("empty")), r).unwrap_err();
    assert!(matches!(
        err,
        Error::NoCatalog {
            chosen_by: Some(CatalogChoice::Environment),
            ..
        }
    ));
    assert!(err.to_string().contains("ROCKETGRAM_CATALOG"), "{err}");
    let err = locate_catalog(None, None, &r.join("empty")).unwrap_err();
    assert!(matches!(
        err,
        Error::NoCatalog {
            chosen_by: Some(CatalogChoice::Default),
            ..
        }
    ));
    assert!(err.to_string().contains("the default"), "{err}");
}
