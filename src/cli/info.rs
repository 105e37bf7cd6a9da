//! `meshshot info FILE`: a mesh file (legacy VTK, or the course's `.txt` triangles) in, its
//! report on stdout and exit code 0 out; a file that cannot be read is an error (exit 2).

use std::path::PathBuf;

/// Arguments of `meshshot info`.
#[derive(clap::Args)]
pub struct InfoArgs {
    /// The mesh file: legacy VTK (`.vtk`, ASCII or BINARY) or the course's triangle text
    /// (`.txt`); `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub input: PathBuf,
}

pub fn run(args: InfoArgs) -> anyhow::Result<i32> {
    let mesh = super::output::read_mesh(&args.input)?;
    print!("{}", meshshot_core::info::describe(&mesh));
    Ok(0)
}
