//! The core's named choices as clap arguments: their words are the possible values (with each
//! one's description in `--help`), and the core parses them.

use std::ffi::OsStr;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use ur5_core::Choice;

/// A clap value parser for a [`Choice`], offering `values` (all of them, or a subset).
#[derive(Clone)]
pub struct ChoiceParser<T: 'static> {
    values: &'static [T],
}

/// A parser offering every value of `T`.
pub fn choice<T: Choice>() -> ChoiceParser<T> {
    ChoiceParser { values: T::ALL }
}

/// A parser offering only `values`.
pub fn choice_of<T: Choice>(values: &'static [T]) -> ChoiceParser<T> {
    ChoiceParser { values }
}

impl<T: Choice> ChoiceParser<T> {
    fn possible(&self) -> impl Iterator<Item = PossibleValue> + '_ {
        self.values
            .iter()
            .map(|v| PossibleValue::new(v.name()).help(v.describe()))
    }
}

impl<T: Choice + Send + Sync> TypedValueParser for ChoiceParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        // clap's own parser gives the usual "invalid value … [possible values: …]" error.
        let word = PossibleValuesParser::new(self.possible()).parse_ref(cmd, arg, value)?;
        self.values
            .iter()
            .copied()
            .find(|v| v.name() == word)
            .ok_or_else(|| clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(self.possible()))
    }
}
