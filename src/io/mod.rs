//! File formats in and out: mesh readers/writers (VTK, triangle text) and images (PNG / PNM).

pub mod atomic;
pub mod image;
pub mod pfm;
pub mod tris_txt;
pub mod vtk;
pub mod vtk_write;

use crate::Mesh;
use std::path::Path;

/// Any error a mesh reader reports (each names the file and where in it).
#[derive(Debug, thiserror::Error)]
pub enum MeshReadError {
    #[error(transparent)]
    Vtk(#[from] vtk::VtkError),
    #[error(transparent)]
    TrisTxt(#[from] tris_txt::TrisTxtError),
}

/// Reads a mesh, choosing the reader by extension: `.txt` is the course's triangle text
/// format (`ws_tris.txt`), anything else legacy VTK.
pub fn read_mesh(path: &Path) -> Result<Mesh, MeshReadError> {
    let is_txt = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("txt"));
    if is_txt {
        Ok(tris_txt::read_tris_txt_file(path)?)
    } else {
        Ok(vtk::read_vtk_file(path)?)
    }
}
