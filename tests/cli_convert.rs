//! `meshshot convert IN OUT` as a process: a mesh in, the drawn geometry written in the format of
//! OUT's extension out. Checked by drawing the written file again (the same pixels where the
//! format keeps colours and normals, the same coverage where it cannot) and, when
//! `MESHSHOT_PYTHON` is set, by reading it back with VTK's own readers.

mod common;
use common::{meshshot, refdata};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("meshshot-cli-convert-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what}: status {:?}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Renders `mesh` with a fixed camera and Gouraud shading; returns the decoded RGB bytes.
fn render(mesh: &Path, out: &Path, color_by: Option<&str>) -> Vec<u8> {
    let mut args: Vec<std::ffi::OsString> = vec![
        "render".into(),
        mesh.into(),
        "-o".into(),
        out.into(),
        "--size".into(),
        "300x300".into(),
        "--camera".into(),
        "eye=30,20,40:focus=0,0,0:up=0,1,0:angle=30".into(),
        "--shading".into(),
        "gouraud".into(),
    ];
    if let Some(c) = color_by {
        args.push("--color-by".into());
        args.push(c.into());
    }
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    ok(&meshshot(&refs), &format!("render {}", mesh.display()));
    meshshot_core::io::image::read_image(out).unwrap().rgb
}

fn coverage(rgb: &[u8]) -> Vec<bool> {
    rgb.chunks_exact(3).map(|p| p != [0, 0, 0]).collect()
}

#[test]
fn every_format_draws_what_the_input_draws() {
    let Some(input) = refdata("2021/proj1f_geometry.vtk") else {
        return;
    };
    let dir = temp_dir("formats");
    let expected = render(&input, &dir.join("expected.png"), Some("hardyglobal"));
    assert!(coverage(&expected).iter().filter(|&&c| c).count() > 10_000);
    for (ext, ascii, exact) in [
        ("vtk", false, true),
        ("vtk", true, true),
        ("vtp", false, true),
        ("vtp", true, true),
        ("ply", false, true),
        ("ply", true, true),
        // OBJ keeps positions and normals but no scalars, STL only the triangles: same coverage.
        ("obj", false, false),
        ("stl", false, false),
    ] {
        let out = dir.join(format!("m{}.{ext}", if ascii { "-ascii" } else { "" }));
        let mut args = vec![
            std::ffi::OsStr::new("convert"),
            input.as_os_str(),
            out.as_os_str(),
        ];
        if ascii {
            args.push(std::ffi::OsStr::new("--ascii"));
        }
        ok(&meshshot(&args), &format!("convert to {}", out.display()));
        let png = dir.join(format!(
            "{}.png",
            out.file_name().unwrap().to_string_lossy()
        ));
        let got = render(&out, &png, exact.then_some("hardyglobal"));
        if exact {
            let differing = expected
                .chunks_exact(3)
                .zip(got.chunks_exact(3))
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing,
                0,
                "{}: pixels differ from the input's",
                out.display()
            );
        } else {
            assert_eq!(
                coverage(&got),
                coverage(&expected),
                "{}: coverage differs from the input's",
                out.display()
            );
        }
    }
}

#[test]
fn written_files_read_in_vtk() {
    let Some(input) = refdata("2021/proj1f_geometry.vtk") else {
        return;
    };
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (needed to read converted files with VTK)");
        return;
    };
    let dir = temp_dir("vtk");
    let mut files = Vec::new();
    for ext in ["vtk", "vtp", "stl", "ply", "obj"] {
        let out = dir.join(format!("m.{ext}"));
        ok(
            &meshshot(&[
                std::ffi::OsStr::new("convert"),
                input.as_os_str(),
                out.as_os_str(),
            ]),
            ext,
        );
        files.push(out);
    }
    // VTK's own readers: every file holds the course mesh's 14702 triangles.
    let script = r#"
import sys, vtk
readers = {"vtk": vtk.vtkPolyDataReader, "vtp": vtk.vtkXMLPolyDataReader,
           "stl": vtk.vtkSTLReader, "ply": vtk.vtkPLYReader, "obj": vtk.vtkOBJReader}
for path in sys.argv[1:]:
    r = readers[path.rsplit(".", 1)[1]]()
    r.SetFileName(path)
    r.Update()
    out = r.GetOutput()
    print(path.rsplit(".", 1)[1], out.GetNumberOfCells(), out.GetPointData().GetNumberOfArrays())
"#;
    let out = Command::new(python)
        .arg("-c")
        .arg(script)
        .args(&files)
        .output()
        .expect("run python");
    ok(&out, "python");
    let text = String::from_utf8_lossy(&out.stdout);
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f[1], "14702", "{line}");
        // The point arrays (hardyglobal, normals) survive where the format can hold them.
        if f[0] == "vtk" || f[0] == "vtp" {
            assert!(f[2].parse::<usize>().unwrap() >= 2, "{line}");
        }
    }
    assert_eq!(text.lines().count(), 5, "{text}");
}

#[test]
fn unknown_output_format_is_refused_before_reading() {
    let dir = temp_dir("bad");
    // The input does not exist: the output's extension is judged first.
    let out = meshshot(&[
        std::ffi::OsStr::new("convert"),
        dir.join("missing.vtk").as_os_str(),
        dir.join("x.gif").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot write '.gif' files"), "{err}");
    assert!(err.contains(".vtk, .vtp, .stl, .ply, .obj"), "{err}");
}

#[test]
fn a_file_with_nothing_to_draw_is_an_error_saying_what_it_holds() {
    let dir = temp_dir("empty");
    let path = dir.join("points.vtk");
    std::fs::write(
        &path,
        "# vtk DataFile Version 3.0\np\nASCII\nDATASET POLYDATA\nPOINTS 16 float\n\
         0 0 0 1 0 0 2 0 0 3 0 0 0 1 0 1 1 0 2 1 0 3 1 0 0 2 0 1 2 0 2 2 0 3 2 0 0 3 0 1 3 0 2 3 0 3 3 0\n",
    )
    .unwrap();
    let out = meshshot(&[
        std::ffi::OsStr::new("convert"),
        path.as_os_str(),
        dir.join("o.vtk").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("16 points, no cells"), "{err}");
    assert!(!dir.join("o.vtk").exists());
}

#[test]
fn color_by_a_missing_array_lists_the_arrays_there_are() {
    let dir = temp_dir("colorby");
    let path = dir.join("t.vtk");
    std::fs::write(
        &path,
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n\
         0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\nCELL_DATA 1\nSCALARS region int\n\
         LOOKUP_TABLE default\n7\nPOINT_DATA 3\nSCALARS temp float\nLOOKUP_TABLE default\n1 2 3\n",
    )
    .unwrap();
    let out = meshshot(&[
        std::ffi::OsStr::new("render"),
        path.as_os_str(),
        std::ffi::OsStr::new("--color-by"),
        std::ffi::OsStr::new("pressure"),
        std::ffi::OsStr::new("-o"),
        dir.join("x.png").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(r#"no point or cell array named "pressure" (point arrays: "temp"; cell arrays: "region")"#),
        "{err}"
    );
}
