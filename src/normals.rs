//! Vertex normals: an indexed mesh in, one unit normal per point out (placeholder).
