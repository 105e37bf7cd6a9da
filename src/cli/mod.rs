//! One module per subcommand: parsed arguments in, an exit code (or an error) out.

pub mod bench;
pub mod convert;
pub mod course;
pub mod diff;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod generate;
pub mod info;
pub mod inputs;
pub mod movie;
pub mod output;
pub mod render;
pub mod stages;

use clap::builder::TypedValueParser;
use meshshot_core::named::Named;

/// A clap parser for one of the library's named option enums: its names are the choices.
pub fn named<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    clap::builder::PossibleValuesParser::new(T::NAMES.iter().map(|(n, _)| *n))
        .map(|s: String| T::from_name(&s).expect("clap accepted one of the listed names"))
}
