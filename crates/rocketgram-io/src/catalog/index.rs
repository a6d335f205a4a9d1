//! Looking motors up: by manufacturer, designation, common name, class, diameter, and by a name
//! typed on the command line ([`Catalog::find`]).

use std::collections::{BTreeMap, HashMap};

use rocketgram_core::ImpulseClass;

use super::{Catalog, CatalogMotor};
use crate::error::{Error, Result};

/// Two diameters within this many mm are the same motor mount (files say `38`, `38.1`, `1.5in`).
pub const DIAMETER_TOLERANCE_MM: f64 = 0.6;

/// How many candidates an ambiguity or not-found message lists.
const MAX_LISTED: usize = 12;

/// A selection of motors; every criterion that is set must match.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Filter {
    /// Manufacturer name, abbreviation or folder (case-insensitive).
    pub manufacturer: Option<String>,
    /// Impulse class.
    pub class: Option<ImpulseClass>,
    /// Diameter, mm, within [`DIAMETER_TOLERANCE_MM`].
    pub diameter_mm: Option<f64>,
}

impl Filter {
    /// Whether `motor` passes.
    #[must_use]
    pub fn matches(&self, motor: &CatalogMotor) -> bool {
        self.manufacturer
            .as_deref()
            .is_none_or(|m| motor.has_manufacturer(m))
            && self.class.is_none_or(|c| motor.impulse_class == c)
            && self
                .diameter_mm
                .is_none_or(|d| (motor.diameter_mm - d).abs() <= DIAMETER_TOLERANCE_MM)
    }
}

/// Normalised motor name for lookups: upper case, without `-`, `_` and blanks.
pub(crate) fn norm_name(s: &str) -> String {
    s.chars()
        .filter(|c| !matches!(c, '-' | '_') && !c.is_whitespace())
        .flat_map(char::to_uppercase)
        .collect()
}

/// Normalised manufacturer for lookups: lower-case letters and digits only, so that
/// `Public Missiles Ltd` = `Public Missiles, Ltd.` and `RATT Works` = `R.A.T.T. Works`.
pub(crate) fn norm_manufacturer(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// A lookup step of [`Catalog::find_in`]: does the motor match the normalised query?
type MatchFn = fn(&CatalogMotor, &str) -> bool;

/// Motor indices by normalised key.
#[derive(Debug, Default)]
pub(super) struct Index {
    designation: HashMap<String, Vec<usize>>,
    common_name: HashMap<String, Vec<usize>>,
    manufacturer: HashMap<String, Vec<usize>>,
    class: BTreeMap<ImpulseClass, Vec<usize>>,
}

impl Index {
    pub(super) fn build(motors: &[CatalogMotor]) -> Self {
        let mut index = Self::default();
        for (i, m) in motors.iter().enumerate() {
            index
                .designation
                .entry(norm_name(&m.designation))
                .or_default()
                .push(i);
            index
                .common_name
                .entry(norm_name(&m.common_name))
                .or_default()
                .push(i);
            let mut makers = vec![
                norm_manufacturer(&m.manufacturer),
                norm_manufacturer(&m.manufacturer_abbrev),
                norm_manufacturer(&m.folder),
            ];
            makers.sort();
            makers.dedup();
            for key in makers.into_iter().filter(|k| !k.is_empty()) {
                index.manufacturer.entry(key).or_default().push(i);
            }
            index.class.entry(m.impulse_class).or_default().push(i);
        }
        index
    }
}

impl Catalog {
    fn pick<'a>(&'a self, hits: Option<&'a Vec<usize>>) -> Vec<&'a CatalogMotor> {
        hits.map(|v| v.iter().filter_map(|&i| self.motors.get(i)).collect())
            .unwrap_or_default()
    }

    /// Motors of a manufacturer: name, abbreviation or folder name, case, punctuation and blanks
    /// ignored (`aerotech`, `AMW`, `Public Missiles Ltd`, `R.A.T.T. Works`).
    #[must_use]
    pub fn by_manufacturer(&self, manufacturer: &str) -> Vec<&CatalogMotor> {
        self.pick(
            self.index
                .manufacturer
                .get(&norm_manufacturer(manufacturer)),
        )
    }

    /// Motors with this designation (case-insensitive, `-` ignored); several manufacturers may
    /// use the same one.
    #[must_use]
    pub fn by_designation(&self, designation: &str) -> Vec<&CatalogMotor> {
        self.pick(self.index.designation.get(&norm_name(designation)))
    }

    /// Motors with this common name (`J350`; case-insensitive, `-` ignored).
    #[must_use]
    pub fn by_common_name(&self, common_name: &str) -> Vec<&CatalogMotor> {
        self.pick(self.index.common_name.get(&norm_name(common_name)))
    }

    /// Motors of an impulse class.
    #[must_use]
    pub fn by_class(&self, class: ImpulseClass) -> Vec<&CatalogMotor> {
        self.pick(self.index.class.get(&class))
    }

    /// Motors whose diameter is within [`DIAMETER_TOLERANCE_MM`] of `diameter_mm`.
    #[must_use]
    pub fn by_diameter(&self, diameter_mm: f64) -> Vec<&CatalogMotor> {
        self.select(&Filter {
            diameter_mm: Some(diameter_mm),
            ..Filter::default()
        })
    }

    /// Motors passing `filter`, in catalogue order.
    #[must_use]
    pub fn select(&self, filter: &Filter) -> Vec<&CatalogMotor> {
        self.motors.iter().filter(|m| filter.matches(m)).collect()
    }

    /// The one motor a name typed by a user means; see [`Catalog::find_in`].
    ///
    /// # Errors
    /// [`Error::MotorLookup`] when nothing or several motors match.
    pub fn find(&self, query: &str) -> Result<&CatalogMotor> {
        self.find_in(query, None)
    }

    /// The one motor `query` means, among the motors of `manufacturer` if given.
    ///
    /// Tried in order, the first step with any match wins: exact designation (case-insensitive,
    /// `-` ignored), then common name, then designations starting with `query`.
    ///
    /// # Errors
    /// [`Error::MotorLookup`]: several matches (the message lists them with their manufacturers
    /// and says how to choose), no match (the message lists the closest names), or an unknown
    /// manufacturer.
    pub fn find_in(&self, query: &str, manufacturer: Option<&str>) -> Result<&CatalogMotor> {
        let q = norm_name(query);
        if q.is_empty() {
            return Err(Error::MotorLookup("empty motor name".to_owned()));
        }
        let pool: Vec<&CatalogMotor> = match manufacturer {
            Some(m) => {
                let pool = self.by_manufacturer(m);
                if pool.is_empty() {
                    return Err(self.no_manufacturer(m));
                }
                pool
            }
            None => self.motors.iter().collect(),
        };
        let steps: [(&str, MatchFn); 3] = [
            ("designation", |m, q| norm_name(&m.designation) == q),
            ("common name", |m, q| norm_name(&m.common_name) == q),
            ("designation prefix", |m, q| {
                norm_name(&m.designation).starts_with(q)
            }),
        ];
        for (what, matches) in steps {
            let hits: Vec<&CatalogMotor> =
                pool.iter().copied().filter(|m| matches(m, &q)).collect();
            match hits.as_slice() {
                [] => {}
                [one] => return Ok(one),
                many => return Err(ambiguous(query, what, many, manufacturer)),
            }
        }
        Err(not_found(query, &q, &pool, manufacturer))
    }

    /// The motors of a batch run, in catalogue order without duplicates: each of `names` (looked
    /// up as [`Catalog::find_in`] does, among `filter.manufacturer`'s motors if given), or, when
    /// `names` is empty, every motor passing `filter`.
    ///
    /// # Errors
    /// [`Error::MotorLookup`]: a name that matches nothing or several motors, an unknown
    /// manufacturer, or a filter that no motor passes.
    pub fn selection(&self, names: &[String], filter: &Filter) -> Result<Vec<&CatalogMotor>> {
        let manufacturer = filter.manufacturer.as_deref();
        if names.is_empty() {
            if let Some(m) = manufacturer {
                self.check_manufacturer(m)?;
            }
            let chosen = self.select(filter);
            if chosen.is_empty() {
                return Err(Error::MotorLookup(
                    "no motor in the catalogue matches the selection".to_owned(),
                ));
            }
            return Ok(chosen);
        }
        let mut positions = Vec::with_capacity(names.len());
        for name in names {
            let m = self.find_in(name, manufacturer)?;
            positions.extend(self.motors.iter().position(|x| std::ptr::eq(x, m)));
        }
        positions.sort_unstable();
        positions.dedup();
        Ok(positions.iter().map(|&i| &self.motors[i]).collect())
    }

    /// Whether the catalogue has motors of `manufacturer` (name, abbreviation or folder).
    ///
    /// # Errors
    /// [`Error::MotorLookup`] naming the manufacturers it does have.
    pub fn check_manufacturer(&self, manufacturer: &str) -> Result<()> {
        if self.by_manufacturer(manufacturer).is_empty() {
            Err(self.no_manufacturer(manufacturer))
        } else {
            Ok(())
        }
    }

    /// The lookup error for a manufacturer the catalogue does not have.
    fn no_manufacturer(&self, given: &str) -> Error {
        Error::MotorLookup(format!(
            "no manufacturer `{given}` in the catalogue; known: {}",
            self.manufacturer_names().join(", ")
        ))
    }

    /// Display names of all manufacturers, sorted.
    #[must_use]
    pub fn manufacturer_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.motors.iter().map(|m| m.manufacturer.clone()).collect();
        names.sort();
        names.dedup();
        names
    }
}

fn list(motors: &[&CatalogMotor]) -> String {
    let mut s: Vec<String> = motors
        .iter()
        .take(MAX_LISTED)
        .map(|m| format!("{} ({})", m.designation, m.manufacturer))
        .collect();
    if motors.len() > MAX_LISTED {
        s.push(format!("and {} more", motors.len() - MAX_LISTED));
    }
    s.join(", ")
}

fn ambiguous(query: &str, what: &str, hits: &[&CatalogMotor], manufacturer: Option<&str>) -> Error {
    let one_maker = hits.iter().all(|m| m.manufacturer == hits[0].manufacturer);
    let same_name = hits
        .iter()
        .all(|m| norm_name(&m.designation) == norm_name(&hits[0].designation));
    let hint = if same_name && !one_maker && manufacturer.is_none() {
        "choose one with --manufacturer NAME".to_owned()
    } else if one_maker || manufacturer.is_some() {
        "give the full designation".to_owned()
    } else {
        "give the full designation, or --manufacturer NAME".to_owned()
    };
    let within = manufacturer.map_or(String::new(), |m| format!(" of {m}"));
    Error::MotorLookup(format!(
        "`{query}` is ambiguous: {} motors{within} match by {what}: {}; {hint}",
        hits.len(),
        list(hits)
    ))
}

fn not_found(query: &str, q: &str, pool: &[&CatalogMotor], manufacturer: Option<&str>) -> Error {
    // Fewest edits to the designation or common name, then the closest length.
    let mut scored: Vec<((usize, usize), &CatalogMotor)> = pool
        .iter()
        .map(|m| {
            let des = norm_name(&m.designation);
            let d = edit_distance(q, &des).min(edit_distance(q, &norm_name(&m.common_name)));
            ((d, des.chars().count().abs_diff(q.chars().count())), *m)
        })
        .collect();
    scored.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then_with(|| a.1.designation.cmp(&b.1.designation))
    });
    let closest: Vec<&CatalogMotor> = scored.iter().take(5).map(|(_, m)| *m).collect();
    let within = manufacturer.map_or(String::new(), |m| format!(" of {m}"));
    Error::MotorLookup(format!(
        "no motor{within} named `{query}`; closest: {}",
        list(&closest)
    ))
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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn levenshtein() {
        assert_eq!(edit_distance("J350W", "J350W"), 0);
        assert_eq!(edit_distance("J35W", "J350W"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
