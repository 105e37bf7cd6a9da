//! Legacy VTK writer: a [`crate::Mesh`] in, ASCII or BINARY VTK bytes out (placeholder).
