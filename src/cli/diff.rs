//! `meshshot diff A B`: two image files in, a one-line report and exit code out
//! (0 identical, 1 different, including different sizes; 2 error).

use anyhow::Context;
use meshshot_core::diff::{diff_image, diff_images, SizeMismatch};
use meshshot_core::io::image::{read_image, write_image, PngCompression};
use std::path::PathBuf;

/// Arguments of `meshshot diff`.
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 identical, 1 different (images of different sizes differ), 2 error.\nReads PNG and PNM (P6, P5, and ASCII P3, P2).\nExample: meshshot diff mine.png allTriangles.png --diff-image d.png"
)]
pub struct DiffArgs {
    /// First image (PNG or PNM).
    pub a: PathBuf,
    /// Second image (PNG or PNM).
    pub b: PathBuf,
    /// Write a picture of the differences (differing pixels in red; same sizes only), .png or
    /// .pnm, in a folder that exists.
    #[arg(long, value_name = "FILE")]
    pub diff_image: Option<PathBuf>,
}

pub fn run(args: DiffArgs) -> anyhow::Result<i32> {
    if let Some(path) = &args.diff_image {
        super::output::check_image_output(path)?;
    }
    let a = read_image(&args.a)?;
    let b = read_image(&args.b)?;
    let report = match diff_images(&a, &b) {
        Ok(r) => r,
        Err(SizeMismatch(aw, ah, bw, bh)) => {
            println!(
                "the images differ in size: {} is {aw}x{ah}, {} is {bw}x{bh}",
                args.a.display(),
                args.b.display()
            );
            if args.diff_image.is_some() {
                eprintln!("note: no diff image for images of different sizes");
            }
            return Ok(1);
        }
    };
    println!("{report}");
    if let Some(path) = &args.diff_image {
        write_image(&diff_image(&a, &b), path, PngCompression::Fast)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(if report.identical() { 0 } else { 1 })
}
