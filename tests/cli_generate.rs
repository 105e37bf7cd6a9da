//! `meshshot generate` end to end: command lines in, exit codes, summaries and VTK files (read back) out.

mod common;
use common::{meshshot, tmp};

use std::path::PathBuf;

#[test]
fn every_kind_writes_a_readable_file() {
    for (kind, size, triangles) in [
        ("torus", "--triangles=10k", Some(10_000)),
        ("height-field", "--triangles=10000", Some(10_082)),
        ("heightfield", "--resolution=10", Some(162)),
        ("sphere", "--resolution=20", Some(4 * 20 * 19)),
        ("isosurface", "--resolution=24", None),
    ] {
        let path = tmp(&format!("{kind}.vtk"));
        let _ = std::fs::remove_file(&path);
        let p = path.to_str().unwrap();
        let out = meshshot(&["generate", kind, "-o", p, size]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{kind}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(stdout.lines().count(), 1, "{stdout}");
        assert!(path.is_file(), "{kind}: no file");
        let mesh = meshshot_core::io::read_mesh(&path).expect("read back");
        if let Some(t) = triangles {
            assert_eq!(mesh.triangles.len(), t, "{kind}");
        }
        let line = stdout.trim();
        let canonical = if kind == "heightfield" {
            "height-field"
        } else {
            kind
        };
        assert_eq!(
            line,
            format!(
                "{canonical}: {} points, {} triangles -> {p}",
                mesh.positions.len(),
                mesh.triangles.len()
            )
        );
        let s = mesh.point_array("hardyglobal").expect("hardyglobal");
        assert_eq!((s.data_type.legacy_name(), s.components), ("double", 1));
        assert!(s.values.iter().all(|v| (1.0..6.0).contains(&v)));
        let n = mesh.point_normals().expect("Normals");
        assert_eq!(n.data_type.legacy_name(), "float");
        assert_eq!(n.tuples(), mesh.positions.len());
    }
}

#[test]
fn ascii_and_binary_hold_the_same_mesh() {
    let a = tmp("torus_ascii.vtk");
    let b = tmp("torus_binary.vtk");
    let d = tmp("torus_default.vtk");
    for (path, flag) in [(&a, Some("--ascii")), (&b, Some("--binary")), (&d, None)] {
        let mut args = vec!["generate", "torus", "--resolution", "12", "-o"];
        args.push(path.to_str().unwrap());
        args.extend(flag);
        assert_eq!(meshshot(&args).status.code(), Some(0));
    }
    let head = |p: &PathBuf| std::fs::read(p).unwrap()[..60].to_vec();
    assert!(String::from_utf8_lossy(&head(&a)).contains("\nASCII\n"));
    assert!(String::from_utf8_lossy(&head(&b)).contains("\nBINARY\n"));
    assert_eq!(std::fs::read(&b).unwrap(), std::fs::read(&d).unwrap());
    let ma = meshshot_core::io::read_mesh(&a).unwrap();
    let mb = meshshot_core::io::read_mesh(&b).unwrap();
    assert_eq!(ma.positions, mb.positions);
    assert_eq!(ma.triangles, mb.triangles);
    assert_eq!(ma.point_arrays, mb.point_arrays);
    // What was written is the generator's mesh rounded to the declared types.
    let mut m = meshshot_core::generate::torus(12);
    meshshot_core::generate::round_to_file_types(&mut m);
    assert_eq!(mb.positions, m.positions);
    assert_eq!(mb.triangles, m.triangles);
    assert_eq!(
        mb.point_array("hardyglobal").unwrap().values,
        m.point_array("hardyglobal").unwrap().values
    );
    assert_eq!(
        mb.point_normals().unwrap().values,
        m.point_normals().unwrap().values
    );
}

#[test]
fn bad_kind_is_a_one_line_error_with_exit_2() {
    let p = tmp("never.vtk");
    let out = meshshot(&["generate", "cube", "-o", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("unknown mesh kind 'cube'"), "{stderr}");
    assert!(!p.exists());
}

#[test]
fn bad_sizes_are_errors() {
    let p = tmp("never2.vtk");
    let p = p.to_str().unwrap();
    for args in [
        vec!["generate", "torus", "-o", p, "--triangles", "0"],
        vec!["generate", "height-field", "-o", p, "--resolution", "1"],
        vec!["generate", "torus", "-o", p, "--triangles", "many"],
        vec![
            "generate",
            "torus",
            "-o",
            p,
            "--triangles",
            "10",
            "--resolution",
            "3",
        ],
        vec!["generate", "torus", "-o", p, "--ascii", "--binary"],
    ] {
        let out = meshshot(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty());
    }
    assert!(!std::path::Path::new(p).exists());
}

#[test]
fn help_describes_every_option() {
    let out = meshshot(&["generate", "--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    for word in [
        "--output",
        "--triangles",
        "--resolution",
        "--ascii",
        "--binary",
        "isosurface",
        "height-field",
        "sphere",
    ] {
        assert!(help.contains(word), "--help lacks {word}:\n{help}");
    }
}
