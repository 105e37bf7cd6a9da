//! Wavefront OBJ: a file's bytes in, one PolyData [`DataSet`] out (points, `f` faces as
//! TRIANGLE / POLYGON cells, `l` as LINE / POLY_LINE, `p` as VERTEX / POLY_VERTEX, in file
//! order); and a mesh out as an OBJ file.
//!
//! # What the reader keeps
//! - `v x y z [w]` points (`f64`; `w` is ignored) and `v x y z r g b` points with colours: when
//!   every point has a colour they become the point array `RGB` (kind ColorScalars, `f64`, in
//!   [0, 1] as written); when only some have one, colours are dropped.
//! - `f`, `l`, `p` corners in every index form (`v`, `v/vt`, `v//vn`, `v/vt/vn`), 1-based or
//!   negative (relative to the elements defined so far). A cell is kept as written: 3 corners
//!   TRIANGLE, any other number POLYGON; 2 points LINE, more POLY_LINE; 1 point VERTEX, more
//!   POLY_VERTEX.
//! - Normals (`vn`, read as `f32` as VTK stores them) belong to face corners in OBJ. When every
//!   face corner that uses a point names the same normal value (and no face corner of that
//!   point names none), they become the point array `Normals` (kind Normals), points used by no
//!   face getting (0, 0, 0). Otherwise (a point with two different normals, as at a crease) the
//!   file's normals are ignored, and shading uses normals computed from the connectivity.
//!   (VTK's reader instead gives every corner its own point whenever a face's normal or texture
//!   indices differ from its point indices; the geometry is the same, the connectivity not.)
//! - `vt`, `vp`, `g`, `o`, `s`, `mg`, `usemtl`, `mtllib` and the free-form geometry statements
//!   are accepted and ignored; any other statement is an error. A line ending in `\` continues
//!   on the next. Errors name the line (the first line of a continued statement).

use crate::dataset::{CellType, Cells, DataSet};
use crate::io::error::{Location, ReadError};
use crate::mesh::{ArrayKind, DataArray, ScalarType};
use crate::Mesh;
use std::path::Path;

/// Statements that are valid OBJ and carry nothing meshshot draws.
const IGNORED: &[&[u8]] = &[
    b"vt",
    b"vp",
    b"g",
    b"o",
    b"s",
    b"mg",
    b"usemtl",
    b"mtllib",
    b"cstype",
    b"deg",
    b"bmat",
    b"step",
    b"curv",
    b"curv2",
    b"surf",
    b"parm",
    b"trim",
    b"hole",
    b"scrv",
    b"sp",
    b"end",
    b"con",
    b"bevel",
    b"c_interp",
    b"d_interp",
    b"lod",
    b"shadow_obj",
    b"trace_obj",
    b"ctech",
    b"stech",
    b"maplib",
    b"usemap",
    b"call",
    b"csh",
];

/// True when the first statement (after comments and blank lines) is an OBJ one.
pub fn sniff(head: &[u8]) -> bool {
    for line in head.split(|&c| c == b'\n') {
        let line = line.trim_ascii();
        if line.is_empty() || line[0] == b'#' {
            continue;
        }
        let kw = line
            .split(|c| c.is_ascii_whitespace())
            .next()
            .unwrap_or(b"");
        let spaced = line.len() > kw.len();
        return spaced
            && (matches!(kw, b"v" | b"vn" | b"f" | b"l" | b"p") || IGNORED.contains(&kw));
    }
    false
}

/// The format table's entry: the file's one data set.
pub fn read_datasets(bytes: &[u8], path: &Path) -> Result<Vec<DataSet>, ReadError> {
    Ok(vec![parse_obj(bytes, &path.display().to_string())?])
}

/// The words of a statement.
#[inline]
fn words(s: &[u8]) -> impl Iterator<Item = &[u8]> {
    s.split(|c| c.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
}

#[inline]
fn parse_int(t: &[u8]) -> Option<i64> {
    let (neg, digits) = match t.first()? {
        b'-' => (true, &t[1..]),
        b'+' => (false, &t[1..]),
        _ => (false, t),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut v: i64 = 0;
    for &c in digits {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (c - b'0') as i64;
    }
    Some(if neg { -v } else { v })
}

const NONE: u32 = u32::MAX;

/// What the statements so far hold.
#[derive(Default)]
struct State {
    points: Vec<[f64; 3]>,
    colors: Vec<[f64; 3]>,
    normals: Vec<[f32; 3]>,
    texcoords: usize,
    cells: Cells,
    /// For each connectivity entry, the normal its face corner names (NONE: none, or not a face).
    corner_normals: Vec<u32>,
    any_corner_normal: bool,
    /// The corners of the statement being read (a scratch list).
    corners: Vec<u32>,
    /// The largest 1-based point index used before that point was defined, and its line.
    forward: Option<(usize, usize)>,
}

/// Parses an OBJ file; `name` is used in errors.
pub fn parse_obj(b: &[u8], name: &str) -> Result<DataSet, ReadError> {
    let mut st = State {
        cells: Cells::new(),
        ..State::default()
    };
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut joined: Vec<u8> = Vec::new();
    while pos < b.len() {
        line_no += 1;
        let start_line = line_no;
        let end = b[pos..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(b.len(), |k| pos + k);
        let mut line = &b[pos..end];
        pos = end + 1;
        // A trailing backslash continues the statement on the next line.
        let continued = |l: &[u8]| l.trim_ascii_end().ends_with(b"\\");
        if continued(line) {
            joined.clear();
            let mut l = line;
            while continued(l) {
                let t = l.trim_ascii_end();
                joined.extend_from_slice(&t[..t.len() - 1]);
                joined.push(b' ');
                if pos >= b.len() {
                    break;
                }
                line_no += 1;
                let end = b[pos..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(b.len(), |k| pos + k);
                l = &b[pos..end];
                pos = end + 1;
                if !continued(l) {
                    joined.extend_from_slice(l);
                }
            }
            statement(&mut st, &joined, start_line, name)?;
            continue;
        }
        if line.last() == Some(&b'\r') {
            line = &line[..line.len() - 1];
        }
        statement(&mut st, line, start_line, name)?;
    }
    finish(st, name)
}

fn statement(st: &mut State, line: &[u8], line_no: usize, name: &str) -> Result<(), ReadError> {
    let line = line.trim_ascii_start();
    if line.is_empty() || line[0] == b'#' {
        return Ok(());
    }
    let mut w = words(line);
    let kw = w.next().unwrap_or(b"");
    let show = |t: &[u8]| String::from_utf8_lossy(&t[..t.len().min(40)]).into_owned();
    let err = |msg: String| {
        ReadError::invalid(
            name,
            format!("`{}` statement", show(kw)),
            Location::Line(line_no),
            msg,
        )
    };
    let number = |t: &[u8]| -> Result<f64, ReadError> {
        std::str::from_utf8(t)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| err(format!("`{}` is not a number", show(t))))
    };
    match kw {
        b"v" => {
            let mut v = [0f64; 7];
            let mut n = 0;
            for t in w {
                if n == 7 {
                    return Err(err("more than 6 numbers (x y z [w] or x y z r g b)".into()));
                }
                v[n] = number(t)?;
                n += 1;
            }
            if !matches!(n, 3 | 4 | 6) {
                return Err(err(format!(
                    "{n} numbers: a point is `v x y z`, `v x y z w` or `v x y z r g b`"
                )));
            }
            if st.points.len() >= NONE as usize - 1 {
                return Err(err("too many points".into()));
            }
            st.points.push([v[0], v[1], v[2]]);
            if n == 6 {
                // Colours of points before the first coloured one stay unknown (dropped later).
                st.colors.resize(st.points.len() - 1, [f64::NAN; 3]);
                st.colors.push([v[3], v[4], v[5]]);
            }
        }
        b"vn" => {
            let mut v = [0f32; 3];
            let mut n = 0;
            for t in w {
                if n == 3 {
                    return Err(err("more than 3 numbers".into()));
                }
                v[n] = std::str::from_utf8(t)
                    .ok()
                    .and_then(|s| s.parse::<f32>().ok())
                    .ok_or_else(|| err(format!("`{}` is not a number", show(t))))?;
                n += 1;
            }
            if n != 3 {
                return Err(err(format!("{n} numbers: a normal is `vn x y z`")));
            }
            st.normals.push(v);
        }
        b"vt" => st.texcoords += 1,
        b"f" | b"l" | b"p" => {
            let first = st.cells.connectivity().len();
            st.corners.clear();
            let mut count = 0usize;
            for t in w {
                let mut parts = t.split(|&c| c == b'/');
                let pv = parts.next().unwrap_or(b"");
                let pt = parts.next();
                let pn = parts.next();
                if parts.next().is_some()
                    || (kw == b"p" && (pt.is_some() || pn.is_some()))
                    || (kw == b"l" && pn.is_some())
                {
                    return Err(err(format!(
                        "`{}`: a corner is `v`, `v/vt`, `v//vn` or `v/vt/vn` (`l`: `v` or \
                         `v/vt`, `p`: `v`)",
                        show(t)
                    )));
                }
                let resolve =
                    |part: &[u8], what: &str, defined: usize| -> Result<usize, ReadError> {
                        let k = parse_int(part).ok_or_else(|| {
                            err(format!(
                                "`{}`: `{}` is not a {what} index",
                                show(t),
                                show(part)
                            ))
                        })?;
                        let idx = if k > 0 {
                            k - 1
                        } else if k < 0 && (-k) as usize <= defined {
                            defined as i64 + k
                        } else {
                            return Err(err(format!(
                                "`{}`: {what} index {k} {} ({defined} defined so far)",
                                show(t),
                                if k == 0 {
                                    "is not valid (indices start at 1)"
                                } else {
                                    "reaches before the first"
                                }
                            )));
                        };
                        Ok(idx as usize)
                    };
                let v = resolve(pv, "point", st.points.len())?;
                if v >= st.points.len() {
                    if v >= NONE as usize - 1 {
                        return Err(err(format!("`{}`: point index too large", show(t))));
                    }
                    if st.forward.is_none_or(|(m, _)| v > m) {
                        st.forward = Some((v, line_no));
                    }
                }
                if let Some(pt) = pt.filter(|p| !p.is_empty()) {
                    let k = resolve(pt, "texture coordinate", st.texcoords)?;
                    if k >= st.texcoords {
                        return Err(err(format!(
                            "`{}`: texture coordinate {} is not defined ({} so far)",
                            show(t),
                            k + 1,
                            st.texcoords
                        )));
                    }
                }
                let mut nrm = NONE;
                if let Some(pn) = pn {
                    let k = resolve(pn, "normal", st.normals.len())?;
                    if k >= st.normals.len() {
                        return Err(err(format!(
                            "`{}`: normal {} is not defined ({} so far)",
                            show(t),
                            k + 1,
                            st.normals.len()
                        )));
                    }
                    nrm = k as u32;
                }
                st.corners.push(v as u32);
                if kw == b"f" && nrm != NONE {
                    st.any_corner_normal = true;
                }
                if st.any_corner_normal {
                    // One entry per connectivity entry from here on (earlier ones: NONE).
                    st.corner_normals.resize(first + count, NONE);
                    st.corner_normals.push(if kw == b"f" { nrm } else { NONE });
                }
                count += 1;
            }
            if count == 0 {
                return Err(err("no corners".into()));
            }
            let ty = match (kw, count) {
                (b"f", 3) => CellType::TRIANGLE,
                (b"f", _) => CellType::POLYGON,
                (b"l", 2) => CellType::LINE,
                (b"l", _) => CellType::POLY_LINE,
                (_, 1) => CellType::VERTEX,
                _ => CellType::POLY_VERTEX,
            };
            st.cells
                .try_push(ty, &st.corners)
                .map_err(|e| err(format!("not enough memory for the cells: {e}")))?;
        }
        _ if IGNORED.contains(&kw) => {}
        _ => {
            return Err(err(format!(
                "unknown statement `{}` (not an OBJ geometry file?)",
                show(kw)
            )))
        }
    }
    Ok(())
}

fn finish(st: State, name: &str) -> Result<DataSet, ReadError> {
    let n = st.points.len();
    if let Some((v, line)) = st.forward.filter(|&(v, _)| v >= n) {
        return Err(ReadError::invalid(
            name,
            "face",
            Location::Line(line),
            format!(
                "point {} is used but the file defines only {n} points",
                v + 1
            ),
        ));
    }
    let mut point_arrays = Vec::new();
    if st.colors.len() == n && n > 0 && st.colors.iter().all(|c| !c[0].is_nan()) {
        point_arrays.push(DataArray {
            name: "RGB".into(),
            kind: ArrayKind::ColorScalars,
            data_type: ScalarType::F64,
            components: 3,
            values: st.colors.iter().flatten().copied().collect(),
        });
    }
    if st.any_corner_normal {
        if let Some(values) = point_normals(&st) {
            point_arrays.push(DataArray {
                name: "Normals".into(),
                kind: ArrayKind::Normals,
                data_type: ScalarType::F32,
                components: 3,
                values: values.into(),
            });
        }
    }
    Ok(DataSet {
        format: "Wavefront OBJ".into(),
        points: st.points.into(),
        cells: st.cells,
        point_arrays,
        ..DataSet::default()
    })
}

/// One normal per point when every face corner of every point agrees (see the module doc).
fn point_normals(st: &State) -> Option<Vec<f64>> {
    const UNSEEN: u32 = u32::MAX;
    const WITHOUT: u32 = u32::MAX - 1;
    let mut per_point = vec![UNSEEN; st.points.len()];
    let bits = |k: u32| st.normals[k as usize].map(f32::to_bits);
    for (c, ty) in st.cells.types().enumerate() {
        if ty != CellType::TRIANGLE && ty != CellType::POLYGON {
            continue;
        }
        let first = st.cells.offset(c);
        for (k, &p) in (first..).zip(st.cells.cell(c)) {
            let p = p as usize;
            let nk = st.corner_normals.get(k).copied().unwrap_or(NONE);
            let nk = if nk == NONE { WITHOUT } else { nk };
            let cur = per_point[p];
            if cur == UNSEEN {
                per_point[p] = nk;
            } else if cur != nk && (cur == WITHOUT || nk == WITHOUT || bits(cur) != bits(nk)) {
                return None;
            }
        }
    }
    if per_point.contains(&WITHOUT) {
        return None;
    }
    Some(
        per_point
            .iter()
            .flat_map(|&k| {
                if k == UNSEEN {
                    [0.0; 3]
                } else {
                    st.normals[k as usize].map(|v| v as f64)
                }
            })
            .collect(),
    )
}

/// Writes `mesh` as an OBJ file (through [`crate::io::atomic::write_atomic`]): `v x y z` (with
/// `r g b` when the mesh has a 3- or 4-component colour point array), `vn` when it has point
/// normals (then faces are `f a//a b//b c//c`), `f` per triangle, `l` per line segment, `p` per
/// drawn point. Numbers are written in the shortest form that reads back as the same `f64`.
pub fn write_obj(mesh: &Mesh, path: &Path) -> std::io::Result<()> {
    let n = mesh.positions.len();
    let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, m);
    if mesh
        .triangles
        .iter()
        .flatten()
        .chain(mesh.lines.iter().flatten())
        .chain(mesh.vertices.iter())
        .any(|&i| i as usize >= n)
    {
        return Err(bad(format!("a cell refers past the {n} points")));
    }
    let colors = mesh.point_arrays.iter().find(|a| {
        a.kind == ArrayKind::ColorScalars
            && (a.components == 3 || a.components == 4)
            && a.tuples() == n
    });
    let normals = mesh.point_normals().filter(|a| a.tuples() == n);
    crate::io::atomic::write_atomic(path, |w| {
        writeln!(w, "# written by meshshot")?;
        for (i, p) in mesh.positions.iter().enumerate() {
            match colors {
                Some(c) => {
                    let t = c.tuple(i).xyz();
                    writeln!(w, "v {} {} {} {} {} {}", p[0], p[1], p[2], t[0], t[1], t[2])?
                }
                None => writeln!(w, "v {} {} {}", p[0], p[1], p[2])?,
            }
        }
        if let Some(a) = normals {
            for i in 0..n {
                let t = a.tuple(i).xyz();
                if a.data_type == ScalarType::F32 {
                    writeln!(w, "vn {} {} {}", t[0] as f32, t[1] as f32, t[2] as f32)?;
                } else {
                    writeln!(w, "vn {} {} {}", t[0], t[1], t[2])?;
                }
            }
        }
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| i + 1);
            if normals.is_some() {
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            } else {
                writeln!(w, "f {a} {b} {c}")?;
            }
        }
        for l in &mesh.lines {
            writeln!(w, "l {} {}", l[0] + 1, l[1] + 1)?;
        }
        for v in &mesh.vertices {
            writeln!(w, "p {}", v + 1)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(t: &str) -> DataSet {
        parse_obj(t.as_bytes(), "t.obj").unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn index_forms_negative_indices_and_cell_types() {
        let s = parse(
            "# c\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 0.5\nvt 0 0\nvn 0 0 1\n\
             f 1 2 3\nf 1/1 3/1 4/1\nf -4//1 -3//1 -2//1 \\\n -1//1\nf 1/1/1 2/1/1 3/1/1\nl 1 2 3\nl 1 2\np 4\np 1 2\ng x\ns off\n",
        );
        assert_eq!(s.points.len(), 4);
        assert_eq!(
            s.cells.types().collect::<Vec<_>>(),
            vec![
                CellType::TRIANGLE,
                CellType::TRIANGLE,
                CellType::POLYGON,
                CellType::TRIANGLE,
                CellType::POLY_LINE,
                CellType::LINE,
                CellType::VERTEX,
                CellType::POLY_VERTEX
            ]
        );
        assert_eq!(s.cell_count(), 8);
        assert_eq!(s.cells.cell(2), &[0, 1, 2, 3]);
        assert_eq!(s.cells.cell(7), &[0, 1]);
        // Points 0..3 have corners without a normal too: the normals are ignored.
        assert!(s.point_arrays.is_empty());
    }

    #[test]
    fn consistent_normals_and_colours_become_point_arrays() {
        let s = parse("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 5 5 5 1 1 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//1\n");
        let n = s.point_arrays.iter().find(|a| a.name == "Normals").unwrap();
        assert_eq!(
            n.values,
            vec![0., 0., 1., 0., 0., 1., 0., 0., 1., 0., 0., 0.]
        );
        let c = s.point_arrays.iter().find(|a| a.name == "RGB").unwrap();
        assert_eq!(c.values.slice(3..6), [0.0, 1.0, 0.0]);
        let s = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 1 0\nf 1//1 2//1 3//1\nf 2//2 4//2 3//2\n");
        assert!(s.point_arrays.is_empty());
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 0\n", "t.obj").unwrap_err();
        assert_eq!(e.location, Location::Line(5));
        let e = parse_obj(b"v 0 0 0\nf 1 2 3\nv 1 0 0\n", "t.obj").unwrap_err();
        assert_eq!(e.location, Location::Line(2));
        assert!(e.message().contains("point 3"), "{e}");
        let e = parse_obj(b"v 0 0 0\nv 1 x 0\n", "t.obj").unwrap_err();
        assert_eq!(e.location, Location::Line(2));
        let e = parse_obj(b"v 0 0 0\nbogus 1\n", "t.obj").unwrap_err();
        assert!(e.message().contains("unknown statement"), "{e}");
    }
}
