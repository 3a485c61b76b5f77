//! Named choices: the words a user types for a method, a preset, a home rule, a plane or a
//! frame. Each is parsed ([`std::str::FromStr`]) and printed ([`std::fmt::Display`]) here in
//! the core, from one table per type ([`Choice::ALL`] and [`Choice::name`]), so that the
//! command line, the logs and the Python binding spell it the same way.
//!
//! ```
//! use ur5_core::Choice;
//! use ur5_core::control::Method;
//!
//! let method: Method = "tj".parse().unwrap();
//! assert_eq!(method, Method::TransposeJacobian);
//! assert_eq!(method.to_string(), "tj");
//! assert_eq!(Method::names(), ["ik", "rr", "tj", "dls"]);
//! let bad = "xy".parse::<Method>().unwrap_err();
//! assert_eq!(bad.to_string(), "method: expected 'ik', 'rr', 'tj' or 'dls', got 'xy'");
//! ```

use crate::{Error, Result};

/// A choice among a fixed set of named values.
pub trait Choice: Copy + PartialEq + 'static {
    /// What the choice is, as an error message names it: `method`, `preset`, ….
    const WHAT: &'static str;
    /// Every value, in the order they are listed to people.
    const ALL: &'static [Self];

    /// Its word: what a user types and what is printed.
    fn name(self) -> &'static str;

    /// One line for people saying what it does (shown by `--help`).
    fn describe(self) -> &'static str;

    /// The words of [`Self::ALL`], in order.
    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|c| c.name()).collect()
    }

    /// The words quoted and listed for a message: `'ik', 'rr', 'tj' or 'dls'`.
    fn listed() -> String {
        listed(&Self::names())
    }

    /// The value whose word is `word`, or [`Error::UnknownChoice`] listing the words.
    fn from_name(word: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|c| c.name() == word)
            .ok_or_else(|| Error::UnknownChoice {
                what: Self::WHAT,
                got: word.to_owned(),
                expected: Self::listed(),
            })
    }
}

/// `'a', 'b' or 'c'`: the words quoted, the last joined by "or".
fn listed(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|w| format!("'{w}'")).collect();
    match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.clone(),
        None => String::new(),
    }
}

/// `FromStr` and `Display` of a [`Choice`] by its table.
macro_rules! choice_words {
    ($type:ty) => {
        impl std::str::FromStr for $type {
            type Err = $crate::Error;

            fn from_str(word: &str) -> $crate::Result<Self> {
                <Self as $crate::Choice>::from_name(word)
            }
        }

        impl std::fmt::Display for $type {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::Choice::name(*self))
            }
        }
    };
}
pub(crate) use choice_words;

#[cfg(test)]
mod tests {
    use super::listed;

    #[test]
    fn words_are_listed_with_or() {
        assert_eq!(listed(&["a"]), "'a'");
        assert_eq!(listed(&["a", "b"]), "'a' or 'b'");
        assert_eq!(listed(&["a", "b", "c"]), "'a', 'b' or 'c'");
    }
}
