//! The course's triangle text format (`ws_tris.txt`): text in, a [`Mesh`] out (unshared
//! corners, a `color` COLOR_SCALARS array and a `Normals` NORMALS array).
//!
//! The format: the first non-blank line is the triangle count `n`; then `3n` lines, one per
//! corner, `x y z / r g b / nx ny nz` (the colour already mapped, in [0, 1]). The slashes are
//! optional separators; blank lines are skipped; anything after the last triangle is an error.
//! Triangle `i` uses positions `3i, 3i+1, 3i+2`. A triangle with a NaN or infinite coordinate is
//! dropped from `triangles` (its three positions stay) and counted in
//! [`crate::mesh::ReadStats::nonfinite_triangles`], as the VTK reader does.

use crate::mesh::{ArrayKind, DataArray};
use crate::Mesh;
use std::path::Path;

/// A triangle text file that could not be read: which file, which line (0: the whole file), what.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}: {}{message}", line_prefix(.line))]
pub struct TrisTxtError {
    /// The file as the caller named it (the path's `display()` for [`read_tris_txt_file`], the
    /// `name` given to [`parse_tris_txt`]).
    pub file: String,
    /// 1-based line of the problem; 0 when it is about the file as a whole.
    pub line: usize,
    /// What was expected or found, without file or line.
    pub message: String,
}

fn line_prefix(line: &usize) -> String {
    if *line > 0 {
        format!("line {line}: ")
    } else {
        String::new()
    }
}

/// Reads and parses a triangle text file.
pub fn read_tris_txt_file(path: &Path) -> Result<Mesh, TrisTxtError> {
    let name = path.display().to_string();
    let err = |line: usize, message: String| TrisTxtError {
        file: name.clone(),
        line,
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| err(0, format!("cannot read it: {e}")))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&c| c == b'\n')
            .count();
        err(line, "not UTF-8 text".into())
    })?;
    parse_tris_txt(text, &name)
}

/// Parses the text of a triangle file; `name` is used in error messages.
pub fn parse_tris_txt(text: &str, name: &str) -> Result<Mesh, TrisTxtError> {
    let err = |line: usize, message: String| TrisTxtError {
        file: name.to_string(),
        line,
        message,
    };
    // Non-blank lines with their 1-based numbers.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());

    let Some((count_line, first)) = lines.next() else {
        return Err(err(1, "empty file: expected a triangle count".into()));
    };
    let n: usize = first.trim().parse().map_err(|_| {
        err(
            count_line,
            format!("expected a triangle count, found '{}'", first.trim()),
        )
    })?;
    // Before allocating: every corner needs a line of its own.
    let lines_left = text.lines().count().saturating_sub(count_line);
    let corners = n
        .checked_mul(3)
        .filter(|&c| c <= lines_left)
        .ok_or_else(|| {
            err(
                count_line,
                format!(
                    "{n} triangles need {} corner lines, the file has only {lines_left} more lines",
                    n.saturating_mul(3)
                ),
            )
        })?;

    let mut positions = Vec::with_capacity(corners);
    let mut colors = Vec::with_capacity(corners * 3);
    let mut normals = Vec::with_capacity(corners * 3);
    for corner in 0..corners {
        let Some((ln, line)) = lines.next() else {
            return Err(err(
                text.lines().count() + 1,
                format!(
                    "unexpected end of file: triangle {} of {n}, corner {}",
                    corner / 3,
                    corner % 3
                ),
            ));
        };
        let mut v = [0.0f64; 9];
        let mut k = 0;
        for tok in line
            .split(|c: char| c.is_whitespace() || c == '/')
            .filter(|t| !t.is_empty())
        {
            if k == 9 {
                return Err(err(
                    ln,
                    format!("more than 9 numbers on a corner line: '{tok}'"),
                ));
            }
            v[k] = tok
                .parse::<f64>()
                .map_err(|_| err(ln, format!("'{tok}' is not a number")))?;
            k += 1;
        }
        if k != 9 {
            return Err(err(
                ln,
                format!("expected 9 numbers `x y z / r g b / nx ny nz`, found {k}"),
            ));
        }
        positions.push([v[0], v[1], v[2]]);
        colors.extend_from_slice(&v[3..6]);
        normals.extend_from_slice(&v[6..9]);
    }
    if let Some((ln, line)) = lines.next() {
        let shown: String = line.trim().chars().take(40).collect();
        return Err(err(
            ln,
            format!("text after the {n} triangles the count announces: '{shown}'"),
        ));
    }

    let mut mesh = Mesh {
        format: "course triangle text".into(),
        ..Mesh::default()
    };
    let finite = |i: usize| positions[i].iter().all(|c: &f64| c.is_finite());
    mesh.triangles = Vec::with_capacity(n);
    for t in 0..n {
        let i = 3 * t;
        if finite(i) && finite(i + 1) && finite(i + 2) {
            mesh.triangles
                .push([i as u32, (i + 1) as u32, (i + 2) as u32]);
        } else {
            mesh.stats.nonfinite_triangles += 1;
        }
    }
    mesh.positions = positions.into();
    mesh.point_arrays = vec![
        DataArray {
            name: "color".into(),
            kind: ArrayKind::ColorScalars,
            data_type: crate::mesh::ScalarType::F64,
            components: 3,
            values: colors.into(),
        },
        DataArray {
            name: "Normals".into(),
            kind: ArrayKind::Normals,
            data_type: crate::mesh::ScalarType::F64,
            components: 3,
            values: normals.into(),
        },
    ];
    Ok(mesh)
}

/// True when the head looks like the triangle text format: a bare count on the first non-blank
/// line, then a line of nine numbers (optionally split by slashes).
pub fn sniff(head: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(&head[..head.len().min(crate::io::SNIFF_LEN)])
        .or_else(|e| std::str::from_utf8(&head[..e.valid_up_to()]))
    else {
        return false;
    };
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let count_ok = lines
        .next()
        .is_some_and(|l| !l.is_empty() && l.bytes().all(|c| c.is_ascii_digit()));
    let corner_ok = lines.next().is_some_and(|l| {
        let n: Vec<&str> = l
            .split(|c: char| c.is_whitespace() || c == '/')
            .filter(|t| !t.is_empty())
            .collect();
        n.len() == 9 && n.iter().all(|t| t.parse::<f64>().is_ok())
    });
    count_ok && corner_ok
}

/// The format table's entry: the file's triangles as one data set of triangle cells.
pub fn read_datasets(
    bytes: &[u8],
    path: &Path,
) -> Result<Vec<crate::dataset::DataSet>, crate::io::ReadError> {
    let name = path.display().to_string();
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&c| c == b'\n')
            .count();
        crate::io::ReadError::invalid(
            &name,
            "text",
            crate::io::Location::Line(line),
            "not UTF-8 text",
        )
    })?;
    let mesh = parse_tris_txt(text, &name).map_err(|e| {
        let loc = if e.line > 0 {
            crate::io::Location::Line(e.line)
        } else {
            crate::io::Location::File
        };
        crate::io::ReadError::invalid(&e.file, "triangles", loc, e.message)
    })?;
    let n = mesh.positions.len() / 3;
    let mut triangles = Vec::new();
    triangles.try_reserve_exact(n).map_err(|e| {
        crate::io::ReadError::invalid(
            &name,
            "triangles",
            crate::io::Location::File,
            format!("not enough memory for {n} triangles: {e}"),
        )
    })?;
    triangles.extend((0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]));
    let cells = crate::dataset::Cells::from_triangles(triangles);
    Ok(vec![crate::dataset::DataSet {
        format: mesh.format,
        points: mesh.positions,
        cells,
        point_arrays: mesh.point_arrays,
        ..Default::default()
    }])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_triangle() {
        let m = parse_tris_txt(
            "1\n0 0 0 / 1 0 0 / 0 0 1\n1 0 0 / 0 1 0 / 0 0 1\n0 1 0 / 0 0 1 / 0 0 1\n",
            "t",
        )
        .unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.positions.get(1), [1.0, 0.0, 0.0]);
        assert_eq!(m.point_array("color").unwrap().tuple(1), &[0.0, 1.0, 0.0]);
    }

    #[test]
    fn count_too_large_fails_before_allocating() {
        let e = parse_tris_txt("4000000000000\n1 2 3 / 4 5 6 / 7 8 9\n", "t").unwrap_err();
        assert_eq!(e.line, 1);
        assert!(e.to_string().starts_with("t: line 1: "), "{e}");
    }
}
