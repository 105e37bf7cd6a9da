//! Option names: the library's option enums in, `FromStr`, `Display` and their list of names out
//! (what the CLI offers as choices and the Python bindings accept as strings).

use std::fmt;

/// An option enum whose every variant has one lower-case name.
pub trait Named: Sized + Copy + PartialEq + 'static {
    /// What the option is called in messages ("shading mode").
    const WHAT: &'static str;
    /// Every variant with its name, in the order they are offered.
    const NAMES: &'static [(&'static str, Self)];

    /// This variant's name.
    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, v)| *v == self)
            .map(|(n, _)| *n)
            .unwrap_or("?")
    }

    /// The variant called `s` (ASCII case ignored).
    fn from_name(s: &str) -> Result<Self, UnknownName> {
        Self::NAMES
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(s))
            .map(|(_, v)| *v)
            .ok_or_else(|| UnknownName {
                what: Self::WHAT,
                given: s.to_string(),
                expected: Self::NAMES.iter().map(|(n, _)| *n).collect(),
            })
    }
}

/// A name that is none of an option's names.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct UnknownName {
    /// The option ("shading mode").
    pub what: &'static str,
    /// What was given.
    pub given: String,
    /// The names there are.
    pub expected: Vec<&'static str>,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} '{}' (expected one of: {})",
            self.what,
            self.given,
            self.expected.join(", ")
        )
    }
}

/// Implements [`Named`], `FromStr` and `Display` for an enum from a list of `Variant => "name"`.
macro_rules! named_enum {
    ($t:ident, $what:literal, { $($v:ident => $n:literal),+ $(,)? }) => {
        impl $crate::named::Named for $t {
            const WHAT: &'static str = $what;
            const NAMES: &'static [(&'static str, Self)] = &[$(($n, $t::$v)),+];
        }
        impl std::str::FromStr for $t {
            type Err = $crate::named::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$t as $crate::named::Named>::from_name(s)
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::named::Named::name(*self))
            }
        }
    };
}
pub(crate) use named_enum;
