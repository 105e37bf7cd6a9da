//! `meshshot convert IN OUT`: a mesh file of any format meshshot reads in; its drawn geometry
//! (triangles, segments, points) and arrays out, in the format OUT's extension names.

use anyhow::Context;
use std::path::{Path, PathBuf};

/// Arguments of `meshshot convert`.
#[derive(clap::Args)]
#[command(
    after_help = "What is written is what meshshot draws: polygons triangulated, volume cells as \
    their exterior faces, structured blocks as their outer surface, lines as segments, vertices \
    as points, with the point arrays and the cell arrays (one tuple per drawn primitive). The \
    output is replaced atomically; its folder must exist."
)]
pub struct ConvertArgs {
    /// The mesh file to read (any format `meshshot info` reads).
    #[arg(value_name = "IN")]
    pub input: PathBuf,

    /// The file to write; the format comes from the extension: .vtk (legacy VTK), .vtp (VTK
    /// XML PolyData, appended raw), .stl (binary; triangles only), .ply (binary little-endian),
    /// .obj (text).
    #[arg(value_name = "OUT")]
    pub output: PathBuf,

    /// Write text instead of binary where the format has both (.vtk, .vtp, .ply).
    #[arg(long)]
    pub ascii: bool,
}

/// The output formats, by extension.
const WRITABLE: &[&str] = &["vtk", "vtp", "stl", "ply", "obj"];

/// The output's extension, checked before any work is done.
fn output_format(path: &Path) -> anyhow::Result<String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !WRITABLE.contains(&ext.as_str()) {
        anyhow::bail!(
            "{}: cannot write '.{ext}' files (convert writes: .{})",
            path.display(),
            WRITABLE.join(", .")
        );
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            anyhow::bail!(
                "{}: the folder {} does not exist",
                path.display(),
                dir.display()
            );
        }
    }
    Ok(ext)
}

pub fn run(args: ConvertArgs) -> anyhow::Result<i32> {
    let ext = output_format(&args.output)?;
    let mesh = meshshot_core::io::read_mesh(&args.input)?;
    let out = &args.output;
    match ext.as_str() {
        "vtk" => meshshot_core::io::vtk_write::write_vtk(&mesh, out, !args.ascii),
        "vtp" => meshshot_core::io::vtk_xml_write::write_vtp(&mesh, out, !args.ascii),
        "stl" => meshshot_core::io::stl::write_stl(&mesh, out),
        "ply" => meshshot_core::io::ply::write_ply(&mesh, out, !args.ascii),
        "obj" => meshshot_core::io::obj::write_obj(&mesh, out),
        _ => unreachable!("output_format accepted only writable extensions"),
    }
    .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} points, {} triangles, {} line segments, {} points drawn",
        out.display(),
        mesh.positions.len(),
        mesh.triangles.len(),
        mesh.lines.len(),
        mesh.vertices.len()
    );
    Ok(0)
}
