//! Finding motors by the names people type: the one matching rule for the motors of a
//! catalogue ([`Catalog::find_in`](crate::catalog::Catalog::find_in)) and the records of a
//! results file, with the same ambiguity and "closest names" messages.
//!
//! A name is compared normalised ([`norm_name`]: upper case, without `-`, `_` and blanks) and
//! tried in three steps; the first step with any match wins: exact designation, then common
//! name, then designations starting with the name. One match is the answer; several are an
//! [`LookupError::Ambiguous`] listing them; none is [`LookupError::NotFound`] with the five
//! closest names by edit distance. A manufacturer, if given, narrows the motors first (name,
//! abbreviation or folder, compared by [`norm_manufacturer`]). Tested in
//! `tests/it/catalog.rs` (`lookups_by_name_class_diameter_and_manufacturer`) and below.

use std::path::{Path, PathBuf};

/// How many candidates an ambiguity or not-found message lists.
const MAX_LISTED: usize = 12;

/// How many closest names a not-found message offers.
const CLOSEST: usize = 5;

/// The longest part of a name that is compared by edit distance for the closest names, and
/// shown in a message, in characters (the catalogue's longest designation has under 30): a
/// 100,000-character name costs what a 64-character one does, and its message stays one line.
/// Test `a_huge_name_is_cut_in_the_search_and_the_message`.
pub const MAX_COMPARED_CHARS: usize = 64;

/// `name`, cut after [`MAX_COMPARED_CHARS`] characters with an ellipsis.
fn shown(name: &str) -> String {
    match name.char_indices().nth(MAX_COMPARED_CHARS) {
        Some((end, _)) => format!("{}…", &name[..end]),
        None => name.to_owned(),
    }
}

/// The names a motor is known by.
pub trait MotorNames {
    /// Designation, e.g. `J350W`.
    fn designation(&self) -> &str;
    /// Common name, e.g. `J350`.
    fn common_name(&self) -> &str;
    /// Manufacturer's display name.
    fn manufacturer(&self) -> &str;
    /// Every name its manufacturer goes by (name, abbreviation, folder).
    fn manufacturer_names(&self) -> Vec<&str>;
}

/// Normalised motor name: upper case, without `-`, `_` and blanks.
#[must_use]
pub fn norm_name(s: &str) -> String {
    s.chars()
        .filter(|c| !matches!(c, '-' | '_') && !c.is_whitespace())
        .flat_map(char::to_uppercase)
        .collect()
}

/// Normalised manufacturer: lower-case letters and digits only, so that `Public Missiles Ltd`
/// = `Public Missiles, Ltd.` and `RATT Works` = `R.A.T.T. Works`.
#[must_use]
pub fn norm_manufacturer(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// Whether `manufacturer` names the motor's manufacturer (any of its names; case,
/// punctuation and blanks ignored; an empty name names nobody).
#[must_use]
pub fn made_by(motor: &(impl MotorNames + ?Sized), manufacturer: &str) -> bool {
    let q = norm_manufacturer(manufacturer);
    !q.is_empty()
        && motor
            .manufacturer_names()
            .iter()
            .any(|n| norm_manufacturer(n) == q)
}

/// A motor in a lookup message: `J350W (AeroTech)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Candidate {
    /// Designation.
    pub designation: String,
    /// Manufacturer.
    pub manufacturer: String,
}

impl Candidate {
    fn of(m: &(impl MotorNames + ?Sized)) -> Self {
        Self {
            designation: m.designation().to_owned(),
            manufacturer: m.manufacturer().to_owned(),
        }
    }
}

impl std::fmt::Display for Candidate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.designation, self.manufacturer)
    }
}

/// Which step of the lookup matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatchedBy {
    /// The exact designation.
    Designation,
    /// The common name.
    CommonName,
    /// The start of the designation.
    DesignationPrefix,
}

impl std::fmt::Display for MatchedBy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Designation => "designation",
            Self::CommonName => "common name",
            Self::DesignationPrefix => "designation prefix",
        })
    }
}

/// How to resolve an ambiguity: the command line and Python say in their own terms how to
/// name a manufacturer ([`Hint::names_manufacturer`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hint {
    /// One designation made by several manufacturers: name the manufacturer.
    NameManufacturer,
    /// Several motors of one manufacturer (or within the manufacturer given).
    FullDesignation,
    /// Several names of several manufacturers.
    FullDesignationOrManufacturer,
}

impl Hint {
    /// Whether naming the manufacturer resolves it.
    #[must_use]
    pub fn names_manufacturer(self) -> bool {
        matches!(
            self,
            Self::NameManufacturer | Self::FullDesignationOrManufacturer
        )
    }
}

impl std::fmt::Display for Hint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::NameManufacturer => "name the manufacturer to choose one",
            Self::FullDesignation => "give the full designation",
            Self::FullDesignationOrManufacturer => {
                "give the full designation, or name the manufacturer"
            }
        })
    }
}

/// A name that does not mean exactly one motor.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LookupError {
    /// The name is empty (after normalisation).
    #[error("empty motor name")]
    EmptyName,
    /// No motor has the name.
    #[error(
        "no motor{} named `{query}` in {}; closest: {}",
        of(manufacturer.as_deref()), within.display(), listed(closest)
    )]
    NotFound {
        /// The name as given.
        query: String,
        /// The manufacturer given, if any.
        manufacturer: Option<String>,
        /// The catalogue folder or results file looked in.
        within: PathBuf,
        /// The closest names, closest first.
        closest: Vec<Candidate>,
    },
    /// Several motors have it.
    #[error(
        "`{query}` is ambiguous: {} motors{} match by {matched_by}: {}; {hint}",
        candidates.len(), of(manufacturer.as_deref()), listed(candidates)
    )]
    Ambiguous {
        /// The name as given.
        query: String,
        /// The manufacturer given, if any.
        manufacturer: Option<String>,
        /// The step that matched.
        matched_by: MatchedBy,
        /// Every motor it matched, in order.
        candidates: Vec<Candidate>,
        /// How to choose.
        hint: Hint,
    },
    /// No motor of this manufacturer.
    #[error(
        "no manufacturer `{given}` in {}; known: {}",
        within.display(), known.join(", ")
    )]
    NoManufacturer {
        /// The name as given.
        given: String,
        /// The catalogue folder or results file looked in.
        within: PathBuf,
        /// Display names of the manufacturers there, sorted.
        known: Vec<String>,
    },
    /// A selection (filters, no names) that no motor passes.
    #[error("no motor in {} matches the selection", within.display())]
    EmptySelection {
        /// The catalogue folder looked in.
        within: PathBuf,
    },
}

fn of(manufacturer: Option<&str>) -> String {
    manufacturer.map_or_else(String::new, |m| format!(" of {m}"))
}

fn listed(motors: &[Candidate]) -> String {
    let mut s: Vec<String> = motors
        .iter()
        .take(MAX_LISTED)
        .map(ToString::to_string)
        .collect();
    if motors.len() > MAX_LISTED {
        s.push(format!("and {} more", motors.len() - MAX_LISTED));
    }
    s.join(", ")
}

/// The motors of a catalogue or a results file, for lookups by name.
#[derive(Debug, Clone, Copy)]
pub struct Among<'a, M> {
    /// The motors, in their order.
    pub motors: &'a [M],
    /// The catalogue folder or results file they come from (named in messages).
    pub within: &'a Path,
}

/// What a name matches ([`Among::matching`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Matches {
    /// Indices of the motors matched at the first step that matched any (empty: none did).
    pub hits: Vec<usize>,
    /// That step.
    pub by: Option<MatchedBy>,
    /// The motors looked among (all, or the manufacturer's).
    pub pool: Vec<usize>,
}

/// A lookup step: does the motor match the normalised query?
type MatchFn<M> = fn(&M, &str) -> bool;

impl<'a, M: MotorNames> Among<'a, M> {
    /// Motors `motors` of `within`.
    pub fn new(motors: &'a [M], within: &'a Path) -> Self {
        Self { motors, within }
    }

    /// Display names of the manufacturers, sorted, without duplicates.
    #[must_use]
    pub fn manufacturers(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .motors
            .iter()
            .map(|m| m.manufacturer().to_owned())
            .collect();
        names.sort();
        names.dedup();
        names
    }

    /// Indices of the motors of `manufacturer`, in order.
    ///
    /// # Errors
    /// [`LookupError::NoManufacturer`] naming the manufacturers there are.
    pub fn of_manufacturer(&self, manufacturer: &str) -> Result<Vec<usize>, LookupError> {
        let hits: Vec<usize> = (0..self.motors.len())
            .filter(|&i| made_by(&self.motors[i], manufacturer))
            .collect();
        if hits.is_empty() {
            return Err(LookupError::NoManufacturer {
                given: manufacturer.to_owned(),
                within: self.within.to_owned(),
                known: self.manufacturers(),
            });
        }
        Ok(hits)
    }

    /// What a name matches: the motors of the first lookup step that matches any.
    ///
    /// # Errors
    /// [`LookupError::EmptyName`]; [`LookupError::NoManufacturer`] for a manufacturer with no
    /// motor here.
    pub fn matching(
        &self,
        query: &str,
        manufacturer: Option<&str>,
    ) -> Result<Matches, LookupError> {
        let q = norm_name(query);
        if q.is_empty() {
            return Err(LookupError::EmptyName);
        }
        let pool = match manufacturer {
            Some(m) => self.of_manufacturer(m)?,
            None => (0..self.motors.len()).collect(),
        };
        let steps: [(MatchedBy, MatchFn<M>); 3] = [
            (MatchedBy::Designation, |m, q| {
                norm_name(m.designation()) == q
            }),
            (MatchedBy::CommonName, |m, q| {
                norm_name(m.common_name()) == q
            }),
            (MatchedBy::DesignationPrefix, |m, q| {
                norm_name(m.designation()).starts_with(q)
            }),
        ];
        for (by, matches) in steps {
            let hits: Vec<usize> = pool
                .iter()
                .copied()
                .filter(|&i| matches(&self.motors[i], &q))
                .collect();
            if !hits.is_empty() {
                return Ok(Matches {
                    hits,
                    by: Some(by),
                    pool,
                });
            }
        }
        Ok(Matches {
            hits: Vec::new(),
            by: None,
            pool,
        })
    }

    /// The index of the one motor `query` means, among the motors of `manufacturer` if given.
    ///
    /// # Errors
    /// [`LookupError::Ambiguous`] (listing the matches and how to choose),
    /// [`LookupError::NotFound`] (listing the closest names), [`LookupError::EmptyName`],
    /// [`LookupError::NoManufacturer`].
    pub fn find(&self, query: &str, manufacturer: Option<&str>) -> Result<usize, LookupError> {
        let Matches { hits, by, pool } = self.matching(query, manufacturer)?;
        match (hits.as_slice(), by) {
            ([one], _) => Ok(*one),
            ([], _) | (_, None) => Err(self.not_found(query, manufacturer, &pool)),
            (many, Some(matched_by)) => Err(self.ambiguous(query, manufacturer, matched_by, many)),
        }
    }

    /// The indices of the motors `names` mean (each as [`Among::find`]), in order without
    /// duplicates; with no names, every motor of `manufacturer` (all motors without one).
    ///
    /// # Errors
    /// The first name's [`LookupError`], or [`LookupError::NoManufacturer`].
    pub fn select(
        &self,
        names: &[String],
        manufacturer: Option<&str>,
    ) -> Result<Vec<usize>, LookupError> {
        if names.is_empty() {
            return match manufacturer {
                Some(m) => self.of_manufacturer(m),
                None => Ok((0..self.motors.len()).collect()),
            };
        }
        let mut found = names
            .iter()
            .map(|n| self.find(n, manufacturer))
            .collect::<Result<Vec<usize>, _>>()?;
        found.sort_unstable();
        found.dedup();
        Ok(found)
    }

    fn ambiguous(
        &self,
        query: &str,
        manufacturer: Option<&str>,
        matched_by: MatchedBy,
        hits: &[usize],
    ) -> LookupError {
        let hit = |i: usize| &self.motors[hits[i]];
        let one_maker = (0..hits.len()).all(|i| hit(i).manufacturer() == hit(0).manufacturer());
        let same_name = (0..hits.len())
            .all(|i| norm_name(hit(i).designation()) == norm_name(hit(0).designation()));
        let hint = if same_name && !one_maker && manufacturer.is_none() {
            Hint::NameManufacturer
        } else if one_maker || manufacturer.is_some() {
            Hint::FullDesignation
        } else {
            Hint::FullDesignationOrManufacturer
        };
        LookupError::Ambiguous {
            query: query.to_owned(),
            manufacturer: manufacturer.map(str::to_owned),
            matched_by,
            candidates: hits
                .iter()
                .map(|&i| Candidate::of(&self.motors[i]))
                .collect(),
            hint,
        }
    }

    fn not_found(&self, query: &str, manufacturer: Option<&str>, pool: &[usize]) -> LookupError {
        let q: String = norm_name(query).chars().take(MAX_COMPARED_CHARS).collect();
        // Fewest edits to the designation or common name, then the closest length.
        let mut scored: Vec<((usize, usize), &M)> = pool
            .iter()
            .map(|&i| {
                let m = &self.motors[i];
                let des = norm_name(m.designation());
                let d = edit_distance(&q, &des).min(edit_distance(&q, &norm_name(m.common_name())));
                ((d, des.chars().count().abs_diff(q.chars().count())), m)
            })
            .collect();
        scored.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then_with(|| a.1.designation().cmp(b.1.designation()))
        });
        LookupError::NotFound {
            query: shown(query),
            manufacturer: manufacturer.map(str::to_owned),
            within: self.within.to_owned(),
            closest: scored
                .iter()
                .take(CLOSEST)
                .map(|(_, m)| Candidate::of(*m))
                .collect(),
        }
    }
}

/// Levenshtein distance on characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// A guide's entries are looked up by their motors' names (`GuideResult.find` in Python).
impl MotorNames for rocketgram_core::guide::GuideEntry {
    fn designation(&self) -> &str {
        &self.motor.designation
    }
    fn common_name(&self) -> &str {
        &self.motor.common_name
    }
    fn manufacturer(&self) -> &str {
        &self.motor.manufacturer
    }
    fn manufacturer_names(&self) -> Vec<&str> {
        vec![&self.motor.manufacturer, &self.motor.manufacturer_abbrev]
    }
}

/// A motor's names on their own (e.g. of a results-file record).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MotorName {
    /// Designation.
    pub designation: String,
    /// Common name.
    pub common_name: String,
    /// Manufacturer.
    pub manufacturer: String,
    /// Manufacturer abbreviation.
    pub manufacturer_abbrev: String,
}

impl MotorNames for MotorName {
    fn designation(&self) -> &str {
        &self.designation
    }
    fn common_name(&self) -> &str {
        &self.common_name
    }
    fn manufacturer(&self) -> &str {
        &self.manufacturer
    }
    fn manufacturer_names(&self) -> Vec<&str> {
        vec![&self.manufacturer, &self.manufacturer_abbrev]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motor(designation: &str, common_name: &str, manufacturer: &str) -> MotorName {
        MotorName {
            designation: designation.to_owned(),
            common_name: common_name.to_owned(),
            manufacturer: manufacturer.to_owned(),
            manufacturer_abbrev: manufacturer.chars().take(2).collect(),
        }
    }

    #[test]
    fn normalisation() {
        assert_eq!(norm_name(" j350w-old "), "J350WOLD");
        assert_eq!(
            norm_manufacturer("Public Missiles, Ltd."),
            norm_manufacturer("Public Missiles Ltd")
        );
        assert_eq!(
            norm_manufacturer("R.A.T.T. Works"),
            norm_manufacturer("RATT Works")
        );
    }

    #[test]
    fn a_huge_name_is_cut_in_the_search_and_the_message() {
        let motors = [
            motor("J350W", "J350", "AeroTech"),
            motor("C6", "C6", "Estes"),
        ];
        let among = Among::new(&motors, Path::new("here"));
        let huge = format!("J350X{}", "Q".repeat(100_000));
        let err = among.find(&huge, None).unwrap_err();
        let LookupError::NotFound { query, closest, .. } = &err else {
            panic!("{err}")
        };
        // The first 64 characters, then an ellipsis; the closest names are still offered.
        assert_eq!(query.chars().count(), MAX_COMPARED_CHARS + 1);
        assert!(
            query.starts_with("J350XQQ") && query.ends_with('…'),
            "{query}"
        );
        assert_eq!(closest.len(), 2);
        assert!(err.to_string().len() < 300, "{err}");
        assert_eq!(shown("J350W"), "J350W");
    }

    #[test]
    fn levenshtein() {
        assert_eq!(edit_distance("J350W", "J350W"), 0);
        assert_eq!(edit_distance("J35W", "J350W"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    /// The steps in order, the hints, and the closest names, on a hand-made list.
    #[test]
    fn steps_hints_and_closest_names() {
        let motors = [
            motor("J350W", "J350", "AeroTech"),
            motor("J350W-OLD", "J350", "AeroTech"),
            motor("C6", "C6", "Estes"),
            motor("C6", "C6", "Quest"),
            motor("H128W", "H128", "AeroTech"),
        ];
        let among = Among::new(&motors, Path::new("here"));
        // Exact designation beats the prefix J350W-OLD.
        assert_eq!(among.find("j350w", None), Ok(0));
        // Prefix step: H128W from "H12".
        assert_eq!(among.find("H1-2", None), Ok(4));
        // One designation of two manufacturers: name the manufacturer.
        let err = among.find("C6", None).unwrap_err();
        assert!(
            matches!(&err, LookupError::Ambiguous { hint: Hint::NameManufacturer,
                matched_by: MatchedBy::Designation, candidates, .. } if candidates.len() == 2),
            "{err:?}"
        );
        assert_eq!(
            err.to_string(),
            "`C6` is ambiguous: 2 motors match by designation: C6 (Estes), C6 (Quest); name the \
             manufacturer to choose one"
        );
        assert_eq!(among.find("C6", Some("quest")), Ok(3));
        // Two names of one manufacturer by common name: give the full designation.
        let err = among.find("J350", None).unwrap_err();
        assert!(
            matches!(
                &err,
                LookupError::Ambiguous {
                    hint: Hint::FullDesignation,
                    matched_by: MatchedBy::CommonName,
                    ..
                }
            ),
            "{err:?}"
        );
        // Nothing: the closest names, closest first (one edit, then two).
        let err = among.find("J35W", None).unwrap_err();
        let LookupError::NotFound { closest, .. } = &err else {
            panic!("{err:?}")
        };
        assert_eq!(closest[0].designation, "J350W");
        assert!(
            err.to_string()
                .starts_with("no motor named `J35W` in here; closest: J350W")
        );
        assert_eq!(among.find(" - ", None), Err(LookupError::EmptyName));
        let err = among.find("C6", Some("Acme")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "no manufacturer `Acme` in here; known: AeroTech, Estes, Quest"
        );
        // Selections: in order, without duplicates.
        let names = ["H128W".to_owned(), "j350w".to_owned(), "H128W".to_owned()];
        assert_eq!(among.select(&names, None), Ok(vec![0, 4]));
        assert_eq!(among.select(&[], Some("AE")), Ok(vec![0, 1, 4]));
    }
}
