//! The course's triangle text format (`ws_tris.txt`): text in, a [`Mesh`] out (placeholder).
use crate::Mesh;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct TrisTxtError {
    pub file: String,
    pub message: String,
}

pub fn read_tris_txt_file(path: &Path) -> Result<Mesh, TrisTxtError> {
    Err(TrisTxtError { file: path.display().to_string(), message: "not written yet".into() })
}
