//! `meshshot render` with several inputs: two files drawn together equal one file holding both
//! meshes in that order (hand-written legacy VTK), byte for byte; and the picture options'
//! refusals.

mod common;
use common::{meshshot, tmp};

fn vtk(points: &[[f64; 3]], tris: &[[usize; 3]], scalars: &[f64]) -> String {
    let mut s = String::from("# vtk DataFile Version 3.0\nhand\nASCII\nDATASET POLYDATA\n");
    s += &format!("POINTS {} double\n", points.len());
    for p in points {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    s += &format!("POLYGONS {} {}\n", tris.len(), tris.len() * 4);
    for t in tris {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    s += &format!(
        "POINT_DATA {}\nSCALARS s double 1\nLOOKUP_TABLE default\n",
        points.len()
    );
    for v in scalars {
        s += &format!("{v}\n");
    }
    s
}

#[test]
fn two_inputs_draw_what_one_file_with_both_draws() {
    let a_pts = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.5],
        [0.0, 2.0, 1.0],
        [2.0, 2.0, 0.0],
    ];
    let b_pts = [[1.0, 1.0, 1.5], [3.0, 1.0, 0.0], [1.0, 3.0, -0.5]];
    let a_tris = [[0, 1, 2], [1, 3, 2]];
    let b_tris = [[0, 1, 2]];
    let (a_s, b_s) = ([0.0, 1.0, 2.0, 3.0], [4.0, 5.0, 7.5]);
    std::fs::write(tmp("a.vtk"), vtk(&a_pts, &a_tris, &a_s)).unwrap();
    std::fs::write(tmp("b.vtk"), vtk(&b_pts, &b_tris, &b_s)).unwrap();
    let both_pts: Vec<[f64; 3]> = a_pts.iter().chain(&b_pts).copied().collect();
    let both_tris: Vec<[usize; 3]> = a_tris
        .iter()
        .copied()
        .chain(b_tris.iter().map(|t| t.map(|k| k + 4)))
        .collect();
    let both_s: Vec<f64> = a_s.iter().chain(&b_s).copied().collect();
    std::fs::write(tmp("both.vtk"), vtk(&both_pts, &both_tris, &both_s)).unwrap();
    for extra in [
        &[][..],
        &[
            "--view",
            "iso",
            "--projection",
            "orthographic",
            "--ssaa",
            "2",
        ][..],
    ] {
        let run = |inputs: &[&str], out: &str| {
            let out = tmp(out);
            let mut args: Vec<&str> = vec!["render"];
            args.extend(inputs);
            args.extend([
                "-o",
                out.to_str().unwrap(),
                "--size",
                "120x90",
                "--color-map",
                "turbo",
            ]);
            args.extend(extra);
            let o = meshshot(&args);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            std::fs::read(out).unwrap()
        };
        let a = tmp("a.vtk");
        let b = tmp("b.vtk");
        let both = tmp("both.vtk");
        let two = run(&[a.to_str().unwrap(), b.to_str().unwrap()], "two.png");
        let one = run(&[both.to_str().unwrap()], "one.png");
        assert!(two == one, "{extra:?}");
        let swapped = run(&[b.to_str().unwrap(), a.to_str().unwrap()], "swapped.png");
        assert!(swapped.len() > 100);
    }
}

#[test]
fn picture_options_refuse_what_cannot_be_drawn() {
    let out = tmp("bad.png");
    let o = out.to_str().unwrap();
    for (args, says) in [
        (vec!["--ssaa", "9"], "--ssaa"),
        (vec!["--ssaa", "0"], "--ssaa"),
        (vec!["--scalar-bar-ticks", "2"], "--scalar-bar-ticks"),
        (vec!["--zoom", "0"], "--zoom"),
        (vec!["--projection", "fisheye"], "projection"),
        (vec!["--color-map", "rainbow"], "viridis_r"),
        (
            vec!["--log-scale", "--range", "-1,3", "--color-map", "magma"],
            "--log-scale",
        ),
        (vec!["--color", "blu"], "colour"),
        (vec!["--color", "red", "--scalar-bar"], "--scalar-bar"),
    ] {
        let mut all = vec!["render", "-o", o, "--size", "40x30", "--resolution", "16"];
        all.extend(&args);
        let r = meshshot(&all);
        let e = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
    }
    let ppm = tmp("t.ppm");
    let r = meshshot(&[
        "render",
        "-o",
        ppm.to_str().unwrap(),
        "--background",
        "transparent",
        "--size",
        "40x30",
        "--resolution",
        "16",
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains(".png"));
}
