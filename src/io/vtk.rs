//! Legacy VTK reader: file bytes in, a [`Mesh`] out (placeholder until the reader lands).
use crate::Mesh;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct VtkError {
    pub file: String,
    pub message: String,
}

pub fn read_vtk_file(path: &Path) -> Result<Mesh, VtkError> {
    let bytes = std::fs::read(path).map_err(|e| VtkError { file: path.display().to_string(), message: e.to_string() })?;
    parse_vtk(&bytes, &path.display().to_string())
}

pub fn parse_vtk(_bytes: &[u8], name: &str) -> Result<Mesh, VtkError> {
    Err(VtkError { file: name.into(), message: "VTK reader not written yet".into() })
}
