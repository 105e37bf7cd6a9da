//! The course's triangle text reader: `ws_tris.txt` (through `MESHSHOT_REFDATA`, checked against
//! the 2021 VTK file it was made from) and hand-made texts in, meshes or one-line errors out.

mod common;
use common::refdata;

use meshshot_core::io::tris_txt::{parse_tris_txt, read_tris_txt_file};
use meshshot_core::mesh::ArrayKind;
use std::path::Path;

#[test]
fn course_ws_tris() {
    let Some(path) = refdata("2023/ws_tris.txt") else {
        return;
    };
    let m = read_tris_txt_file(&path).unwrap();
    assert_eq!(m.format, "course triangle text");
    assert_eq!(m.triangles.len(), 14702);
    assert_eq!(m.positions.len(), 3 * 14702);
    assert_eq!(m.triangles[5], [15, 16, 17]);
    assert_eq!(m.positions.get(0), [-4.50408, -9.3236, 6.75384]);
    assert_eq!(m.positions.get(1), [-4.50872, -9.27984, 7.13056]);
    assert_eq!(m.positions.get(2), [-4.81912, -9.29824, 6.9384]);
    let c = m.point_array("color").unwrap();
    assert_eq!((c.kind, c.components), (ArrayKind::ColorScalars, 3));
    assert_eq!(c.tuple(0), &[0.792784, 0.242060, 0.0]);
    let n = m.point_normals().unwrap();
    assert_eq!(n.name, "Normals");
    assert_eq!(n.tuple(0), &[-0.012525, -0.993275, 0.115096]);
}

/// `ws_tris.txt` is the 2021 VTK file's triangles, in order, rounded to 6 decimals.
#[test]
fn ws_tris_matches_the_2021_vtk_file() {
    let (Some(txt), Some(vtk)) = (
        refdata("2023/ws_tris.txt"),
        refdata("2021/proj1f_geometry.vtk"),
    ) else {
        return;
    };
    let t = read_tris_txt_file(&txt).unwrap();
    let v = meshshot_core::io::vtk::read_vtk_file(&vtk).unwrap();
    assert_eq!(t.triangles.len(), v.triangles.len());
    let (tn, vn) = (t.point_normals().unwrap(), v.point_normals().unwrap());
    for (i, tri) in v.triangles.iter().enumerate() {
        for (k, &corner) in tri.iter().enumerate() {
            let (p, q) = (v.positions.get(corner as usize), t.positions.get(3 * i + k));
            for d in 0..3 {
                assert!(
                    (p[d] - q[d]).abs() < 6e-7,
                    "triangle {i} corner {k}: {p:?} vs {q:?}"
                );
            }
            let (a, b) = (vn.tuple(corner as usize), tn.tuple(3 * i + k));
            for d in 0..3 {
                assert!(
                    (a.get(d) - b.get(d)).abs() < 6e-7,
                    "normal {i}/{k}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

#[test]
fn hand_made_texts() {
    let text = "2\r\n\
        0 0 0 / 1 0 0 / 0 0 1\r\n1 0 0 / 0 1 0 / 0 0 1\r\n0 1 0 / 0 0 1 / 0 0 1\r\n\
        \r\n\
        0 0 1 1 1 1 0 0 1\n  1 0 1   0.5 0.5 0.5   0 0 1\n0 1 1/0.25 0.25 0.25/0 0 1\n\n";
    let m = parse_tris_txt(text, "t.txt").unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
    assert_eq!(m.positions.get(5), [0.0, 1.0, 1.0]);
    assert_eq!(
        m.point_array("color").unwrap().tuple(5),
        &[0.25, 0.25, 0.25]
    );

    let nan = "2\n0 0 0 1 1 1 0 0 1\n1 0 0 1 1 1 0 0 1\n0 1 0 1 1 1 0 0 1\n\
        nan 0 0 1 1 1 0 0 1\n1 0 0 1 1 1 0 0 1\n0 1 0 1 1 1 0 0 1\n";
    let m = parse_tris_txt(nan, "t.txt").unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.stats.nonfinite_triangles, 1);
    assert_eq!(m.positions.len(), 6);

    let empty = parse_tris_txt("0\n", "t.txt").unwrap();
    assert!(empty.triangles.is_empty());
}

fn err(text: &str) -> String {
    match parse_tris_txt(text, "t.txt") {
        Ok(m) => panic!("expected an error, got {} triangles", m.triangles.len()),
        Err(e) => {
            let s = e.to_string();
            assert!(!s.contains('\n'), "{s}");
            s
        }
    }
}

#[test]
fn bad_texts() {
    assert_eq!(
        err(""),
        "t.txt: line 1: empty file: expected a triangle count"
    );
    assert_eq!(
        err("\n\n"),
        "t.txt: line 1: empty file: expected a triangle count"
    );
    assert!(err("two\n").starts_with("t.txt: line 1: expected a triangle count, found 'two'"));
    let s = err("\n1000000000000000\n0 0 0 1 1 1 0 0 1\n");
    assert!(
        s.starts_with("t.txt: line 2: 1000000000000000 triangles need"),
        "{s}"
    );
    let s = err("1\n0 0 0 1 1 1 0 0 1\n1 0 0 1 1 1 0 0 1\n");
    assert!(
        s.starts_with("t.txt: line 1: 1 triangles need 3 corner lines"),
        "{s}"
    );
    let s = err("1\n0 0 0 1 1 1 0 0 1\n1 0 x 1 1 1 0 0 1\n0 1 0 1 1 1 0 0 1\n");
    assert_eq!(s, "t.txt: line 3: 'x' is not a number");
    let s = err("1\n0 0 0 1 1 1 0 0 1\n1 0 0 1 1 1 0 0\n0 1 0 1 1 1 0 0 1\n");
    assert!(s.starts_with("t.txt: line 3: expected 9 numbers"), "{s}");
    let s = err("1\n0 0 0 1 1 1 0 0 1 4\n1 0 0 1 1 1 0 0 1\n0 1 0 1 1 1 0 0 1\n");
    assert!(s.starts_with("t.txt: line 2: more than 9 numbers"), "{s}");
    let s = err("1\n0 0 0 1 1 1 0 0 1\n\n1 0 0 1 1 1 0 0 1\n");
    assert!(
        s.starts_with("t.txt: line 5: unexpected end of file"),
        "{s}"
    );
    let s = err("1\n0 0 0 1 1 1 0 0 1\n1 0 0 1 1 1 0 0 1\n0 1 0 1 1 1 0 0 1\n0 0 0\n");
    assert!(
        s.starts_with("t.txt: line 5: text after the 1 triangles"),
        "{s}"
    );
}

#[test]
fn bad_files() {
    let e = read_tris_txt_file(Path::new("/no/such/tris.txt")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/no/such/tris.txt: cannot read it: "),
        "{e}"
    );
    let dir = std::env::temp_dir().join(format!("meshshot-tris-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = read_tris_txt_file(&dir).unwrap_err();
    assert!(e.to_string().contains("cannot read it"), "{e}");
    let bin = dir.join("bin.txt");
    std::fs::write(&bin, b"1\n0 0 0 \xff\n").unwrap();
    let e = read_tris_txt_file(&bin).unwrap_err();
    assert!(
        e.to_string().ends_with("bin.txt: line 2: not UTF-8 text"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]
        #[test]
        fn random_texts(words in prop::collection::vec(
            prop::sample::select(vec!["0", "1", "2", "-1.5", "/", "\n", "\n\n", "nan", "x", "9999999999999999999", " "]),
            0..80,
        )) {
            let text: String = words.concat();
            if let Ok(m) = parse_tris_txt(&text, "t.txt") {
                prop_assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
            }
        }
    }
}
