//! Checks every command makes before its work, and what it says after: output paths in, an
//! error (before any reading or rendering) or nothing out; a framebuffer in, an "empty image"
//! warning out; `-` in, the mesh on standard input out.
//!
//! # The folder rule (one for every command)
//! An output **file** (`-o x.png`, `--apng`, `--ffmpeg`, `--trace`, `--diff-image`, `generate -o`)
//! must be in a folder that exists: meshshot creates no folder for it. An output **folder**
//! (`movie -o DIR`, `course --components DIR`) is created when missing, but its parent must
//! exist (so a typo creates no folder tree anywhere, let alone at the filesystem root).

use anyhow::{bail, Context};
use meshshot_core::io::image::ImageFormat;
use meshshot_core::scene::SceneStats;
use meshshot_core::Framebuffer;
use std::io::Read;
use std::path::Path;

/// The folder part of a path (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// An output file's folder must exist.
pub fn check_file_folder(path: &Path) -> anyhow::Result<()> {
    let dir = folder_of(path);
    if !dir.is_dir() {
        bail!(
            "{}: the folder {} does not exist (meshshot creates no folder for an output file: create it first)",
            path.display(),
            dir.display()
        );
    }
    Ok(())
}

/// An output image: `.png`, `.pnm` or `.ppm`, in a folder that exists.
pub fn check_image_output(path: &Path) -> anyhow::Result<ImageFormat> {
    let format = ImageFormat::from_path(path).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: unknown image format (the extension picks it: .png, .pnm or .ppm)",
            path.display()
        )
    })?;
    check_file_folder(path)?;
    Ok(format)
}

/// An output folder exists, or can be created: its parent exists.
pub fn check_output_folder(dir: &Path) -> anyhow::Result<()> {
    let parent = folder_of(dir);
    if !dir.is_dir() && !parent.is_dir() {
        bail!(
            "{}: its parent folder {} does not exist (meshshot creates an output folder, not the folders above it)",
            dir.display(),
            parent.display()
        );
    }
    Ok(())
}

/// An output folder: created when missing; its parent must exist.
pub fn make_output_folder(dir: &Path) -> anyhow::Result<()> {
    if dir.is_dir() {
        return Ok(());
    }
    check_output_folder(dir)?;
    match std::fs::create_dir(dir) {
        Err(e) if !(e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir()) => {
            Err(e).with_context(|| format!("creating the folder {}", dir.display()))
        }
        _ => Ok(()),
    }
}

/// Bytes one rendered pixel costs on its way to a file: the framebuffer (3 colour + 8 depth),
/// the image in file order (3) and the encoded file (at most about 3). Measured: a 4000x4000
/// render peaks at 236 MB, 14.7 bytes per pixel.
pub const BYTES_PER_PIXEL: u64 = 17;

/// Refuses an image that cannot fit: its estimate (`images` images at once) against the memory
/// available (Linux: MemAvailable) and against what the allocator grants (a fallible
/// reservation, released at once), so that a huge `--size` is an error with the estimate, not
/// an abort.
pub fn check_image_memory(width: usize, height: usize, images: usize) -> anyhow::Result<()> {
    let bytes = (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(BYTES_PER_PIXEL)
        .saturating_mul(images.max(1) as u64);
    let gb = |b: u64| b as f64 / 1e9;
    let what = if images > 1 {
        format!("{images} images of {width}x{height} at once need")
    } else {
        format!("a {width}x{height} image needs")
    };
    if let Some(avail) = available_memory() {
        if bytes > avail {
            bail!(
                "{what} about {:.1} GB ({BYTES_PER_PIXEL} bytes per pixel), and {:.1} GB of memory is available: choose a smaller size{}",
                gb(bytes),
                gb(avail),
                if images > 1 { " or fewer threads" } else { "" }
            );
        }
    }
    let probe = usize::try_from(bytes).ok().and_then(|b| {
        let mut v: Vec<u8> = Vec::new();
        v.try_reserve_exact(b).ok()
    });
    if probe.is_none() {
        bail!(
            "{what} about {:.1} GB ({BYTES_PER_PIXEL} bytes per pixel), which cannot be allocated here: choose a smaller size{}",
            gb(bytes),
            if images > 1 { " or fewer threads" } else { "" }
        );
    }
    Ok(())
}

/// MemAvailable from /proc/meminfo, in bytes (Linux only).
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Pixels some triangle covered (their depth left the cleared value -1).
pub fn covered_pixels(fb: &Framebuffer) -> usize {
    fb.depth.iter().filter(|&&d| d != -1.0).count()
}

/// Warns on stderr when no pixel was covered, saying why as far as the scene knows.
pub fn warn_if_empty(fb: &Framebuffer, st: &SceneStats, camera_hint: &str) {
    if covered_pixels(fb) > 0 {
        return;
    }
    let why = if st.input_triangles == 0 {
        "the mesh has no triangles".to_string()
    } else if st.behind_eye + st.nonfinite >= st.input_triangles {
        format!(
            "of its {} triangles, {} are behind the eye and {} have non-finite coordinates",
            st.input_triangles, st.behind_eye, st.nonfinite
        )
    } else {
        format!(
            "none of its {} triangles covers a pixel centre ({} behind the eye, {} non-finite): \
             the camera looks away from the mesh or the mesh is too small to see{camera_hint}",
            st.input_triangles, st.behind_eye, st.nonfinite
        )
    };
    eprintln!("warning: the image is empty (no pixel covered): {why}");
}

/// The most a mesh on standard input may be.
pub const STDIN_LIMIT: u64 = 4 << 30;

/// Reads a mesh file, or standard input when the path is `-` (at most [`STDIN_LIMIT`] bytes;
/// the format is known by its first bytes, there being no extension).
pub fn read_mesh(path: &Path) -> anyhow::Result<meshshot_core::Mesh> {
    if path != Path::new("-") {
        return Ok(meshshot_core::io::read_mesh(path)?);
    }
    let (sets, name) = read_stdin_datasets()?;
    Ok(meshshot_core::geometry::mesh_from_datasets(sets, name)?)
}

/// The isosurfaces (`--contour`) of a point scalar of a file's data sets instead of its
/// surface: `array` names the scalar (`None`: the first one-component point array).
pub fn read_contour(
    path: &Path,
    array: Option<&str>,
    values: &[f64],
) -> anyhow::Result<meshshot_core::Mesh> {
    let (sets, name) = if path == Path::new("-") {
        read_stdin_datasets()?
    } else {
        (
            meshshot_core::io::read_datasets(path)?,
            path.to_str().unwrap_or("input"),
        )
    };
    let name = name.to_string();
    let array = match array {
        Some(a) => a.to_string(),
        None => sets
            .iter()
            .flat_map(|s| &s.point_arrays)
            .find(|a| a.components == 1)
            .map(|a| a.name.clone())
            .with_context(|| format!("{name}: --contour needs a point scalar, and it has none"))?,
    };
    let mesh = meshshot_core::geometry::contour::contour_datasets(&sets, &array, values)
        .with_context(|| format!("{name}: --contour of {array:?}"))?;
    if mesh.triangles.is_empty() && mesh.lines.is_empty() {
        bail!("{name}: the contour of {array:?} at {values:?} is empty (no cell crosses those values)");
    }
    Ok(mesh)
}

/// The mesh on standard input, read with a size limit and judged by its first bytes.
fn read_stdin_datasets() -> anyhow::Result<(Vec<meshshot_core::dataset::DataSet>, &'static str)> {
    let mut bytes = Vec::new();
    std::io::stdin()
        .lock()
        .take(STDIN_LIMIT + 1)
        .read_to_end(&mut bytes)
        .context("reading standard input")?;
    if bytes.len() as u64 > STDIN_LIMIT {
        bail!(
            "standard input: more than {} GiB; save the mesh to a file",
            STDIN_LIMIT >> 30
        );
    }
    let name = "<stdin>";
    let head = &bytes[..bytes.len().min(meshshot_core::io::SNIFF_LEN)];
    let Some(format) = meshshot_core::io::detect(head, Path::new(name)) else {
        bail!("{name}: not a mesh format meshshot recognises by its first bytes");
    };
    let sets = (format.read)(&bytes, Path::new(name))?;
    Ok((sets, name))
}
