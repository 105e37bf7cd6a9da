//! Shared test helpers: finding ../shared/refdata through MESHSHOT_REFDATA, exact image
//! comparison with a report and, on failure, the actual and diff images under target/.
#![allow(dead_code)]

use meshshot_core::diff::{diff_image, diff_images, DiffReport};
use meshshot_core::io::image::{read_image, write_image, PngCompression, RgbImage};
use meshshot_core::Framebuffer;
use std::path::PathBuf;

/// The reference file `rel` under `$MESHSHOT_REFDATA`, or `None` (with a printed note) when the
/// variable is unset. When it is set and the file is missing, the test fails.
pub fn refdata(rel: &str) -> Option<PathBuf> {
    match std::env::var_os("MESHSHOT_REFDATA") {
        None => {
            println!("skipped: MESHSHOT_REFDATA not set (needed for {rel})");
            None
        }
        Some(dir) => {
            let p = PathBuf::from(dir).join(rel);
            assert!(
                p.is_file(),
                "MESHSHOT_REFDATA is set but {} is missing",
                p.display()
            );
            Some(p)
        }
    }
}

/// Where failing tests leave their images.
pub fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/golden");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Compares a framebuffer with a reference image; on any difference writes
/// `target/golden/<name>.actual.png` and `<name>.diff.png`. Returns the report.
pub fn compare(name: &str, fb: &Framebuffer, reference: &std::path::Path) -> DiffReport {
    let actual = RgbImage::from_framebuffer(fb);
    let expected = read_image(reference).unwrap();
    let report = diff_images(&actual, &expected).unwrap();
    println!("{name}: {report}");
    if !report.identical() {
        let d = out_dir();
        write_image(
            &actual,
            &d.join(format!("{name}.actual.png")),
            PngCompression::Fast,
        )
        .unwrap();
        write_image(
            &diff_image(&actual, &expected),
            &d.join(format!("{name}.diff.png")),
            PngCompression::Fast,
        )
        .unwrap();
        println!(
            "{name}: wrote {}/{name}.actual.png and .diff.png",
            d.display()
        );
    }
    report
}

/// Asserts at most `allowed` differing pixels.
pub fn assert_within(
    name: &str,
    fb: &Framebuffer,
    reference: &std::path::Path,
    allowed: usize,
) -> DiffReport {
    let r = compare(name, fb, reference);
    assert!(r.differing <= allowed, "{name}: {r} (allowed {allowed})");
    r
}
