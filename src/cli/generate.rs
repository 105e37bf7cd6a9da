//! `meshshot generate KIND -o FILE.vtk`: a shape name and size in, a legacy VTK file and a one-line summary on stdout out.

use anyhow::Context;
use meshshot_core::generate::{self, Kind};
use std::path::PathBuf;

/// Arguments of `meshshot generate`.
#[derive(clap::Args)]
#[command(
    after_help = "Sizes: torus 4 nv² triangles, height-field 2 (n-1)², sphere 4 s (s-1) \
    (the nearest to --triangles is chosen), isosurface about 3.96 r² (estimated). Without \
    --triangles or --resolution: about 100k triangles (isosurface: 64 cells per axis).\n\
    Every mesh has the point arrays hardyglobal (double, in [1, 6)) and Normals (float, unit); \
    points and normals are written as float, as gen_mesh.py writes them (torus and height-field \
    are exactly gen_mesh.py's meshes)."
)]
pub struct GenerateArgs {
    /// The shape: isosurface (marching cubes of a blobby field), torus (gen_mesh.py's tilted
    /// torus), height-field (also heightfield; gen_mesh.py's), sphere (UV sphere, radius 8).
    #[arg(value_name = "KIND")]
    pub kind: String,

    /// The VTK file to write (replaced atomically), named .vtk, in a folder that exists.
    #[arg(short, long, value_name = "FILE.vtk")]
    pub output: PathBuf,

    /// About this many triangles; accepts k and m suffixes (10k, 1m, 4m).
    #[arg(long, value_name = "N", value_parser = parse_count, conflicts_with = "resolution")]
    pub triangles: Option<usize>,

    /// The shape's own size parameter instead of --triangles: torus nv, height-field points
    /// per side n, sphere stacks s, isosurface cells per axis r.
    #[arg(long, value_name = "R")]
    pub resolution: Option<usize>,

    /// Write an ASCII file.
    #[arg(long, conflicts_with = "binary")]
    pub ascii: bool,

    /// Write a BINARY (big-endian) file; the default.
    #[arg(long)]
    pub binary: bool,
}

/// `123`, `10k` (×1000), `4m` / `4M` (×1 000 000); underscores are ignored.
fn parse_count(s: &str) -> Result<usize, String> {
    let t = s.trim().replace('_', "").to_ascii_lowercase();
    let (digits, mult) = match t.strip_suffix('k') {
        Some(d) => (d, 1_000),
        None => match t.strip_suffix('m') {
            Some(d) => (d, 1_000_000),
            None => (t.as_str(), 1),
        },
    };
    digits
        .parse::<usize>()
        .ok()
        .and_then(|v| v.checked_mul(mult))
        .ok_or_else(|| format!("'{s}' is not a count (e.g. 100000, 100k, 4m)"))
}

/// The output formats `generate` writes, by extension.
const WRITES: &[&str] = &["vtk"];

pub fn run(args: GenerateArgs) -> anyhow::Result<i32> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !ext.as_deref().is_some_and(|e| WRITES.contains(&e)) {
        anyhow::bail!(
            "{}: generate writes legacy VTK only: name the file .{} (other formats: generate a .vtk, then convert it)",
            args.output.display(),
            WRITES.join(", .")
        );
    }
    super::output::check_file_folder(&args.output)?;
    let kind = Kind::parse(&args.kind)?;
    let mut mesh = match (args.triangles, args.resolution) {
        (Some(t), _) => generate::by_name(kind.name(), t)?,
        (None, Some(r)) => generate::by_resolution(kind, r)?,
        (None, None) => generate::by_resolution(kind, kind.default_resolution())?,
    };
    generate::round_to_file_types(&mut mesh);
    let binary = !args.ascii;
    meshshot_core::io::vtk_write::write_vtk(&mesh, &args.output, binary)
        .with_context(|| format!("writing {}", args.output.display()))?;
    println!(
        "{}: {} points, {} triangles -> {}",
        kind.name(),
        mesh.positions.len(),
        mesh.triangles.len(),
        args.output.display()
    );
    Ok(0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn counts() {
        assert_eq!(super::parse_count("4m"), Ok(4_000_000));
        assert_eq!(super::parse_count("10K"), Ok(10_000));
        assert_eq!(super::parse_count("1_000"), Ok(1000));
        assert!(super::parse_count("ten").is_err());
    }
}
