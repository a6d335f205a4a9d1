//! Fuzzing of both parsers inside the normal test run: arbitrary text and mutations of valid
//! files (characters and lines deleted, inserted, replaced; numbers swapped for junk) must give
//! `Ok` or `Err`, never a panic, and every `Ok` must hold a usable curve. The results reader
//! too: mutations of a small valid results file (bits flipped, bytes replaced, ranges deleted,
//! duplicated or cut off, lengths overwritten with huge values) must give a reader error or the
//! original contents, never a panic, an abort or other numbers.
#![allow(clippy::unwrap_used)] // test helpers: a panic is the failure report

use std::path::Path;
use std::sync::OnceLock;

use proptest::prelude::*;
use rocketgram_io::MotorFile;
use rocketgram_io::eng::{parse_eng, parse_eng_entries};
use rocketgram_io::rse::parse_rse;

const ENG_SEEDS: [&str; 5] = [
    include_str!("fixtures/handmade/eng_basic.eng"),
    include_str!("fixtures/handmade/eng_crlf_no_final_newline.eng"),
    include_str!("fixtures/handmade/eng_vertical_steps.eng"),
    include_str!("fixtures/handmade/eng_two_entries.eng"),
    include_str!("fixtures/handmade/eng_number_forms.eng"),
];

const RSE_SEEDS: [&str; 4] = [
    include_str!("fixtures/handmade/rse_basic.rse"),
    include_str!("fixtures/handmade/rse_crlf_order_step.rse"),
    include_str!("fixtures/handmade/rse_reordered.rse"),
    include_str!("fixtures/handmade/rse_suspicious.rse"),
];

const JUNK: [&str; 16] = [
    "inf",
    "-inf",
    "NaN",
    "nan",
    "-1",
    "-0.",
    "1e999",
    "1e-320",
    "abc",
    "",
    " ",
    ";",
    "\r",
    "\"",
    "<",
    "99999999999999999999",
];

/// One edit of a text; positions are taken modulo its length.
#[derive(Debug, Clone)]
enum Mutation {
    DeleteChar(usize),
    InsertChar(usize, char),
    ReplaceChar(usize, char),
    DeleteLine(usize),
    DuplicateLine(usize),
    InsertLine(usize, String),
    /// Replace the n-th number-looking token with `JUNK[j]`.
    JunkNumber(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let ch = prop_oneof![
        any::<char>(),
        prop::sample::select(vec![
            '0', '1', '.', '-', ',', ';', ' ', '\t', '\n', '\r', '<', '>', '/', '"', '=', 'e', 'P'
        ]),
    ];
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteChar),
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Mutation::InsertChar(i, c)),
        (any::<usize>(), ch).prop_map(|(i, c)| Mutation::ReplaceChar(i, c)),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), "[ -~\t]{0,40}").prop_map(|(i, s)| Mutation::InsertLine(i, s)),
        (any::<usize>(), 0..JUNK.len()).prop_map(|(i, j)| Mutation::JunkNumber(i, j)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let chars: Vec<char> = text.chars().collect();
    let lines: Vec<&str> = text.split('\n').collect();
    let at = |i: usize, n: usize| if n == 0 { 0 } else { i % n };
    match m {
        Mutation::DeleteChar(i) => {
            let mut c = chars;
            if !c.is_empty() {
                let k = at(*i, c.len());
                c.remove(k);
            }
            c.into_iter().collect()
        }
        Mutation::InsertChar(i, ch) => {
            let mut c = chars;
            let k = at(*i, c.len() + 1);
            c.insert(k, *ch);
            c.into_iter().collect()
        }
        Mutation::ReplaceChar(i, ch) => {
            let mut c = chars;
            if !c.is_empty() {
                let k = at(*i, c.len());
                c[k] = *ch;
            }
            c.into_iter().collect()
        }
        Mutation::DeleteLine(i) => {
            let k = at(*i, lines.len());
            let kept: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, l)| *l)
                .collect();
            kept.join("\n")
        }
        Mutation::DuplicateLine(i) => {
            let mut l = lines.clone();
            let k = at(*i, l.len());
            l.insert(k, lines[k]);
            l.join("\n")
        }
        Mutation::InsertLine(i, s) => {
            let mut l = lines.clone();
            let k = at(*i, l.len() + 1);
            l.insert(k, s);
            l.join("\n")
        }
        Mutation::JunkNumber(i, j) => {
            // Number-looking tokens: maximal runs of digits, '.', 'e', 'E', '+', '-'.
            let bytes = text.as_bytes();
            let is_num = |b: u8| b.is_ascii_digit() || b".eE+-".contains(&b);
            let mut spans = Vec::new();
            let mut start = None;
            for (k, &b) in bytes.iter().chain(std::iter::once(&b' ')).enumerate() {
                match (start, is_num(b)) {
                    (None, true) => start = Some(k),
                    (Some(s), false) => {
                        if bytes[s..k].iter().any(u8::is_ascii_digit) {
                            spans.push((s, k));
                        }
                        start = None;
                    }
                    _ => {}
                }
            }
            if spans.is_empty() {
                return text.to_owned();
            }
            let (s, e) = spans[at(*i, spans.len())];
            format!("{}{}{}", &text[..s], JUNK[*j], &text[e..])
        }
    }
}

fn mutated(seeds: &'static [&'static str]) -> impl Strategy<Value = String> {
    (
        prop::sample::select(seeds),
        prop::collection::vec(mutation(), 1..6),
    )
        .prop_map(|(seed, ms)| ms.iter().fold(seed.to_owned(), |t, m| apply(&t, m)))
}

/// What every accepted file must satisfy.
fn check_invariants(m: &MotorFile) -> Result<(), TestCaseError> {
    let c = &m.curve;
    let (t, f) = (c.times_s(), c.thrusts_n());
    prop_assert!(t.len() >= 2 && t.len() == f.len());
    prop_assert_eq!(t[0], 0.0);
    prop_assert!(t.iter().chain(f).all(|v| v.is_finite()));
    prop_assert!(t.windows(2).all(|w| w[0] <= w[1]), "times {:?}", t);
    prop_assert!(f.iter().all(|&v| v >= 0.0));
    let impulse = c.total_impulse_ns();
    prop_assert!(impulse.is_finite() && impulse > 0.0 && c.burn_time_s() > 0.0);
    prop_assert!(m.diameter_mm.is_finite() && m.diameter_mm > 0.0);
    prop_assert!(m.length_mm.is_finite() && m.length_mm >= 0.0);
    prop_assert!(m.propellant_mass_kg.is_finite() && m.propellant_mass_kg >= 0.0);
    prop_assert!(m.total_mass_kg.is_finite() && m.propellant_mass_kg <= m.total_mass_kg);
    prop_assert!(m.delays.seconds.iter().all(|d| d.is_finite() && *d >= 0.0));
    if let Some(mc) = &m.mass_curve {
        prop_assert_eq!(mc.time_s.len(), mc.propellant_kg.len());
        prop_assert!(mc.time_s.windows(2).all(|w| w[0] <= w[1]));
        prop_assert!(mc.propellant_kg.iter().all(|v| v.is_finite() && *v >= 0.0));
        // Non-increasing, up to the parser's rounding allowance of 1e-9 of the start mass.
        let slack = 1e-9 * mc.propellant_kg.first().copied().unwrap_or(0.0);
        prop_assert!(mc.propellant_kg.windows(2).all(|w| w[1] <= w[0] + slack));
    }
    if let Some(h) = m.header_impulse_ns {
        prop_assert!(h.is_finite());
    }
    prop_assert!(m.warnings.iter().all(|w| !w.message.is_empty()));
    Ok(())
}

fn check_eng(text: &str) -> Result<(), TestCaseError> {
    let path = Path::new("fuzz.eng");
    let first = parse_eng(text, path);
    let all = parse_eng_entries(text, path);
    prop_assert_eq!(first.is_ok(), all.is_ok());
    if let Ok(entries) = all {
        for e in &entries {
            check_invariants(e)?;
        }
    }
    match first {
        Ok(m) => check_invariants(&m),
        Err(e) => {
            prop_assert!(e.to_string().starts_with("fuzz.eng"), "{}", e);
            Ok(())
        }
    }
}

fn check_rse(text: &str) -> Result<(), TestCaseError> {
    match parse_rse(text, Path::new("fuzz.rse")) {
        Ok(m) => check_invariants(&m),
        Err(e) => {
            prop_assert!(e.to_string().starts_with("fuzz.rse"), "{}", e);
            Ok(())
        }
    }
}

/// A small valid results file (the handmade C7 motor on a 4 x 4 grid) and its contents.
fn results_seed() -> &'static (Vec<u8>, rocketgram_io::results::Contents) {
    static SEED: OnceLock<(Vec<u8>, rocketgram_io::results::Contents)> = OnceLock::new();
    SEED.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let cat_dir = dir.path().join("cat/Test");
        std::fs::create_dir_all(&cat_dir).unwrap();
        std::fs::copy(crate::fixture("eng_basic.eng"), cat_dir.join("C7.eng")).unwrap();
        let cat = rocketgram_io::catalog::Catalog::open(&dir.path().join("cat")).unwrap();
        let options = rocketgram_core::nomogram::NomogramOptions {
            mass_points: 4,
            k_points: 4,
            ..Default::default()
        };
        let record = rocketgram_io::compute::nomogram_record(
            &cat.motors()[0],
            &rocketgram_core::LaunchSite::default(),
            &rocketgram_core::FlightConfig::default(),
            &options,
        )
        .unwrap();
        let path = dir.path().join("seed.mcap");
        let mut w = rocketgram_io::results::NomogramWriter::create(&path).unwrap();
        w.write(&record).unwrap();
        w.finish().unwrap();
        let contents = rocketgram_io::results::read_contents(&path).unwrap();
        (std::fs::read(&path).unwrap(), contents)
    })
}

/// One edit of a results file; positions are taken modulo its length.
#[derive(Debug, Clone)]
enum ByteMutation {
    FlipBit(usize, u8),
    Replace(usize, u8),
    Delete(usize, usize),
    Duplicate(usize, usize),
    Truncate(usize),
    /// Overwrite 8 bytes with a little-endian length.
    HugeLength(usize, u64),
}

fn byte_mutation() -> impl Strategy<Value = ByteMutation> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(i, b)| ByteMutation::FlipBit(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| ByteMutation::Replace(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| ByteMutation::Delete(i, n)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| ByteMutation::Duplicate(i, n)),
        any::<usize>().prop_map(ByteMutation::Truncate),
        (
            any::<usize>(),
            prop::sample::select(vec![
                u64::MAX,
                1 << 62,
                4_000_000_000_000_000_000,
                1 << 40,
                1 << 31
            ])
        )
            .prop_map(|(i, n)| ByteMutation::HugeLength(i, n)),
    ]
}

fn apply_bytes(bytes: &mut Vec<u8>, m: &ByteMutation) {
    let n = bytes.len();
    if n == 0 {
        return;
    }
    match *m {
        ByteMutation::FlipBit(i, b) => bytes[i % n] ^= 1 << b,
        ByteMutation::Replace(i, b) => bytes[i % n] = b,
        ByteMutation::Delete(i, k) => {
            let s = i % n;
            bytes.drain(s..(s + k).min(n));
        }
        ByteMutation::Duplicate(i, k) => {
            let s = i % n;
            let part = bytes[s..(s + k).min(n)].to_vec();
            bytes.splice(s..s, part);
        }
        ByteMutation::Truncate(i) => bytes.truncate(i % n),
        ByteMutation::HugeLength(i, len) => {
            let s = i % n;
            let e = (s + 8).min(n);
            bytes[s..e].copy_from_slice(&len.to_le_bytes()[..e - s]);
        }
    }
}

fn check_results(bytes: &[u8]) -> Result<(), TestCaseError> {
    let (seed, contents) = results_seed();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fuzz.mcap");
    std::fs::write(&path, bytes).unwrap();
    let read = rocketgram_io::results::ResultsFile::open(&path)
        .and_then(|f| Ok((f.contents()?, f.summary()?)));
    match read {
        Ok((c, _)) => prop_assert!(
            c == *contents && bytes == seed.as_slice(),
            "a changed file read without error"
        ),
        Err(e) => prop_assert!(e.to_string().contains("fuzz.mcap"), "{}", e),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn results_mutated(ms in prop::collection::vec(byte_mutation(), 1..4)) {
        let mut bytes = results_seed().0.clone();
        for m in &ms {
            apply_bytes(&mut bytes, m);
        }
        check_results(&bytes)?;
    }

    #[test]
    fn results_arbitrary_bytes_after_the_magic(tail in prop::collection::vec(any::<u8>(), 0..512)) {
        let mut bytes = b"\x89MCAP0\r\n".to_vec();
        bytes.extend(tail);
        check_results(&bytes)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn eng_arbitrary_text(text in any::<String>()) {
        check_eng(&text)?;
    }

    #[test]
    fn eng_number_soup(text in "([ \t]*[-+.eE0-9;a-zP,]{0,12}[ \t\r\n]{1,3}){0,12}") {
        check_eng(&text)?;
    }

    #[test]
    fn eng_mutated(text in mutated(&ENG_SEEDS)) {
        check_eng(&text)?;
    }

    #[test]
    fn rse_arbitrary_text(text in any::<String>()) {
        check_rse(&text)?;
    }

    #[test]
    fn rse_mutated(text in mutated(&RSE_SEEDS)) {
        check_rse(&text)?;
    }
}
