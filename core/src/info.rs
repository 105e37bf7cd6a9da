//! `meshshot info`: a [`Mesh`] in, a human-readable report out (format, counts, what the reader
//! did to the cells, every array with its kind, type, components and ranges, the bounds).

use crate::mesh::{ArrayKind, DataArray};
use crate::Mesh;
use std::fmt::Write;

/// The report `meshshot info` prints (several lines, ending with a newline).
pub fn describe(mesh: &Mesh) -> String {
    let mut s = String::new();
    let st = &mesh.stats;
    let _ = writeln!(s, "format:     {}", mesh.format);
    let blocks = if mesh.source.blocks > 1 {
        format!(" ({} blocks or pieces)", mesh.source.blocks)
    } else {
        String::new()
    };
    let _ = writeln!(s, "data set:   {}{blocks}", mesh.source.dataset_kind.name());
    let _ = writeln!(s, "points:     {}", mesh.positions.len());
    let n_cells: usize = mesh.source.cell_types.iter().map(|(_, n)| n).sum();
    let by_type: Vec<String> = mesh
        .source
        .cell_types
        .iter()
        .map(|(t, n)| format!("{n} {}", t.name()))
        .collect();
    if by_type.is_empty() {
        let _ = writeln!(s, "cells:      {n_cells}");
    } else {
        let _ = writeln!(s, "cells:      {n_cells} ({})", by_type.join(", "));
    }
    let _ = writeln!(
        s,
        "drawn:      {} triangles, {} line segments, {} points",
        mesh.triangles.len(),
        mesh.lines.len(),
        mesh.vertices.len()
    );
    let _ = writeln!(s, "triangles:  {}", mesh.triangles.len());
    let _ = writeln!(
        s,
        "  polygons split as fans:       {} ({} triangles from splitting polygons and strips)",
        st.polygons_split, st.triangles_from_splits
    );
    let _ = writeln!(s, "  triangle strips:              {}", st.strips);
    if st.polygons_ear_clipped > 0 {
        let _ = writeln!(
            s,
            "  concave polygons ear-clipped: {}",
            st.polygons_ear_clipped
        );
    }
    if st.exterior_faces + st.interior_faces > 0 {
        let _ = writeln!(
            s,
            "  volume cell faces:            {} exterior (drawn), {} shared by two cells (hidden)",
            st.exterior_faces, st.interior_faces
        );
    }
    let _ = writeln!(
        s,
        "  degenerate cells ignored:     {} (fewer than 3 corners)",
        st.degenerate_cells
    );
    let _ = writeln!(
        s,
        "  other cells ignored:          {} (types not drawn)",
        st.ignored_cells
    );
    let _ = writeln!(
        s,
        "  triangles skipped:            {} (NaN or infinite coordinates)",
        st.nonfinite_triangles
    );
    match mesh.bounds() {
        Some((lo, hi)) => {
            let _ = writeln!(
                s,
                "bounds:     x [{}, {}]  y [{}, {}]  z [{}, {}]",
                g(lo[0]),
                g(hi[0]),
                g(lo[1]),
                g(hi[1]),
                g(lo[2]),
                g(hi[2])
            );
        }
        None => {
            let _ = writeln!(s, "bounds:     none (no finite points)");
        }
    }
    section(&mut s, "point arrays", &mesh.point_arrays);
    section(&mut s, "cell arrays", &mesh.cell_arrays);
    section(&mut s, "field arrays", &mesh.field_arrays);
    s
}

fn section(s: &mut String, title: &str, arrays: &[DataArray]) {
    if arrays.is_empty() {
        let _ = writeln!(s, "{title}: none");
        return;
    }
    let _ = writeln!(s, "{title}: {}", arrays.len());
    for a in arrays {
        let comps = if a.components == 1 {
            "1 component".to_string()
        } else {
            format!("{} components", a.components)
        };
        let tuples = if a.tuples() == 1 {
            "1 tuple".to_string()
        } else {
            format!("{} tuples", a.tuples())
        };
        let _ = writeln!(
            s,
            "  {}: {}, {}, {comps}, {tuples}",
            a.name,
            kind_name(a.kind),
            a.data_type,
        );
        if !a.values.is_empty() && a.values.len() <= 12 {
            let vals: Vec<String> = a.values.iter().map(g).collect();
            let _ = writeln!(s, "    values {}", vals.join(" "));
        }
        let (ranges, bad) = ranges(a);
        if bad > 0 {
            let _ = writeln!(s, "    {bad} NaN or infinite values");
        }
        for (c, r) in ranges.iter().enumerate() {
            let label = if a.components == 1 {
                "range".to_string()
            } else {
                format!("component {c} range")
            };
            match r {
                Some((lo, hi)) => {
                    let _ = writeln!(s, "    {label} [{}, {}]", g(*lo), g(*hi));
                }
                None => {
                    let _ = writeln!(s, "    {label}: no finite values");
                }
            }
        }
    }
}

/// Per-component range of the finite values (as [`DataArray::range`]) and the number of
/// non-finite values, in one pass.
fn ranges(a: &DataArray) -> (Vec<Option<(f64, f64)>>, usize) {
    let c = a.components;
    if c == 0 {
        return (Vec::new(), 0);
    }
    let mut lo = vec![f64::INFINITY; c];
    let mut hi = vec![f64::NEG_INFINITY; c];
    let mut bad = 0;
    crate::with_values!(&a.values, |values| for t in values.chunks_exact(c) {
        for (k, v) in t.iter().enumerate() {
            let v = crate::mesh::Real::wide(*v);
            if v.is_finite() {
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            } else {
                bad += 1;
            }
        }
    });
    let r = (0..c)
        .map(|k| (lo[k] <= hi[k]).then_some((lo[k], hi[k])))
        .collect();
    (r, bad)
}

/// The VTK keyword of an array kind.
pub fn kind_name(kind: ArrayKind) -> &'static str {
    match kind {
        ArrayKind::Scalars => "SCALARS",
        ArrayKind::ColorScalars => "COLOR_SCALARS",
        ArrayKind::Normals => "NORMALS",
        ArrayKind::Vectors => "VECTORS",
        ArrayKind::Other => "other (texture coordinates, tensors, ids)",
        ArrayKind::Field => "FIELD",
    }
}

/// A number like C's `%g` with 7 significant digits (`0`, `551.0204`, `-0.9532981`, `1.5e-09`).
fn g(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if !(-5..15).contains(&e) {
        let t = format!("{v:.6e}");
        let (m, exp) = t.split_once('e').unwrap_or((&t, "0"));
        return format!("{}e{exp}", trim(m));
    }
    let decimals = (6 - e).max(0) as usize;
    trim(&format!("{v:.decimals$}")).to_string()
}

fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(g(0.0), "0");
        assert_eq!(g(1000.0), "1000");
        assert_eq!(g(551.0204467773438), "551.0204");
        assert_eq!(g(-0.953298), "-0.953298");
        assert_eq!(g(1.5e-9), "1.5e-9");
        assert_eq!(g(-10.0), "-10");
        assert_eq!(g(f64::NAN), "NaN");
    }

    #[test]
    fn report_lists_arrays() {
        let m = Mesh {
            format: "test".into(),
            positions: vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]].into(),
            point_arrays: vec![DataArray {
                name: "s".into(),
                kind: ArrayKind::Scalars,
                data_type: crate::mesh::ScalarType::F32,
                components: 1,
                values: vec![1.0, f64::NAN].into(),
            }],
            ..Mesh::default()
        };
        let r = describe(&m);
        assert!(r.contains("points:     2"), "{r}");
        assert!(
            r.contains("  s: SCALARS, float, 1 component, 2 tuples"),
            "{r}"
        );
        assert!(r.contains("    1 NaN or infinite values"), "{r}");
        assert!(r.contains("    range [1, 1]"), "{r}");
        assert!(
            r.contains("bounds:     x [0, 1]  y [0, 2]  z [0, 3]"),
            "{r}"
        );
        assert!(r.contains("cell arrays: none"), "{r}");
    }
}
