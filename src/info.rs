//! `meshshot info`: a Mesh in, a human-readable report out (placeholder).
