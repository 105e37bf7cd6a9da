//! Shared test helpers: finding ../shared/refdata through MESHSHOT_REFDATA (and saying at exit
//! which tests skipped without it), exact image comparison with a report and, on failure, the
//! actual and diff images under target/; the fast path's tests' renderers and framebuffer
//! comparison.
#![allow(dead_code)]

use meshshot_core::diff::{diff_image, diff_images, DiffReport};
use meshshot_core::io::image::{read_image, write_image, PngCompression, RgbImage};
use meshshot_core::render::{Renderer, RendererConfig, Simd};
use meshshot_core::Framebuffer;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, Once};

/// A relative `MESHSHOT_REFDATA` is taken from the workspace root (where the README runs
/// `cargo test`), not from the package folder cargo runs each test binary in.
fn refdata_dir(dir: PathBuf) -> PathBuf {
    if dir.is_absolute() {
        return dir;
    }
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest
        .ancestors()
        .find(|d| d.join("Cargo.lock").is_file())
        .unwrap_or(manifest);
    root.join(dir)
}

/// The reference file `rel` under `$MESHSHOT_REFDATA`, or `None` (with a printed note) when the
/// variable is unset. When it is set and the file is missing, the test fails: with the variable
/// set this never returns `None`, so a golden test cannot skip.
///
/// Each skip is also recorded, and when the test binary exits one line naming every test that
/// skipped is written straight to stderr (past the test harness's capture), so a run without
/// the reference data says so even without `--nocapture`.
pub fn refdata(rel: &str) -> Option<PathBuf> {
    match std::env::var_os("MESHSHOT_REFDATA") {
        None => {
            println!("skipped: MESHSHOT_REFDATA not set (needed for {rel})");
            record_skip(rel);
            None
        }
        Some(dir) => {
            let p = refdata_dir(PathBuf::from(dir)).join(rel);
            assert!(
                p.is_file(),
                "MESHSHOT_REFDATA is set but {} is missing",
                p.display()
            );
            Some(p)
        }
    }
}

/// Tests (by name) that skipped, each with the first file it needed.
static SKIPPED: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());
static REPORT_AT_EXIT: Once = Once::new();

extern "C" {
    fn atexit(callback: extern "C" fn()) -> std::os::raw::c_int;
}

fn record_skip(rel: &str) {
    // The test harness names each test's thread after the test.
    let test = std::thread::current()
        .name()
        .unwrap_or("a test run on the main thread")
        .to_string();
    let mut list = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
    if !list.iter().any(|(t, _)| *t == test) {
        list.push((test, rel.to_string()));
    }
    drop(list);
    REPORT_AT_EXIT.call_once(|| {
        // SAFETY: registers a plain `extern "C"` function that only locks a mutex and writes.
        unsafe {
            atexit(report_skips);
        }
    });
}

/// One line on stderr: which tests of this binary checked nothing for lack of the data.
extern "C" fn report_skips() {
    let list = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
    if list.is_empty() {
        return;
    }
    let binary = std::env::args()
        .next()
        .map(PathBuf::from)
        .and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .map(|s| {
            s.rsplit_once('-')
                .map_or(s.clone(), |(name, _)| name.to_string())
        })
        .unwrap_or_default();
    let mut names: Vec<&str> = list.iter().map(|(t, _)| t.as_str()).collect();
    names.sort_unstable();
    let _ = writeln!(
        std::io::stderr().lock(),
        "note: {binary}: {} golden test(s) passed without checking their references \
         (MESHSHOT_REFDATA not set): {}",
        names.len(),
        names.join(", ")
    );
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

/// The first difference between two framebuffers of the same scene (size, then colour bytes or
/// depth bits, in pixel order), or `None` when they are identical.
pub fn first_difference(a: &Framebuffer, b: &Framebuffer) -> Option<String> {
    if (a.width, a.height) != (b.width, b.height) {
        return Some(format!(
            "sizes {}x{} vs {}x{}",
            a.width, a.height, b.width, b.height
        ));
    }
    (0..a.width * a.height).find_map(|i| {
        let (ca, cb) = (&a.rgb[3 * i..3 * i + 3], &b.rgb[3 * i..3 * i + 3]);
        (ca != cb || a.depth[i].to_bits() != b.depth[i].to_bits()).then(|| {
            format!(
                "pixel (col {}, row {}): first rgb {ca:?} depth {:e}, second rgb {cb:?} depth {:e}",
                i % a.width,
                i / a.width,
                a.depth[i],
                b.depth[i]
            )
        })
    })
}

/// The renderer for a configuration, made once per test binary and then reused by every test
/// (each starts its own thread pool; reusing one also checks that its pooled memory carries
/// nothing over from one scene to the next).
pub fn renderer(threads: usize, band_height: usize, simd: Simd) -> Arc<Renderer> {
    static MADE: Mutex<Vec<(RendererConfig, Arc<Renderer>)>> = Mutex::new(Vec::new());
    let config = RendererConfig {
        threads,
        band_height,
        simd,
    };
    let mut made = MADE.lock().unwrap();
    if let Some((_, r)) = made.iter().find(|(c, _)| *c == config) {
        return r.clone();
    }
    let r = Arc::new(Renderer::new(config).unwrap());
    made.push((config, r.clone()));
    r
}

/// A named `f64` data array of `components` values a tuple, for the tests' meshes.
pub fn array(
    name: &str,
    kind: meshshot_core::mesh::ArrayKind,
    components: usize,
    values: Vec<f64>,
) -> meshshot_core::mesh::DataArray {
    meshshot_core::mesh::DataArray {
        name: name.into(),
        kind,
        data_type: meshshot_core::mesh::ScalarType::F64,
        components,
        values: values.into(),
    }
}
