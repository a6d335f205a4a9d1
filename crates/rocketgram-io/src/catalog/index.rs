//! Looking motors up: by manufacturer, designation, common name, class, diameter, and by a name
//! typed on the command line ([`Catalog::find`]).

use std::collections::{BTreeMap, HashMap};

use rocketgram_core::ImpulseClass;

use super::{Catalog, CatalogMotor};
use crate::error::Result;
use crate::lookup::{Among, LookupError, norm_manufacturer, norm_name};

/// Two diameters within this many mm are the same motor mount (files say `38`, `38.1`, `1.5in`).
pub const DIAMETER_TOLERANCE_MM: f64 = 0.6;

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

    /// The motors, for lookups by name ([`crate::lookup`]).
    #[must_use]
    pub fn among(&self) -> Among<'_, CatalogMotor> {
        Among::new(&self.motors, &self.root)
    }

    /// The one motor a name typed by a user means; see [`Catalog::find_in`].
    ///
    /// # Errors
    /// [`Error::MotorLookup`](crate::Error::MotorLookup) when nothing or several motors match.
    pub fn find(&self, query: &str) -> Result<&CatalogMotor> {
        self.find_in(query, None)
    }

    /// The one motor `query` means, among the motors of `manufacturer` if given, by the rule
    /// of [`crate::lookup`]: exact designation, then common name, then designations starting
    /// with `query`.
    ///
    /// # Errors
    /// [`Error::MotorLookup`](crate::Error::MotorLookup): several matches (listing them and how to choose), no match
    /// (listing the closest names), or a manufacturer without motors here.
    pub fn find_in(&self, query: &str, manufacturer: Option<&str>) -> Result<&CatalogMotor> {
        let i = self.among().find(query, manufacturer)?;
        Ok(&self.motors[i])
    }

    /// The motors of a batch run, in catalogue order without duplicates: each of `names` (looked
    /// up as [`Catalog::find_in`] does, among `filter.manufacturer`'s motors if given), or, when
    /// `names` is empty, every motor passing `filter`.
    ///
    /// # Errors
    /// [`Error::MotorLookup`](crate::Error::MotorLookup): a name that matches nothing or several motors, an unknown
    /// manufacturer, or a filter that no motor passes.
    pub fn selection(&self, names: &[String], filter: &Filter) -> Result<Vec<&CatalogMotor>> {
        let manufacturer = filter.manufacturer.as_deref();
        if names.is_empty() {
            if let Some(m) = manufacturer {
                self.check_manufacturer(m)?;
            }
            let chosen = self.select(filter);
            if chosen.is_empty() {
                return Err(LookupError::EmptySelection {
                    within: self.root.clone(),
                }
                .into());
            }
            return Ok(chosen);
        }
        let found = self.among().select(names, manufacturer)?;
        Ok(found.into_iter().map(|i| &self.motors[i]).collect())
    }

    /// Whether the catalogue has motors of `manufacturer` (name, abbreviation or folder).
    ///
    /// # Errors
    /// [`Error::MotorLookup`](crate::Error::MotorLookup) naming the manufacturers it does have.
    pub fn check_manufacturer(&self, manufacturer: &str) -> Result<()> {
        if self.by_manufacturer(manufacturer).is_empty() {
            self.among().of_manufacturer(manufacturer)?;
        }
        Ok(())
    }

    /// Display names of all manufacturers, sorted.
    #[must_use]
    pub fn manufacturer_names(&self) -> Vec<String> {
        self.among().manufacturers()
    }
}
