//! One spelling for every named option: the snake_case name that the command line, Python, the
//! results file and every message use (`fm`, `inverse_square`, `log`, `apex_time`, ...).
//!
//! An enum gets its name table from [`named_enum!`](crate::named_enum): [`Named::ALL`] lists
//! every value with its name and a one-line description, [`Named::name`] and `Display` print the
//! name, `FromStr` reads it back (an unknown name is [`Error::UnknownName`] listing the allowed
//! ones). Serde uses the same names (`#[serde(rename_all = "snake_case")]` on each enum; the test
//! `serde_spelling_is_the_name` checks that both agree for every value).

use crate::error::Error;

/// An enum with one name per value (see the module docs).
pub trait Named: Sized + Copy + PartialEq + 'static {
    /// The parameter these values are given for, as the user knows it (`model`, `gravity`).
    const PARAMETER: &'static str;
    /// Every value, its name and a one-line description, in declaration order.
    const ALL: &'static [(Self, &'static str, &'static str)];

    /// The value's name.
    #[must_use]
    fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(v, _, _)| *v == self)
            .map_or("", |(_, name, _)| name)
    }

    /// The value's one-line description.
    #[must_use]
    fn description(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(v, _, _)| *v == self)
            .map_or("", |(_, _, about)| about)
    }

    /// Every name, in declaration order.
    #[must_use]
    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|(_, name, _)| *name).collect()
    }

    /// The value named `name`.
    ///
    /// # Errors
    /// [`Error::UnknownName`] naming [`Self::PARAMETER`] and the allowed names.
    fn from_name(name: &str) -> Result<Self, Error> {
        Self::ALL
            .iter()
            .find(|(_, n, _)| *n == name)
            .map(|(v, _, _)| *v)
            .ok_or_else(|| Error::UnknownName {
                parameter: Self::PARAMETER,
                given: name.to_owned(),
                allowed: Self::names(),
            })
    }
}

/// Implements [`Named`], `Display` and `FromStr` for an enum from its name table:
/// `named_enum!(Model, "model", [Fm => "fm": "closed form", ...]);`.
#[macro_export]
macro_rules! named_enum {
    ($ty:ty, $parameter:literal, [$($variant:ident => $name:literal : $about:literal),+ $(,)?]) => {
        impl $crate::names::Named for $ty {
            const PARAMETER: &'static str = $parameter;
            const ALL: &'static [(Self, &'static str, &'static str)] =
                &[$((<$ty>::$variant, $name, $about)),+];
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::names::Named::name(*self))
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::Error;

            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                <$ty as $crate::names::Named>::from_name(s)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Named;
    use crate::Error;
    use crate::axis::Scale;
    use crate::flight::{FlightStatus, Model};
    use crate::gravity::GravityModel;
    use crate::nomogram::Quantity;

    /// The name table and serde agree value by value, and every name reads back.
    fn check<T: Named + serde::Serialize + serde::de::DeserializeOwned + std::fmt::Debug>() {
        for &(value, name, about) in T::ALL {
            assert_eq!(value.name(), name);
            assert!(!about.is_empty(), "{name} has no description");
            assert_eq!(T::from_name(name).unwrap(), value);
            let json = serde_json::to_string(&value).unwrap();
            assert_eq!(json, format!("\"{name}\""), "serde spelling of {value:?}");
            assert_eq!(serde_json::from_str::<T>(&json).unwrap(), value);
        }
    }

    #[test]
    fn serde_spelling_is_the_name() {
        check::<Model>();
        check::<GravityModel>();
        check::<Scale>();
        check::<Quantity>();
        check::<FlightStatus>();
    }

    /// Results files of schema version 1 spelled the flight-config enums in `CamelCase`.
    #[test]
    fn version_1_spellings_still_read() {
        let model: Model = serde_json::from_str("\"Atmosphere\"").unwrap();
        assert_eq!(model, Model::Atmosphere);
        let gravity: GravityModel = serde_json::from_str("\"InverseSquare\"").unwrap();
        assert_eq!(gravity, GravityModel::InverseSquare);
    }

    #[test]
    fn unknown_names_list_the_allowed_ones() {
        let err = "rk45".parse::<Model>().unwrap_err();
        assert_eq!(
            err,
            Error::UnknownName {
                parameter: "model",
                given: "rk45".to_owned(),
                allowed: vec!["fm", "curve", "atmosphere"],
            }
        );
        assert_eq!(
            err.to_string(),
            "model = \"rk45\" is not one of: fm, curve, atmosphere"
        );
        assert_eq!("inverse_square".parse(), Ok(GravityModel::InverseSquare));
        assert_eq!(Scale::Log.to_string(), "log");
    }
}
