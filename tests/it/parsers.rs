//! The RASP `.eng` and RockSim `.rse` parsers: one test per quirk of the catalogue survey
//! (`shared/docs/catalog-survey.md`) on hand-written fixtures, every rejection with its message,
//! and the whole real catalogue with cross-checks against the files' own headers and twins.
#![allow(clippy::unwrap_used)] // test helpers: a panic is the failure report

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use rocketgram_io::eng::{parse_eng, parse_eng_entries};
use rocketgram_io::rse::parse_rse;
use rocketgram_io::{Error, FileFormat, Location, MotorFile, WarningKind, read_motor_file};

use crate::{fixture, shared_catalog};

fn read(name: &str) -> MotorFile {
    read_motor_file(&fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn points(m: &MotorFile) -> Vec<(f64, f64)> {
    let c = &m.curve;
    c.times_s()
        .iter()
        .copied()
        .zip(c.thrusts_n().iter().copied())
        .collect()
}

fn kinds(m: &MotorFile) -> Vec<WarningKind> {
    m.warnings.iter().map(|w| w.kind).collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + b.abs())
}

/// The points of `eng_basic.eng` and its variants, (0,0) included; impulse 7 N s by hand.
const BASIC: [(f64, f64); 4] = [(0.0, 0.0), (0.1, 10.0), (0.5, 10.0), (1.0, 0.0)];
const BASIC_IMPULSE: f64 = 0.5 * 0.1 * 10.0 + 0.4 * 10.0 + 0.5 * 0.5 * 10.0;

fn assert_basic(m: &MotorFile) {
    assert_eq!(points(m), BASIC);
    assert!(close(m.curve.total_impulse_ns(), BASIC_IMPULSE));
    assert_eq!(m.name, "C7");
    assert_eq!(m.manufacturer, "Test");
    assert_eq!((m.diameter_mm, m.length_mm), (18.0, 70.0));
    assert_eq!((m.propellant_mass_kg, m.total_mass_kg), (0.0035, 0.015));
    assert_eq!(m.delays_raw, "3-5-7");
    assert_eq!(m.delays.seconds, [3.0, 5.0, 7.0]);
    assert!(!m.delays.plugged);
    assert_eq!(m.mass_curve, None);
    assert_eq!(m.header_impulse_ns, None);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

// ---- RASP quirks ----

#[test]
fn eng_comments_before_header_and_implicit_start() {
    let m = read("eng_basic.eng");
    assert_eq!(m.format, FileFormat::Rasp);
    assert_eq!(m.path, fixture("eng_basic.eng"));
    assert_basic(&m);
}

#[test]
fn eng_crlf_and_no_final_newline() {
    let bytes = std::fs::read(fixture("eng_crlf_no_final_newline.eng")).unwrap();
    assert!(bytes.windows(2).any(|w| w == b"\r\n") && !bytes.ends_with(b"\n"));
    assert_basic(&read("eng_crlf_no_final_newline.eng"));
    // Bare CR (old Mac) and a final newline give the same entry too.
    let lf = std::fs::read_to_string(fixture("eng_basic.eng")).unwrap();
    let p = Path::new("x.eng");
    assert_basic(&parse_eng(&lf.replace('\n', "\r"), p).unwrap());
    assert_basic(&parse_eng(lf.trim_end(), p).unwrap());
}

#[test]
fn eng_trailing_comment_lines_and_inline_comment() {
    assert_basic(&read("eng_trailing_comments.eng"));
}

#[test]
fn eng_blank_lines() {
    assert_basic(&read("eng_blank_lines.eng"));
}

#[test]
fn eng_tabs_and_indented_header() {
    assert_basic(&read("eng_tabs_indented.eng"));
}

#[test]
fn eng_non_integer_header_dimensions() {
    let m = read("eng_decimal_header.eng");
    assert_eq!((m.diameter_mm, m.length_mm), (28.4, 205.7));
    assert_eq!(m.total_mass_kg, 0.20600000000000002);
    assert_eq!(m.delays.seconds, [7.0]);
    assert_eq!(points(&m), BASIC);
}

#[test]
fn eng_first_point_at_zero_with_thrust() {
    let m = read("eng_t0_thrust.eng");
    assert_eq!(points(&m), [(0.0, 4.0), (0.5, 8.0), (1.0, 0.0)]);
    assert!(close(
        m.curve.total_impulse_ns(),
        0.5 * 12.0 * 0.5 + 0.5 * 8.0 * 0.5
    ));
    assert!(m.delays.plugged && m.delays.seconds.is_empty(), "single 0");
}

#[test]
fn eng_vertical_steps() {
    let m = read("eng_vertical_steps.eng");
    assert_eq!(
        points(&m),
        [
            (0.0, 0.0),
            (0.0, 20.0),
            (0.5, 20.0),
            (0.5, 10.0),
            (1.0, 10.0),
            (1.0, 0.0)
        ]
    );
    assert!(close(m.curve.total_impulse_ns(), 20.0 * 0.5 + 10.0 * 0.5));
    assert!(m.delays.plugged);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn eng_final_thrust_not_zero() {
    let m = read("eng_final_thrust.eng");
    assert_eq!(points(&m), [(0.0, 0.0), (0.5, 10.0), (1.0, 10.0)]);
    assert!(close(m.curve.total_impulse_ns(), 2.5 + 5.0));
    assert_eq!(kinds(&m), [WarningKind::FinalThrustNotZero]);
}

#[test]
fn eng_number_forms() {
    let m = read("eng_number_forms.eng");
    assert_eq!(m.diameter_mm, 24.0);
    assert_eq!((m.propellant_mass_kg, m.total_mass_kg), (0.0052, 0.05));
    let t1 = 0.009_800_000_000_000_001;
    assert_eq!(points(&m), [(0.0, 0.0), (t1, 38.0), (1.0, 0.5), (2.0, 0.0)]);
    assert!(m.curve.thrusts_n()[3].is_sign_positive(), "-0. becomes 0");
    let by_hand = 0.5 * t1 * 38.0 + 0.5 * (38.0 + 0.5) * (1.0 - t1) + 0.5 * 0.5;
    assert!(close(m.curve.total_impulse_ns(), by_hand));
    assert!(m.delays.plugged, "100 is the plugged sentinel");
}

#[test]
fn eng_decreasing_times_are_sorted() {
    let m = read("eng_reordered.eng");
    assert_eq!(points(&m), BASIC);
    assert_eq!(kinds(&m), [WarningKind::PointsReordered]);
}

#[test]
fn eng_several_entries() {
    let path = fixture("eng_two_entries.eng");
    let text = std::fs::read_to_string(&path).unwrap();
    let entries = parse_eng_entries(&text, &path).unwrap();
    assert_eq!(entries.len(), 2);
    assert_basic(&entries[0]);
    assert_eq!(entries[1].name, "C10");
    assert_eq!(points(&entries[1]), [(0.0, 0.0), (0.5, 20.0), (1.0, 0.0)]);
    assert!(close(entries[1].curve.total_impulse_ns(), 10.0));
    let first = read("eng_two_entries.eng");
    assert_eq!(points(&first), BASIC);
    assert_eq!(kinds(&first), [WarningKind::Other]);
    assert!(first.warnings[0].message.contains("2 engine entries"));
}

#[test]
fn eng_impulse_outside_class_and_implausible_isp() {
    let m = read("eng_suspicious.eng");
    assert!(close(m.curve.total_impulse_ns(), 40.0));
    let mut k = kinds(&m);
    k.sort_by_key(|k| format!("{k:?}"));
    assert_eq!(
        k,
        [
            WarningKind::ImplausibleSpecificImpulse,
            WarningKind::ImpulseOutsideClass
        ]
    );
    let isp = 40.0 / (0.001 * 9.80665);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.message.contains(&format!("{isp:.0} s")))
    );
    // The same curve named without a class, or with the right one, raises no class warning.
    let text = std::fs::read_to_string(fixture("eng_suspicious.eng")).unwrap();
    for name in ["MicroMaxxII", "E40", "1/2A3"] {
        let renamed = text.replace("D5 24", &format!("{name} 24"));
        let m = parse_eng(&renamed, Path::new("x.eng")).unwrap();
        let class_warnings = kinds(&m)
            .into_iter()
            .filter(|k| *k == WarningKind::ImpulseOutsideClass)
            .count();
        assert_eq!(class_warnings, usize::from(name == "1/2A3"), "{name}");
    }
}

#[test]
fn eng_delay_spellings_of_the_catalogue() {
    // (field, delays s, plugged) as the survey's §2 and §5 read them.
    let cases: [(&str, &[f64], bool); 17] = [
        ("6-10-14", &[6.0, 10.0, 14.0], false),
        ("0", &[], true),
        ("P", &[], true),
        ("p", &[], true),
        ("Plugged", &[], true),
        ("100", &[], true),
        ("1000", &[], true),
        ("6-10-14-P", &[6.0, 10.0, 14.0], true),
        ("0-P", &[0.0], true),
        ("4,7", &[4.0, 7.0], false),
        ("5,8,11", &[5.0, 8.0, 11.0], false),
        ("-", &[], true),
        ("P-", &[], true),
        ("3-", &[3.0], false),
        ("4-7-10,", &[4.0, 7.0, 10.0], false),
        (
            "1-3--4-6-7-9-10",
            &[1.0, 3.0, 4.0, 6.0, 7.0, 9.0, 10.0],
            false,
        ),
        ("NE-1", &[1.0], true),
    ];
    let text = std::fs::read_to_string(fixture("eng_basic.eng")).unwrap();
    for (field, seconds, plugged) in cases {
        let m = parse_eng(&text.replace("3-5-7", field), Path::new("x.eng")).unwrap();
        assert_eq!(m.delays_raw, field);
        assert_eq!(
            (m.delays.seconds.as_slice(), m.delays.plugged),
            (seconds, plugged),
            "{field}"
        );
        assert!(m.warnings.is_empty(), "{field}: {:?}", m.warnings);
    }
    // AeroTech's letter codes read as their delays (X = 18 s, ThrustCurve's atdelays.js); a
    // token that is neither a number nor a code is dropped with a warning.
    let m = parse_eng(&text.replace("3-5-7", "4-X"), Path::new("x.eng")).unwrap();
    assert_eq!(
        (m.delays_raw.as_str(), m.delays.seconds.as_slice()),
        ("4-X", &[4.0, 18.0][..])
    );
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let m = parse_eng(&text.replace("3-5-7", "4-Q"), Path::new("x.eng")).unwrap();
    assert_eq!(
        (m.delays_raw.as_str(), m.delays.seconds.as_slice()),
        ("4-Q", &[4.0][..])
    );
    assert_eq!(kinds(&m), [WarningKind::Other]);
}

// ---- RASP rejections ----

/// Parses `text` as `bad.eng`; the error must name the file, `line` and every `needle`.
fn eng_rejects(text: &str, line: Option<usize>, needles: &[&str]) {
    let path = PathBuf::from("dir/bad.eng");
    let err = parse_eng(text, &path).expect_err(text);
    let Error::Parse { location, .. } = &err else {
        panic!("not a parse error: {err:?}");
    };
    let message = err.to_string();
    match line {
        Some(n) => {
            assert_eq!(*location, Location::Line(n), "{message}");
            assert!(
                message.starts_with(&format!("dir/bad.eng:{n}: ")),
                "{message}"
            );
        }
        None => assert!(message.starts_with("dir/bad.eng: "), "{message}"),
    }
    for needle in needles {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
}

const HEADER: &str = "C7 18 70 3-5-7 .0035 .0150 Test";

#[test]
fn eng_rejects_bad_headers() {
    let with = |header: &str| format!("; c\n{header}\n0.1 10\n1.0 0");
    eng_rejects(
        &with("C7 18 70 3-5-7 abc .0150 Test"),
        Some(2),
        &["header field 5 (propellant mass, kg): `abc` is not a number"],
    );
    eng_rejects(
        &with("C7 18 70 3-5-7 .0035 .0150"),
        Some(2),
        &["header field 7 (manufacturer) is missing", "6 fields"],
    );
    eng_rejects(
        &with("C7 18 70 3-5-7"),
        Some(2),
        &["header field 5 (propellant mass, kg) is missing"],
    );
    eng_rejects(
        &with("C7 18 70 3-5-7 .0035 .0150 Test Extra"),
        Some(2),
        &["8 fields", "`Extra`"],
    );
    eng_rejects(
        &with("C7 inf 70 3-5-7 .0035 .0150 Test"),
        Some(2),
        &["header field 2 (diameter, mm): `inf` is not a number"],
    );
    eng_rejects(
        &with("C7 18 NaN 3-5-7 .0035 .0150 Test"),
        Some(2),
        &["header field 3 (length, mm): `NaN`"],
    );
    eng_rejects(
        &with("C7 18 70 3-5-7 .0035 1e999 Test"),
        Some(2),
        &["header field 6 (total mass, kg): `1e999`"],
    );
    eng_rejects(
        &with("C7 0 70 3-5-7 .0035 .0150 Test"),
        Some(2),
        &["header field 2 (diameter, mm): 0 is out of range, must be > 0"],
    );
    eng_rejects(
        &with("C7 18 70 3-5-7 -.0035 .0150 Test"),
        Some(2),
        &["header field 5 (propellant mass, kg): -0.0035 is out of range"],
    );
    eng_rejects(
        &with("C7 18 70 3-5-7 .0350 .0150 Test"),
        Some(2),
        &["field 5 (propellant mass, kg) 0.035 exceeds field 6 (total mass, kg) 0.015"],
    );
}

#[test]
fn eng_rejects_bad_points() {
    let with = |data: &str| format!("{HEADER}\r\n0.1 10\r\n{data}\r\n1.0 0");
    eng_rejects(
        &with("0.5 abc"),
        Some(3),
        &["thrust (N): `abc` is not a number"],
    );
    eng_rejects(&with("x 10"), Some(3), &["time (s): `x` is not a number"]);
    eng_rejects(&with("0.5 nan"), Some(3), &["thrust (N): `nan`"]);
    eng_rejects(&with("-0.5 10"), Some(3), &["time (s): -0.5 is negative"]);
    eng_rejects(&with("0.5 -10"), Some(3), &["thrust (N): -10 is negative"]);
    eng_rejects(
        &with("0.5 10 3"),
        Some(3),
        &["3 fields, expected 2 (time s, thrust N)"],
    );
    eng_rejects(&with("0.5"), Some(3), &["1 fields, expected 2"]);
}

#[test]
fn eng_rejects_files_without_a_curve() {
    eng_rejects("", None, &["no engine entry"]);
    eng_rejects("; only a comment\n;\n", None, &["no engine entry"]);
    eng_rejects(
        &format!("; c\n{HEADER}\n; end"),
        Some(2),
        &["`C7` has no data points"],
    );
    eng_rejects(
        &format!("{HEADER}\n{HEADER}\n0.1 10\n1 0"),
        Some(1),
        &["`C7` has no data points"],
    );
    eng_rejects(
        &format!("{HEADER}\n0.5 0\n1 0"),
        Some(1),
        &["total impulse must be > 0"],
    );
    eng_rejects(&format!("{HEADER}\n0 5"), Some(1), &["at least 2 points"]);
    eng_rejects(&format!("{HEADER}\n0 5\n0 6"), Some(1), &["burn time"]);
}

// ---- RockSim quirks ----

fn mass_points(m: &MotorFile) -> Vec<(f64, f64)> {
    let mc = m.mass_curve.as_ref().expect("a mass curve");
    mc.time_s
        .iter()
        .copied()
        .zip(mc.propellant_kg.iter().copied())
        .collect()
}

fn assert_mass(m: &MotorFile, expected_kg: &[(f64, f64)]) {
    let got = mass_points(m);
    assert_eq!(got.len(), expected_kg.len(), "{got:?}");
    for (g, e) in got.iter().zip(expected_kg) {
        assert!(g.0 == e.0 && close(g.1, e.1), "{got:?} vs {expected_kg:?}");
    }
}

#[test]
fn rse_basic_multiline_start_tag_cdata_and_sentinel_delay() {
    let m = read("rse_basic.rse");
    assert_eq!(m.format, FileFormat::RockSim);
    assert_eq!(
        (m.name.as_str(), m.manufacturer.as_str()),
        ("D8", "Test Motors")
    );
    assert_eq!((m.diameter_mm, m.length_mm), (24.0, 70.0));
    assert_eq!((m.propellant_mass_kg, m.total_mass_kg), (0.010, 0.040));
    assert_eq!(m.delays_raw, "6,10,1000");
    assert_eq!(
        (m.delays.seconds.as_slice(), m.delays.plugged),
        (&[6.0, 10.0][..], true)
    );
    assert_eq!(
        points(&m),
        [(0.0, 0.0), (0.5, 20.0), (1.0, 10.0), (1.5, 0.0)]
    );
    let by_hand = 0.5 * 0.5 * 20.0 + 0.5 * 30.0 * 0.5 + 0.5 * 10.0 * 0.5;
    assert!(close(m.curve.total_impulse_ns(), by_hand));
    assert_eq!(m.header_impulse_ns, Some(15.0));
    assert_mass(
        &m,
        &[
            (0.0, 0.010),
            (0.5, 0.006_666_67),
            (1.0, 0.001_666_67),
            (1.5, 0.0),
        ],
    );
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn rse_crlf_attribute_order_vertical_step_and_minus_zero() {
    let bytes = std::fs::read(fixture("rse_crlf_order_step.rse")).unwrap();
    assert!(bytes.windows(2).any(|w| w == b"\r\n") && !bytes.ends_with(b"\n"));
    let m = read("rse_crlf_order_step.rse");
    assert_eq!(
        points(&m),
        [(0.0, 0.0), (0.0, 20.0), (1.0, 20.0), (1.5, 0.0)]
    );
    assert!(close(m.curve.total_impulse_ns(), 20.0 + 5.0));
    assert_mass(
        &m,
        &[(0.0, 0.0125), (0.0, 0.0125), (1.0, 0.0025), (1.5, 0.0)],
    );
    assert!(mass_points(&m)[3].1.is_sign_positive(), "-0. becomes 0");
    assert!(m.delays.plugged && m.delays.seconds.is_empty(), "single 0");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn rse_absent_delays_and_all_zero_mass() {
    let m = read("rse_no_delays_zero_mass.rse");
    assert_eq!(m.delays_raw, "");
    assert_eq!(
        (m.delays.seconds.is_empty(), m.delays.plugged),
        (true, false)
    );
    assert_eq!(m.mass_curve, None);
    assert_eq!(m.propellant_mass_kg, 0.008);
    assert_eq!(kinds(&m), [WarningKind::MassCurveDropped]);
    assert!(close(m.curve.total_impulse_ns(), 10.0));
}

#[test]
fn rse_mass_curve_scaled_to_prop_weight() {
    let m = read("rse_mass_mismatch.rse");
    assert_eq!(m.propellant_mass_kg, 0.010);
    // 100, 50, 0 g scaled by 10 g / 100 g.
    assert_mass(&m, &[(0.0, 0.010), (0.5, 0.005), (1.0, 0.0)]);
    assert_eq!(kinds(&m), [WarningKind::Other]);
    assert!(
        m.warnings[0]
            .message
            .contains("m = 100 g but propWt is 10 g")
    );
}

#[test]
fn rse_negative_mass_is_dropped() {
    let m = read("rse_negative_mass.rse");
    assert_eq!(m.mass_curve, None);
    assert_eq!(kinds(&m), [WarningKind::MassCurveDropped]);
    assert!(m.warnings[0].message.contains("-0.2 g"));
}

#[test]
fn rse_decreasing_times_are_sorted_with_their_mass() {
    let m = read("rse_reordered.rse");
    assert_eq!(
        points(&m),
        [(0.0, 0.0), (0.5, 20.0), (0.75, 10.0), (1.0, 0.0)]
    );
    assert!(close(m.curve.total_impulse_ns(), 5.0 + 3.75 + 1.25));
    assert_mass(
        &m,
        &[(0.0, 0.010), (0.5, 0.005), (0.75, 0.00125), (1.0, 0.0)],
    );
    assert_eq!(kinds(&m), [WarningKind::PointsReordered]);
}

#[test]
fn rse_first_point_after_zero() {
    let m = read("rse_late_start.rse");
    assert_eq!(points(&m), [(0.0, 0.0), (0.5, 20.0), (1.0, 0.0)]);
    assert_mass(&m, &[(0.0, 0.010), (0.5, 0.010), (1.0, 0.0)]);
    assert_eq!(m.delays.seconds, [4.0, 7.0]);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn rse_header_impulse_mismatch_final_thrust_and_second_engine() {
    let m = read("rse_suspicious.rse");
    assert_eq!(m.name, "C10");
    assert!(close(m.curve.total_impulse_ns(), 10.0));
    assert_eq!(m.header_impulse_ns, Some(12.0));
    let mut k = kinds(&m);
    k.sort_by_key(|k| format!("{k:?}"));
    assert_eq!(
        k,
        [
            WarningKind::FinalThrustNotZero,
            WarningKind::ImpulseMismatch,
            WarningKind::Other
        ]
    );
    assert!(m.warnings.iter().any(|w| w.message.contains("20.0 %")));
}

// ---- RockSim rejections ----

const RSE_OK: &str = r#"<engine-database>
<engine-list>
<engine code="C10" mfg="Test" dia="24." len="70." initWt="40." propWt="10." Itot="10.">
<data>
<eng-data t="0." f="0." m="10." cg="35."/>
<eng-data t="0.5" f="20." m="5." cg="35."/>
<eng-data t="1." f="0." m="0." cg="35."/>
</data>
</engine>
</engine-list>
</engine-database>"#;

/// Parses `text` as `bad.rse`; the error must name the file, the location and every `needle`.
fn rse_rejects(text: &str, location: Location, needles: &[&str]) {
    let err = parse_rse(text, Path::new("dir/bad.rse")).expect_err(text);
    let Error::Parse { location: got, .. } = &err else {
        panic!("not a parse error: {err:?}");
    };
    let message = err.to_string();
    assert_eq!(*got, location, "{message}");
    assert!(
        message.starts_with(&format!("dir/bad.rse{location}: ")),
        "{message}"
    );
    for needle in needles {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
}

fn element(name: &str, line: usize) -> Location {
    Location::Element {
        name: name.to_owned(),
        line,
    }
}

#[test]
fn rse_accepts_the_reference_text() {
    let m = parse_rse(RSE_OK, Path::new("ok.rse")).unwrap();
    assert!(close(m.curve.total_impulse_ns(), 10.0));
}

#[test]
fn rse_rejects_bad_xml_and_structure() {
    rse_rejects(
        &RSE_OK.replace("</data>", "</dta>"),
        Location::Line(8),
        &["invalid XML"],
    );
    rse_rejects("", Location::Line(1), &["invalid XML"]);
    rse_rejects("<engines/>", element("engines", 1), &["<engine-database>"]);
    rse_rejects(
        "<engine-database>\n</engine-database>",
        element("engine-database", 1),
        &["no <engine-list>"],
    );
    rse_rejects(
        "<engine-database>\n<engine-list/></engine-database>",
        element("engine-list", 2),
        &["no <engine> element"],
    );
    let no_points = RSE_OK
        .lines()
        .filter(|l| !l.starts_with("<eng-data"))
        .collect::<Vec<_>>()
        .join("\n");
    rse_rejects(&no_points, element("data", 4), &["no <eng-data> points"]);
    rse_rejects(
        &RSE_OK.replace("<data>", "").replace("</data>", ""),
        element("engine", 3),
        &["no <data> element"],
    );
    let doctype = format!("<!DOCTYPE x [<!ENTITY a \"b\">]>\n{RSE_OK}");
    rse_rejects(&doctype, Location::Line(1), &["invalid XML"]);
}

#[test]
fn rse_rejects_bad_engine_attributes() {
    rse_rejects(
        &RSE_OK.replace(r#" propWt="10.""#, ""),
        element("engine", 3),
        &["attribute `propWt` (propellant mass, g) is missing"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"propWt="10.""#, r#"propWt="ten""#),
        element("engine", 3),
        &["attribute `propWt` (propellant mass, g): `ten` is not a number"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"dia="24.""#, r#"dia="inf""#),
        element("engine", 3),
        &["attribute `dia` (diameter, mm): `inf`"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"initWt="40.""#, r#"initWt="0""#),
        element("engine", 3),
        &["attribute `initWt` (loaded motor mass, g): 0 is out of range, must be > 0"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"initWt="40.""#, r#"initWt="5""#),
        element("engine", 3),
        &["`propWt` (propellant mass, g) 10 exceeds `initWt`"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"Itot="10.""#, r#"Itot="NaN""#),
        element("engine", 3),
        &["attribute `Itot` (total impulse, N s): `NaN`"],
    );
    rse_rejects(
        &RSE_OK.replace(r#" code="C10""#, ""),
        element("engine", 3),
        &["attribute `code` is missing"],
    );
}

#[test]
fn rse_rejects_bad_points() {
    rse_rejects(
        &RSE_OK.replace(r#"f="20.""#, r#"f="20,5""#),
        element("eng-data", 6),
        &["attribute `f` (thrust, N): `20,5` is not a number"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"f="20.""#, r#"f="-20.""#),
        element("eng-data", 6),
        &["attribute `f` (thrust, N): -20 is negative"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"t="0.5""#, r#"t="-0.5""#),
        element("eng-data", 6),
        &["attribute `t` (time, s): -0.5 is negative"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"t="0.5" "#, ""),
        element("eng-data", 6),
        &["attribute `t` (time, s) is missing"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"m="5.""#, r#"m="nan""#),
        element("eng-data", 6),
        &["attribute `m` (propellant remaining, g): `nan`"],
    );
    rse_rejects(
        &RSE_OK.replace(r#"f="20.""#, r#"f="0.""#),
        element("data", 4),
        &["total impulse must be > 0"],
    );
}

// ---- The real catalogue ----

struct Parsed {
    /// simfile id -> parsed file.
    files: BTreeMap<String, MotorFile>,
}

fn parse_catalog() -> Parsed {
    let root = shared_catalog();
    let mut files = BTreeMap::new();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    folders.sort();
    for folder in folders {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if FileFormat::from_path(&path).is_none() {
                continue;
            }
            let stem = path.file_stem().unwrap().to_str().unwrap();
            let id = stem.rsplit('_').next().unwrap().to_owned();
            let m = read_motor_file(&path).unwrap_or_else(|e| panic!("{e}"));
            files.insert(id, m);
        }
    }
    Parsed { files }
}

fn rel(m: &MotorFile) -> String {
    let root = shared_catalog();
    m.path
        .strip_prefix(&root)
        .unwrap_or(&m.path)
        .display()
        .to_string()
}

#[test]
fn every_catalogue_file_parses_and_agrees_with_itself_and_its_twin() {
    let parsed = parse_catalog();
    let count = |f: FileFormat| parsed.files.values().filter(|m| m.format == f).count();
    // Survey §1: 1035 .eng and 913 .rse files.
    assert_eq!(
        (count(FileFormat::Rasp), count(FileFormat::RockSim)),
        (1035, 913)
    );

    let mut by_kind: BTreeMap<(String, String), usize> = BTreeMap::new();
    for m in parsed.files.values() {
        for w in &m.warnings {
            *by_kind
                .entry((format!("{:?}", m.format), format!("{:?}", w.kind)))
                .or_default() += 1;
        }
        let c = &m.curve;
        assert!(c.times_s()[0] == 0.0 && c.times_s().windows(2).all(|w| w[0] <= w[1]));
        assert!(c.thrusts_n().iter().all(|f| f.is_finite() && *f >= 0.0));
        assert!(m.propellant_mass_kg <= m.total_mass_kg && m.total_mass_kg > 0.0);
    }
    eprintln!("warnings by (format, kind): {by_kind:#?}");
    let warned = |fmt: &str, kind: &str| {
        by_kind
            .get(&(fmt.to_owned(), kind.to_owned()))
            .copied()
            .unwrap_or(0)
    };
    // Survey §2/§3: last thrust != 0 in 5 .eng and 5 .rse; decreasing times in 2 .rse only.
    assert_eq!(warned("Rasp", "FinalThrustNotZero"), 5);
    assert_eq!(warned("RockSim", "FinalThrustNotZero"), 5);
    assert_eq!(warned("Rasp", "PointsReordered"), 0);
    assert_eq!(warned("RockSim", "PointsReordered"), 2);
    // Survey §4: I / (m_p g0) outside 40..320 s for 96 curves.
    assert_eq!(
        warned("Rasp", "ImplausibleSpecificImpulse")
            + warned("RockSim", "ImplausibleSpecificImpulse"),
        96
    );
    // Survey §4: 43 curves (26 .eng, 17 .rse) have an impulse outside their nominal class. The
    // in-file name gives no class for RATT `HSM`, and class M (not the nominal N) for
    // `M2700W` in both N2700 .eng files, G (not H) for `G118-BS` in H118 .rse; the curve of
    // N2700_674b7dfd is in M, so that file drops out, and the curve of N2700_6625852a
    // (in N) comes in.
    assert_eq!(warned("Rasp", "ImpulseOutsideClass"), 26 - 2 + 1);
    assert_eq!(warned("RockSim", "ImpulseOutsideClass"), 17 - 1);
    let class_warned = |file: &str| {
        let m = parsed
            .files
            .values()
            .find(|m| rel(m).ends_with(file))
            .expect(file);
        m.warnings
            .iter()
            .any(|w| w.kind == WarningKind::ImpulseOutsideClass)
    };
    assert!(class_warned("N2700_6625852af307ea0002dc20c5.eng"));
    assert!(!class_warned("N2700_674b7dfd5f568e00027083df.eng"));
    assert!(!class_warned("K600_692f10f500b9e000020f7816.eng"));
    assert!(!class_warned("H118_5f4294d20002e90000000606.rse"));
    assert!(class_warned("K1720_5f4294d20002e900000005bd.rse"));
    // Survey §3: Itot within 4.5 % of the curve everywhere, so no mismatch above 10 %.
    assert_eq!(warned("RockSim", "ImpulseMismatch"), 0);
    // Every delay spelling of the catalogue is understood (no unrecognised piece).
    let delay_warnings: Vec<String> = parsed
        .files
        .values()
        .flat_map(|m| m.warnings.iter().map(move |w| (m, w)))
        .filter(|(_, w)| w.message.starts_with("delay field"))
        .map(|(m, w)| format!("{}: {}", rel(m), w.message))
        .collect();
    assert!(delay_warnings.is_empty(), "{delay_warnings:#?}");

    rse_against_own_header(&parsed);
    twins(&parsed);
}

/// Survey §3: RockSim's `Itot` is the trapezoid of its curve within 4.5 %; `m` is the
/// propellant remaining, `m0 (1 - I(t)/I_tot)` within 0.2 %, and `m(t0) = propWt` in 895 of 913.
fn rse_against_own_header(parsed: &Parsed) {
    let mut worst: f64 = 0.0;
    let (mut kept, mut scaled, mut dropped) = (0, 0, 0);
    for m in parsed
        .files
        .values()
        .filter(|m| m.format == FileFormat::RockSim)
    {
        let impulse = m.curve.total_impulse_ns();
        let header = m.header_impulse_ns.expect("every real .rse has Itot");
        let dev = (impulse - header).abs() / header;
        assert!(dev <= 0.05, "{}: curve {impulse} vs Itot {header}", rel(m));
        worst = worst.max(dev);
        let rescaled = m.warnings.iter().any(|w| w.message.contains("scaled by"));
        let Some(mc) = &m.mass_curve else {
            dropped += 1;
            continue;
        };
        if rescaled {
            scaled += 1;
        } else {
            kept += 1;
        }
        let m0 = mc.propellant_kg[0];
        let off = (m0 - m.propellant_mass_kg).abs() / m.propellant_mass_kg;
        if rescaled {
            assert!(close(m0, m.propellant_mass_kg), "{}", rel(m));
        } else {
            assert!(off <= 0.01, "{}: m(t0) {m0} kg vs propWt", rel(m));
        }
        for (&t, &mass) in mc.time_s.iter().zip(&mc.propellant_kg) {
            let expected = m0 * (1.0 - m.curve.impulse_at(t) / impulse);
            assert!(
                (mass - expected).abs() <= 0.005 * m0,
                "{} at {t} s: m {mass} kg vs {expected} kg",
                rel(m)
            );
        }
    }
    eprintln!(
        "rse: worst |curve - Itot| / Itot = {:.2} %; mass curves kept {kept}, scaled to propWt \
         {scaled}, dropped {dropped}",
        100.0 * worst
    );
    // Survey §3: 18 files have m(t0) != propWt, 6 of them with m all zero (dropped), the other
    // 12 scaled; one more file (O5100) has a negative m (dropped).
    assert_eq!((kept, scaled, dropped), (913 - 19, 12, 6 + 1));
}

/// Survey §5: of 861 `.eng`×`.rse` pairs of the same motor, 615 have point-for-point identical
/// curves (up to rounding) once RASP gets its (0,0) start; RSE `0`/`100`/`1000` face RASP `0`, `100`, `1000`, `P`,
/// `p`, `P-` (or a list of delays), i.e. plugged on both sides.
fn twins(parsed: &Parsed) {
    let map_path = shared_catalog().join("simfile_to_motor.json");
    let map: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(map_path).unwrap()).unwrap();
    let mut by_motor: HashMap<&str, (Vec<&MotorFile>, Vec<&MotorFile>)> = HashMap::new();
    for (id, m) in &parsed.files {
        let motor = map[id.as_str()]["motorId"]
            .as_str()
            .expect("simfile in the map");
        let entry = by_motor.entry(motor).or_default();
        match m.format {
            FileFormat::Rasp => entry.0.push(m),
            FileFormat::RockSim => entry.1.push(m),
        }
    }
    let (mut pairs, mut identical, mut alike) = (0, 0, 0);
    let (mut sentinel_pairs, mut both_plugged) = (0, 0);
    for (engs, rses) in by_motor.values() {
        for e in engs {
            for r in rses {
                pairs += 1;
                let (a, b) = (points(e), points(r));
                if a == b {
                    identical += 1;
                }
                let same = |(p, q): (&(f64, f64), &(f64, f64))| {
                    (p.0 - q.0).abs() <= 5e-4 + 1e-12 && (p.1 - q.1).abs() <= 5e-3 * p.1.max(1.0)
                };
                if a.len() == b.len() && a.iter().zip(&b).all(same) {
                    alike += 1;
                }
                if ["0", "100", "1000"].contains(&r.delays_raw.as_str()) {
                    sentinel_pairs += 1;
                    assert!(r.delays.plugged && r.delays.seconds.is_empty());
                    if e.delays.plugged {
                        both_plugged += 1;
                    }
                }
            }
        }
    }
    eprintln!(
        "twins: {pairs} pairs, {identical} identical, {alike} alike; {sentinel_pairs} with an RSE 0/100/1000, \
         {both_plugged} of them plugged in the .eng too"
    );
    assert_eq!(pairs, 861);
    // The survey's "identical" allows rounding: times within 1 ms and thrusts within 0.5 %
    // (492 pairs are bit-for-bit identical).
    assert_eq!(alike, 615);
    assert!(identical <= alike);
    // Survey §5: RASP twins of RSE `0`/`100`/`1000` include `0` 166+30+2, `P` 95+35, `100` 38+2,
    // `1000` 14, `p` 2, `P-` 2 times: all of them must read as plugged.
    assert!(both_plugged >= 166 + 95 + 38 + 35 + 30 + 14 + 2 + 2 + 2 + 2);
}

/// Issue 14, item 12: a UTF-8 byte-order mark before the header (Windows editors write one)
/// was read as part of the name, "header field 2 is missing"; it is accepted in `.eng` and
/// `.rse` files, read or parsed. A UTF-16 file is refused naming its encoding.
#[test]
fn a_byte_order_mark_is_accepted_and_utf16_named() {
    let dir = tempfile::tempdir().unwrap();
    let basic = std::fs::read_to_string(fixture("eng_basic.eng")).unwrap();
    // Header first, as most files have it: the mark then sits before the motor's name.
    let body: String = basic
        .lines()
        .filter(|l| !l.starts_with(';'))
        .map(|l| format!("{l}\r\n"))
        .collect();
    let eng = dir.path().join("bom.eng");
    std::fs::write(&eng, format!("\u{feff}{body}")).unwrap();
    assert_basic(&read_motor_file(&eng).unwrap());
    assert_basic(&parse_eng(&format!("\u{feff}{body}"), &eng).unwrap());

    let rse_text = std::fs::read_to_string(fixture("rse_basic.rse")).unwrap();
    let rse = dir.path().join("bom.rse");
    std::fs::write(&rse, format!("\u{feff}{rse_text}")).unwrap();
    let with_mark = read_motor_file(&rse).unwrap();
    let without = read("rse_basic.rse");
    assert_eq!(
        (points(&with_mark), with_mark.name),
        (points(&without), without.name)
    );

    for (bytes, encoding) in [
        (
            [&[0xFF, 0xFE][..], &utf16(&body, u16::to_le_bytes)].concat(),
            "UTF-16 (little-endian)",
        ),
        (
            [&[0xFE, 0xFF][..], &utf16(&body, u16::to_be_bytes)].concat(),
            "UTF-16 (big-endian)",
        ),
        (
            utf16(&body, u16::to_le_bytes),
            "UTF-16 (little-endian, without byte-order mark)",
        ),
    ] {
        let path = dir.path().join("wide.eng");
        std::fs::write(&path, bytes).unwrap();
        let e = read_motor_file(&path).unwrap_err();
        assert!(
            matches!(&e, Error::Parse { location: Location::File, reason, .. }
                if reason.contains(encoding) && reason.contains("save it as UTF-8")),
            "{e:?}"
        );
    }
}

fn utf16(text: &str, bytes: fn(u16) -> [u8; 2]) -> Vec<u8> {
    text.encode_utf16().flat_map(bytes).collect()
}
