//! One module per subcommand: parsed arguments in, an exit code (or an error) out.

pub mod bench;
pub mod course;
pub mod diff;
pub mod generate;
pub mod info;
pub mod movie;
pub mod render;
pub mod stages;
