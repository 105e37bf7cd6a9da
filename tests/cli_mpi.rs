//! `meshshot` under `mpirun --oversubscribe -n P` (P = 1..4, the `mpi` feature): the image
//! rank 0 writes is byte-identical to the one-process image for the generated meshes, for the
//! course's 2021 mesh in course mode (and equals the course's answer), and for a `.pvtu` that
//! VTK wrote in 4 pieces (each rank reading its pieces) against VTK's whole `.vtu`; `movie` splits the frames over the ranks;
//! a piece that cannot be read ends every rank with one message and no output. Every `mpirun`
//! runs under a 120 s timeout (killed and failed past it).
#![cfg(feature = "mpi")]

mod common;
use common::{ok, s, tmp, BIN};

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const TIMEOUT: Duration = Duration::from_secs(120);

/// `mpirun --oversubscribe -n ranks meshshot args...`, killed after [`TIMEOUT`].
fn mpirun(ranks: usize, args: &[&str]) -> Output {
    let n = ranks.to_string();
    let mut child = Command::new("mpirun")
        .args(["--oversubscribe", "-n", &n, BIN])
        .args(args)
        // We run as root in CI; Open MPI refuses that without these.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun (install openmpi-bin, or see .ci/run)");
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if t0.elapsed() > TIMEOUT {
            child.kill().ok();
            let o = child.wait_with_output().unwrap();
            panic!(
                "mpirun -n {ranks} {args:?} still running after {TIMEOUT:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn mpirun_ok(ranks: usize, args: &[&str]) -> String {
    let o = mpirun(ranks, args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "mpirun -n {ranks} {args:?}: {err}");
    err
}

fn same_bytes(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

#[test]
fn generated_meshes_render_byte_identical_on_1_to_4_ranks() {
    for kind in ["torus", "height-field", "isosurface"] {
        let mesh = tmp(&format!("{kind}.vtk"));
        ok(&["generate", kind, "--triangles", "30k", "-o", s(&mesh)]);
        let view = ["--size", "320x240", "--threads", "1"];
        let one = tmp(&format!("{kind}_one.pnm"));
        let mut args = vec!["render", s(&mesh), "-o", s(&one)];
        args.extend(view);
        ok(&args);
        for ranks in 1..=4 {
            let out = tmp(&format!("{kind}_p{ranks}.pnm"));
            let mut args = vec!["render", s(&mesh), "-o", s(&out), "--stats"];
            args.extend(view);
            let err = mpirun_ok(ranks, &args);
            same_bytes(&one, &out);
            if ranks > 1 {
                assert!(err.contains(&format!("stats: ranks: {ranks}")), "{err}");
                for r in 0..ranks {
                    assert!(err.contains(&format!("stats: rank {r}: share ")), "{err}");
                }
            }
            // One "wrote" line: only rank 0 writes.
            assert_eq!(err.matches("wrote ").count(), 1, "{err}");
        }
    }
}

#[test]
fn course_2021_mesh_in_course_mode_matches_on_1_to_4_ranks() {
    let Some(input) = common::refdata("2021/proj1f_geometry.vtk") else {
        return;
    };
    let Some(answer) = common::refdata("2021/1f/proj1F_answer.png") else {
        return;
    };
    let one = tmp("1f_one.pnm");
    ok(&[
        "course",
        "1f",
        "--edition",
        "2021",
        "--input",
        s(&input),
        "-o",
        s(&one),
    ]);
    for ranks in 1..=4 {
        let out = tmp(&format!("1f_p{ranks}.pnm"));
        mpirun_ok(
            ranks,
            &[
                "course",
                "1f",
                "--edition",
                "2021",
                "--input",
                s(&input),
                "-o",
                s(&out),
            ],
        );
        same_bytes(&one, &out);
    }
    // And the course's own answer (SPEC §7: 0 pixels differ).
    let ours = meshshot_core::io::image::read_image(&one).unwrap();
    let theirs = meshshot_core::io::image::read_image(&answer).unwrap();
    assert_eq!((ours.width, ours.height), (theirs.width, theirs.height));
    assert!(
        ours.rgb == theirs.rgb,
        "the 1F image differs from the course's answer"
    );
}

/// VTK writes a torus as one `.vtu` and as a `.pvtu` of 4 pieces (`vtkExtractUnstructuredGridPiece`
/// feeding `vtkXMLPUnstructuredGridWriter`); the pieces under 1..4 and 6 ranks give the whole file's
/// one-process image. The mesh holds its normals, so the points that pieces duplicate shade the same.
#[test]
fn vtk_pvtu_in_4_pieces_matches_its_whole_vtu_on_1_to_4_ranks() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (needed to write the .pvtu with VTK)");
        return;
    };
    let dir = tmp("pvtu");
    std::fs::create_dir_all(&dir).unwrap();
    let legacy = dir.join("torus.vtk");
    ok(&["generate", "torus", "--triangles", "20k", "-o", s(&legacy)]);
    let script = r#"
import sys, vtk
src, d = sys.argv[1], sys.argv[2]
r = vtk.vtkPolyDataReader(); r.SetFileName(src); r.Update()
a = vtk.vtkAppendFilter(); a.SetInputData(r.GetOutput()); a.Update()
grid = a.GetOutput()
w = vtk.vtkXMLUnstructuredGridWriter(); w.SetFileName(d + "/whole.vtu"); w.SetInputData(grid); w.Write()
piece = vtk.vtkExtractUnstructuredGridPiece(); piece.SetInputData(grid)
p = vtk.vtkXMLPUnstructuredGridWriter(); p.SetFileName(d + "/pieces.pvtu")
p.SetInputConnection(piece.GetOutputPort())
p.SetNumberOfPieces(4); p.SetStartPiece(0); p.SetEndPiece(3); p.Write()
"#;
    let o = Command::new(python)
        .args(["-c", script, s(&legacy), s(&dir)])
        .output()
        .expect("run python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for k in 0..4 {
        assert!(dir.join(format!("pieces_{k}.vtu")).is_file(), "piece {k}");
    }
    // Ranks 1..4, and 6 (more ranks than pieces: every rank reads the whole file; radix-k
    // rounds of 2 and 3); then a view
    // whose framing needs the whole file's bounds and colour range on every rank.
    let views: [&[&str]; 2] = [
        &["--size", "300x300", "--threads", "1"],
        &[
            "--size",
            "240x200",
            "--threads",
            "1",
            "--projection",
            "orthographic",
            "--view",
            "xz",
            "--scalar-bar",
            "--color-by",
            "Normals:2",
        ],
    ];
    let (vtu, pvtu) = (dir.join("whole.vtu"), dir.join("pieces.pvtu"));
    for (v, view) in views.iter().enumerate() {
        let whole = dir.join(format!("whole_{v}.png"));
        let mut args = vec!["render", s(&vtu), "-o", s(&whole)];
        args.extend_from_slice(view);
        ok(&args);
        let ranks: &[usize] = if v == 0 { &[1, 2, 3, 4, 6] } else { &[3] };
        for &n in ranks {
            let out = dir.join(format!("pieces_{v}_p{n}.png"));
            let mut args = vec!["render", s(&pvtu), "-o", s(&out), "--stats"];
            args.extend_from_slice(view);
            let err = mpirun_ok(n, &args);
            same_bytes(&whole, &out);
            if n == 2 {
                // Rank 0 read pieces 0 and 2 only: 2 x 5041 of the torus's 20164 triangles
                // (VTK splits the cells evenly, in order).
                assert!(err.contains("stats: ranks: 2"), "{err}");
                assert!(
                    err.contains("stats: 10082 triangles in the mesh"),
                    "rank 0 did not read half the pieces: {err}"
                );
            }
        }
    }
}

/// Exactly equal depths on different ranks: two overlapping squares in one plane, in two
/// files drawn together (the later file's wins every pixel they share), and the same with the
/// files swapped.
#[test]
fn equal_depths_across_ranks_keep_the_tie_rule() {
    let square = |x0: f64, value: f64| {
        let mut s = String::from("# vtk DataFile Version 3.0\nsquare\nASCII\nDATASET POLYDATA\n");
        s += "POINTS 4 double\n";
        for (x, y) in [(x0, 0.0), (x0 + 2.0, 0.0), (x0 + 2.0, 2.0), (x0, 2.0)] {
            s += &format!("{x} {y} 0\n");
        }
        s += "POLYGONS 2 8\n3 0 1 2\n3 0 2 3\n";
        s += "POINT_DATA 4\nSCALARS s double 1\nLOOKUP_TABLE default\n";
        s += &format!("{value}\n{value}\n{value}\n{value}\n");
        s
    };
    let (a, b) = (tmp("tie_a.vtk"), tmp("tie_b.vtk"));
    std::fs::write(&a, square(0.0, 1.5)).unwrap();
    std::fs::write(&b, square(1.0, 5.5)).unwrap();
    for (first, second) in [(&a, &b), (&b, &a)] {
        let one = tmp("tie_one.pnm");
        let view = [
            "--size",
            "200x150",
            "--camera",
            "eye=1.5,1,8:focus=1.5,1,0",
            "--range",
            "1,6",
        ];
        let mut args = vec!["render", s(first), s(second), "-o", s(&one)];
        args.extend(view);
        ok(&args);
        for ranks in 2..=4 {
            let out = tmp(&format!("tie_p{ranks}.pnm"));
            let mut args = vec!["render", s(first), s(second), "-o", s(&out)];
            args.extend(view);
            mpirun_ok(ranks, &args);
            same_bytes(&one, &out);
        }
    }
}

#[test]
fn movie_frames_are_split_over_the_ranks() {
    let mesh = tmp("movie_torus.vtk");
    ok(&["generate", "torus", "--triangles", "5k", "-o", s(&mesh)]);
    let one = tmp("movie_one");
    let many = tmp("movie_p3");
    for d in [&one, &many] {
        let _ = std::fs::remove_dir_all(d);
        std::fs::create_dir_all(d).unwrap();
    }
    let common = ["--frames", "7", "--size", "120x90", "--threads", "1"];
    let mut args = vec!["movie", s(&mesh), "-o", s(&one)];
    args.extend(common);
    ok(&args);
    let mut args = vec!["movie", s(&mesh), "-o", s(&many)];
    args.extend(common);
    mpirun_ok(3, &args);
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&one).len(), 7);
    assert_eq!(names(&one), names(&many));
    for n in names(&one) {
        same_bytes(&one.join(&n), &many.join(&n));
    }
}

/// A piece that cannot be read: every rank stops, one message names the file, no image is
/// left, and nothing hangs (the timeout would fail the test).
#[test]
fn an_unreadable_piece_ends_every_rank_with_one_message() {
    let dir = tmp("broken");
    std::fs::create_dir_all(&dir).unwrap();
    let piece = |i: usize| {
        format!(
            "<VTKFile type=\"PolyData\" version=\"0.1\"><PolyData><Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\">\n\
             <Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{i} 0 0 {} 0 0 {i} 1 0</DataArray></Points>\n\
             <Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n\
             <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray></Polys>\n\
             </Piece></PolyData></VTKFile>\n",
            i + 1
        )
    };
    let mut summary = String::from(
        "<VTKFile type=\"PPolyData\" version=\"0.1\"><PPolyData GhostLevel=\"0\">\n\
         <PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n",
    );
    for i in 0..4 {
        summary += &format!("<Piece Source=\"p{i}.vtp\"/>\n");
        let text = if i == 2 {
            piece(i).replace("0 1 2", "0 1 7") // a point id beyond the piece's 3 points
        } else {
            piece(i)
        };
        std::fs::write(dir.join(format!("p{i}.vtp")), text).unwrap();
    }
    summary += "</PPolyData></VTKFile>\n";
    let input = dir.join("all.pvtp");
    std::fs::write(&input, summary).unwrap();
    for ranks in 1..=4 {
        let out = dir.join(format!("out_p{ranks}.png"));
        let o = mpirun(ranks, &["render", s(&input), "-o", s(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "P = {ranks}: {err}");
        assert_eq!(
            err.matches("meshshot: error:").count(),
            1,
            "P = {ranks}: {err}"
        );
        assert!(err.contains("p2.vtp"), "P = {ranks}: {err}");
        assert!(!out.exists(), "P = {ranks}: a partial output was left");
    }
}
