//! `meshshot info` as a process: a mesh file in, a report on stdout and exit 0 out; a bad file
//! gives one line on stderr and exit 2.

mod common;
use common::refdata;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn info(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshshot"))
        .arg("info")
        .args(args)
        .output()
        .expect("run meshshot")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("meshshot-cli-info-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn reports_a_hand_made_file() {
    let dir = temp_dir("ok");
    let path = dir.join("quad.vtk");
    std::fs::write(
        &path,
        "# vtk DataFile Version 3.0\nq\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n\
         0 0 0 1 0 0 1 1 0 0 1 2\nPOLYGONS 1 5\n4 0 1 2 3\n\
         POINT_DATA 4\nSCALARS temp double\nLOOKUP_TABLE default\n1 2 3 4.5\n",
    )
    .unwrap();
    let out = info(&[path.as_os_str()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    for want in [
        "format:     legacy VTK 3.0, ASCII, POLYDATA",
        "points:     4",
        "triangles:  2",
        "polygons split as fans:       1 (1 triangles",
        "bounds:     x [0, 1]  y [0, 1]  z [0, 2]",
        "  temp: SCALARS, double, 1 component, 4 tuples",
        "    range [1, 4.5]",
        "cell arrays: none",
    ] {
        assert!(stdout.contains(want), "missing `{want}` in:\n{stdout}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn reports_the_course_files() {
    let (Some(d1), Some(ws)) = (
        refdata("2016/1d/proj1d_geometry.vtk"),
        refdata("2023/ws_tris.txt"),
    ) else {
        return;
    };
    let out = info(&[d1.as_os_str()]);
    assert_eq!(out.status.code(), Some(0));
    let s = text(&out.stdout);
    for want in [
        "legacy VTK 3.0, BINARY, POLYDATA",
        "points:     24538",
        "triangles:  42281",
        "hardyglobal: SCALARS, float, 1 component, 24538 tuples",
        "Normals: NORMALS, float, 3 components",
        "avtOriginalBounds: FIELD, double, 1 component, 6 tuples",
        "    values -10 10 -10 10 -10 10",
    ] {
        assert!(s.contains(want), "missing `{want}` in:\n{s}");
    }
    let out = info(&[ws.as_os_str()]);
    assert_eq!(out.status.code(), Some(0));
    let s = text(&out.stdout);
    assert!(s.contains("format:     course triangle text"), "{s}");
    assert!(s.contains("triangles:  14702"), "{s}");
    assert!(s.contains("color: COLOR_SCALARS"), "{s}");
}

#[test]
fn bad_files_exit_2_with_one_line() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.vtk");
    std::fs::write(
        &bad,
        "# vtk DataFile Version 3.0\nq\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 1 oops 0\n",
    )
    .unwrap();
    let missing = dir.join("missing.vtk");
    let txt = dir.join("short.txt");
    std::fs::write(&txt, "3\n0 0 0 1 1 1 0 0 1\n").unwrap();
    let cases: [(&Path, &str); 4] = [
        (
            &bad,
            "POINTS at line 6: value 4 of 6: 'oops' is not a valid number",
        ),
        (&missing, "cannot read it"),
        (&dir, "cannot read it"),
        (&txt, "line 1: 3 triangles need 9 corner lines"),
    ];
    for (path, want) in cases {
        let out = info(&[path.as_os_str()]);
        assert_eq!(out.status.code(), Some(2), "{}", path.display());
        assert!(out.stdout.is_empty());
        let err = text(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("meshshot: error: "), "{err}");
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains(want), "missing `{want}` in {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn no_file_is_a_usage_error() {
    let out = info(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("FILE"));
}
