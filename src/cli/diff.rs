//! `meshshot diff A B`: two image files in, a one-line report and exit code out
//! (0 identical, 1 different, 2 error).

use anyhow::Context;
use meshshot_core::diff::{diff_image, diff_images};
use meshshot_core::io::image::{read_image, write_image, PngCompression};
use std::path::PathBuf;

/// Arguments of `meshshot diff`.
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 identical, 1 different, 2 error.\nExample: meshshot diff mine.png allTriangles.png --diff-image d.png"
)]
pub struct DiffArgs {
    /// First image (PNG or binary PNM).
    pub a: PathBuf,
    /// Second image (PNG or binary PNM).
    pub b: PathBuf,
    /// Write a picture of the differences (differing pixels in red).
    #[arg(long, value_name = "FILE")]
    pub diff_image: Option<PathBuf>,
}

pub fn run(args: DiffArgs) -> anyhow::Result<i32> {
    let a = read_image(&args.a)?;
    let b = read_image(&args.b)?;
    let report = diff_images(&a, &b)?;
    println!("{report}");
    if let Some(path) = &args.diff_image {
        write_image(&diff_image(&a, &b), path, PngCompression::Fast)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(if report.identical() { 0 } else { 1 })
}
