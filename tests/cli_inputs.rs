//! `meshshot render` with several inputs and edges: two VTK-written files drawn together
//! (positional, or each as `--input`) equal one file holding both meshes in that order, written
//! by VTK's `vtkAppendPolyData` (through `MESHSHOT_PYTHON`), byte for byte, with edges and
//! without; `movie --edges` frames equal `render --edges`; and the refusals name the option.

mod common;
use common::{fails, ok, s, tmp};

use std::path::Path;
use std::process::Command;

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

/// Two meshes with a scalar `s` (quads, and a concave polygon beside triangles) and the two
/// appended by VTK, written by VTK's legacy writer.
const WRITE: &str = r#"
import sys, vtk
out = sys.argv[1]
def poly(coords, cells, offset):
    pts = vtk.vtkPoints(); pts.SetDataTypeToDouble()
    sc = vtk.vtkDoubleArray(); sc.SetName("s")
    for c in coords:
        pts.InsertNextPoint(*c); sc.InsertNextValue(c[0] * 0.3 + c[1] + offset)
    arr = vtk.vtkCellArray()
    for c in cells:
        arr.InsertNextCell(len(c), c)
    pd = vtk.vtkPolyData(); pd.SetPoints(pts); pd.SetPolys(arr)
    pd.GetPointData().SetScalars(sc)
    return pd
def write(pd, name):
    w = vtk.vtkPolyDataWriter(); w.SetFileName(f"{out}/{name}.vtk"); w.SetInputData(pd)
    w.SetFileTypeToBinary(); w.Write()
a = poly([(x, y, 0.2 * x * y) for y in range(4) for x in range(5)],
         [[y*5+x, y*5+x+1, (y+1)*5+x+1, (y+1)*5+x] for y in range(3) for x in range(4)], 0.0)
b = poly([(1, 0.5, 1), (4, 0.5, -1), (4, 2.5, -1), (3, 2.5, 0), (3, 1.5, 0), (1, 1.5, 1),
          (0, 3, 2), (2, 3, 2), (1, 4, 1)],
         [[0, 1, 2, 3, 4, 5], [6, 7, 8]], 1.0)
write(a, "a"); write(b, "b")
app = vtk.vtkAppendPolyData(); app.AddInputData(a); app.AddInputData(b); app.Update()
write(app.GetOutput(), "both")
"#;

#[test]
fn two_inputs_equal_one_file_holding_both() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (needed to write the meshes with VTK)");
        return;
    };
    let dir = tmp("two");
    std::fs::create_dir_all(&dir).unwrap();
    let run = Command::new(&python)
        .args(["-c", WRITE])
        .arg(&dir)
        .output()
        .expect("MESHSHOT_PYTHON could not be started");
    assert!(
        run.status.success(),
        "the VTK script failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (a, b, both) = (dir.join("a.vtk"), dir.join("b.vtk"), dir.join("both.vtk"));
    let view = [
        "--size",
        "160x120",
        "--camera",
        "orbit:150/1000",
        "--ssaa",
        "2",
    ];
    for extra in [vec![], vec!["--edge-width", "2", "--edges=black"]] {
        let png = |n: &str| dir.join(format!("{n}{}.png", extra.len()));
        let run = |name: &str, inputs: &[&str]| {
            let out = png(name);
            let mut args = vec!["render", "-o", s(&out)];
            args.extend(inputs);
            args.extend(view);
            args.extend(&extra);
            ok(&args);
            bytes(&out)
        };
        let want = run("one", &[s(&both)]);
        assert_eq!(run("positional", &[s(&a), s(&b)]), want, "{extra:?}");
        assert_eq!(
            run("flags", &["--input", s(&a), "--input", s(&b)]),
            want,
            "{extra:?}"
        );
        assert_eq!(run("mixed", &[s(&a), "--input", s(&b)]), want, "{extra:?}");
    }
    // The edges change the picture (the comparison above is not of two empty images).
    assert_ne!(bytes(&dir.join("one0.png")), bytes(&dir.join("one3.png")));
}

#[test]
fn movie_frames_with_edges_equal_render_with_edges() {
    let dir = tmp("movie");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = dir.join("sphere.vtk");
    meshshot_core::io::vtk_write::write_vtk(&meshshot_core::generate::sphere(8), &mesh, true)
        .unwrap();
    let frames = dir.join("frames");
    let view = ["--size", "64x48", "--edges=white", "--edge-width", "2"];
    let mut args = vec!["movie", "-q", "--frames", "4", "-o", s(&frames), s(&mesh)];
    args.extend(view);
    ok(&args);
    for i in [0, 2] {
        let png = dir.join(format!("render{i}.png"));
        let camera = format!("orbit:{i}/4");
        let mut args = vec!["render", s(&mesh), "-o", s(&png), "--camera", &camera];
        args.extend(view);
        ok(&args);
        let frame =
            meshshot_core::io::image::read_image(&frames.join(format!("frame{i:04}.png"))).unwrap();
        let render = meshshot_core::io::image::read_image(&png).unwrap();
        assert_eq!(frame, render, "frame {i}");
    }
}

#[test]
fn bad_input_options_are_named() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = dir.join("sphere.vtk");
    meshshot_core::io::vtk_write::write_vtk(&meshshot_core::generate::sphere(4), &mesh, true)
        .unwrap();
    let out = dir.join("out.png");
    let with = |opt: &str| format!("{}:{opt}", s(&mesh));
    for (args, says) in [
        (vec!["--input".to_string(), with("opacity=2")], "opacity"),
        (vec!["--input".to_string(), with("colour=red")], "colour"),
        (vec!["--input".to_string(), with("edges=maybe")], "edges="),
        (vec!["--input".to_string(), with("color-by=nope")], "nope"),
        (
            vec!["--opacity".to_string(), "1.5".to_string()],
            "--opacity",
        ),
        (
            vec!["--edge-width".to_string(), "0".to_string()],
            "--edge-width",
        ),
        (
            vec!["--edges".to_string(), s(&mesh).to_string()],
            "put --edges after the inputs",
        ),
        (
            vec![
                "--input".to_string(),
                dir.join("missing.vtk").display().to_string(),
            ],
            "missing.vtk",
        ),
    ] {
        let mut all = vec!["render", "-o", s(&out), "--size", "32x32"];
        all.extend(args.iter().map(String::as_str));
        fails(&all, says);
    }
    // A per-input colour-by error names the file.
    fails(
        &[
            "render",
            "-o",
            s(&out),
            "--size",
            "32x32",
            s(&mesh),
            "--input",
            &with("color-by=nope"),
        ],
        "sphere.vtk",
    );
}

#[test]
fn an_input_with_its_own_edges_equals_the_shared_edges() {
    // One input: `--input FILE:edges=red` at --edge-width 3 draws what `FILE --edges=red
    // --edge-width 3` draws, and `:edges=off` what no --edges draws.
    let dir = tmp("own");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = dir.join("sphere.vtk");
    meshshot_core::io::vtk_write::write_vtk(&meshshot_core::generate::sphere(6), &mesh, true)
        .unwrap();
    let png = |n: &str| dir.join(format!("{n}.png"));
    let small = ["--size", "80x60"];
    let run = |name: &str, args: &[&str]| {
        let out = png(name);
        let mut all = vec!["render", "-o", s(&out)];
        all.extend(args);
        all.extend(small);
        ok(&all);
        bytes(&out)
    };
    let own = format!("{}:edges=red", s(&mesh));
    let shared = run("shared", &[s(&mesh), "--edges=red", "--edge-width", "3"]);
    assert_eq!(run("own", &["--input", &own, "--edge-width", "3"]), shared);
    let off = format!("{}:edges=off", s(&mesh));
    let none = run("none", &[s(&mesh)]);
    assert_eq!(run("off", &["--edges=red", "--input", &off]), none);
    assert_ne!(shared, none);
}
