//! Procedural meshes: parameters in, a [`crate::Mesh`] out (placeholder).
