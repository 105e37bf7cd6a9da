//! VTK XML PolyData writer: a [`crate::Mesh`] in, a `.vtp` file out.
