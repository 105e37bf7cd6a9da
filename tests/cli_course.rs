//! CLI tests of `course`, `render` and `diff`: exit codes, outputs, one-line errors; 1C on a file
//! we make; course-mode colour-map errors.

mod common;

use common::{meshshot, ok, refdata, stderr, tmp};
use std::path::PathBuf;

/// Decodes a PNG (with the `png` crate, not meshshot's reader) or a binary PNM (by hand) into
/// `(width, height, RGB rows top-down)`.
fn decode(path: &std::path::Path) -> (usize, usize, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    if bytes.starts_with(b"P6") {
        // `P6 <w> <h> <max>` and one whitespace byte, then the pixels.
        let mut fields = Vec::new();
        let mut i = 2;
        while fields.len() < 3 {
            while bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            let start = i;
            while !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            fields.push(
                std::str::from_utf8(&bytes[start..i])
                    .unwrap()
                    .parse::<usize>()
                    .unwrap(),
            );
        }
        assert_eq!(fields[2], 255, "{}: maxval", path.display());
        let (w, h) = (fields[0], fields[1]);
        let data = bytes[i + 1..].to_vec();
        assert_eq!(data.len(), 3 * w * h, "{}: pixel bytes", path.display());
        return (w, h, data);
    }
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let (w, h) = (info.width as usize, info.height as usize);
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf[..3 * w * h].to_vec(),
        png::ColorType::Rgba => buf
            .chunks_exact(4)
            .take(w * h)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect(),
        png::ColorType::Grayscale => buf.iter().take(w * h).flat_map(|&g| [g, g, g]).collect(),
        other => panic!("{}: colour type {other:?}", path.display()),
    };
    (w, h, rgb)
}

/// Requires `ours` to hold exactly the pixels of the course's `reference`.
fn assert_same_pixels(ours: &std::path::Path, reference: &std::path::Path) {
    let (a, b) = (decode(ours), decode(reference));
    assert_eq!((a.0, a.1), (b.0, b.1), "{}: size", ours.display());
    let differing =
        a.2.chunks_exact(3)
            .zip(b.2.chunks_exact(3))
            .filter(|(p, q)| p != q)
            .count();
    assert_eq!(
        differing,
        0,
        "{} differs from {} in {differing} pixels",
        ours.display(),
        reference.display()
    );
}

#[test]
fn course_1a_and_1b_write_the_course_images() {
    let a = tmp("1a.png");
    ok(&["course", "1a", "-o", a.to_str().unwrap()]);
    let b = tmp("1b.pnm");
    ok(&["course", "1b", "-o", b.to_str().unwrap()]);
    assert!(std::fs::read(&b)
        .unwrap()
        .starts_with(b"P6\n1000 1000\n255\n"));
    // diff: identical -> 0, different -> 1, broken -> 2.
    let o = meshshot(&["diff", a.to_str().unwrap(), a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("0 of 1382400 pixels differ"));
    let o = meshshot(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    // Images of different sizes differ (status 1), and both sizes are named.
    assert_eq!(o.status.code(), Some(1), "different sizes are a difference");
    let said = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(
        said.contains("1024x1350") && said.contains("1000x1000"),
        "{said}"
    );
    // Each against its reference (refdata/README.md), decoded independently of meshshot.
    if let Some(reference) = refdata("2016/1a/allColors.png") {
        assert_same_pixels(&a, &reference);
    }
    if let Some(reference) = refdata("2016/1b/100triangles.png") {
        assert_same_pixels(&b, &reference);
        let o = meshshot(&["diff", b.to_str().unwrap(), reference.to_str().unwrap()]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

#[test]
fn course_1d_and_its_phase_1_write_the_course_images() {
    let Some(input) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let input = input.to_str().unwrap();
    for (phase, reference, out) in [
        ("3", "2016/1d/allTriangles.png", "1d.png"),
        ("3", "2023/1d/proj1D_soln.pnm", "1d.pnm"),
        ("1", "2023/1d/proj1D_phase1.pnm", "1d_phase1.pnm"),
    ] {
        let Some(reference) = refdata(reference) else {
            return;
        };
        let out = tmp(out);
        ok(&[
            "course",
            "1d",
            "--phase",
            phase,
            "--input",
            input,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_same_pixels(&out, &reference);
    }
    // The plain path too.
    let out = tmp("1d_plain.png");
    ok(&[
        "course",
        "1d",
        "--plain",
        "--input",
        input,
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_same_pixels(&out, &refdata("2016/1d/allTriangles.png").unwrap());
}

#[test]
fn course_1e_2021_writes_the_course_image() {
    // SPEC §6: the 2023 answer was made from ws_tris.txt: 0 pixels differ.
    let Some(input) = refdata("2023/ws_tris.txt") else {
        return;
    };
    let Some(reference) = refdata("2023/1e/proj1E_soln_frame0000.pnm") else {
        return;
    };
    let out = tmp("1e_2021.pnm");
    ok(&[
        "course",
        "1e",
        "--edition",
        "2021",
        "--input",
        input.to_str().unwrap(),
        "--frame",
        "0",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_same_pixels(&out, &reference);
}

#[test]
fn diff_reports_differences_and_writes_a_diff_image() {
    let a = tmp("d_a.pnm");
    let b = tmp("d_b.pnm");
    let mut img = b"P6\n2 2\n255\n".to_vec();
    img.extend_from_slice(&[0; 12]);
    std::fs::write(&a, &img).unwrap();
    img[11 + 4] = 9; // pixel (1, 0), green
    std::fs::write(&b, &img).unwrap();
    let d = tmp("d.png");
    let o = meshshot(&[
        "diff",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--diff-image",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("1 of 4 pixels differ")
            && out.contains("largest channel difference 9 at (1, 0)"),
        "{out}"
    );
    assert!(d.is_file());
    let o = meshshot(&["diff", a.to_str().unwrap(), "/nonexistent.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent.png"));
    assert_eq!(
        stderr(&o).trim().lines().count(),
        1,
        "one line: {}",
        stderr(&o)
    );
}

#[test]
fn course_errors_are_one_line_with_exit_code_2() {
    let o = meshshot(&["course", "1d", "-o", tmp("x.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--input"));
    let o = meshshot(&[
        "course",
        "1d",
        "--input",
        "/nonexistent.vtk",
        "-o",
        tmp("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent.vtk"));
    assert_eq!(stderr(&o).trim().lines().count(), 1, "{}", stderr(&o));
    let o = meshshot(&["course", "1b", "-o", tmp("x.gif").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "unknown output extension");
    let o = meshshot(&["course", "9z"]);
    assert_eq!(o.status.code(), Some(2), "clap rejects an unknown project");
    assert!(!tmp("x.png").exists(), "no output on error");
}

/// A tiny 1C input: two pixel-space triangles with an RGBA `color_nodal` point array.
fn write_1c_input() -> PathBuf {
    let p = tmp("proj1c.vtk");
    std::fs::write(
        &p,
        "# vtk DataFile Version 3.0\n1c test\nASCII\nDATASET POLYDATA\nPOINTS 6 float\n\
         100 100 0  900 100 0  100 900 0\n1000 1000 0  1700 1000 0  1000 1300 0\n\
         POLYGONS 2 8\n3 0 1 2\n3 3 4 5\nPOINT_DATA 6\n\
         SCALARS color_nodal unsigned_char 4\nLOOKUP_TABLE default\n\
         255 0 0 255  0 255 0 255  0 0 255 255\n0 0 255 255  255 0 0 255  0 255 0 255\n",
    )
    .unwrap();
    p
}

#[test]
fn course_1c_draws_flat_triangles_from_vertex_zero_colours() {
    let input = write_1c_input();
    let out = tmp("1c.pnm");
    let o = meshshot(&[
        "course",
        "1c",
        "--input",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let img = meshshot_core::io::image::read_image(&out).unwrap();
    assert_eq!((img.width, img.height), (1786, 1344));
    // File rows are top-down: picture row r is file row 1343 - r.
    let at = |c: usize, r: usize| img.get(c, 1343 - r);
    assert_eq!(
        at(200, 200),
        [255, 0, 0],
        "triangle 0 takes vertex 0's red everywhere"
    );
    assert_eq!(at(800, 150), [255, 0, 0]);
    assert_eq!(
        at(1100, 1050),
        [0, 0, 255],
        "triangle 1 takes its vertex 0's blue"
    );
    assert_eq!(at(1500, 1300), [0, 0, 0]);
    // Hand count of triangle 0: rows 100..=900, row r covers columns 100..=1000-r.
    let red = img
        .rgb
        .chunks_exact(3)
        .filter(|p| p == &[255, 0, 0])
        .count();
    let expected: usize = (100..=900).map(|r| 1000 - r - 100 + 1).sum();
    assert_eq!(red, expected);
}

#[test]
fn course_mode_rejects_scalars_outside_the_colour_map_naming_the_point() {
    let p = tmp("bad_scalar.vtk");
    std::fs::write(
        &p,
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 10 0 0 0 10 0\n\
         POLYGONS 1 4\n3 0 1 2\nPOINT_DATA 3\nSCALARS hardyglobal float\nLOOKUP_TABLE default\n1.5 6.5 2\n",
    )
    .unwrap();
    let o = meshshot(&[
        "course",
        "1d",
        "--input",
        p.to_str().unwrap(),
        "-o",
        tmp("bs.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("point 1") && e.contains("6.5"), "{e}");
    // The scene-stage error names the file it came from.
    assert!(e.contains(p.to_str().unwrap()), "{e}");
    // General rendering clamps with a warning instead.
    let o = meshshot(&[
        "render",
        p.to_str().unwrap(),
        "--color-map",
        "course",
        "--range",
        "1,6",
        "-o",
        tmp("bs2.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("clamped"), "{}", stderr(&o));
}

#[test]
fn course_1d_trace_to_stdout_and_components() {
    let Some(input) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let o = meshshot(&[
        "course",
        "1d",
        "--input",
        input.to_str().unwrap(),
        "-o",
        tmp("t.png").to_str().unwrap(),
        "--trace",
        "-",
        "--trace-triangles",
        "0..1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with("Triangle 0: (551.020447, 877.551086, -0.953298)"),
        "{out}"
    );
    assert!(out.contains("Assigning pixel (551, 865) with color "));
    let o = meshshot(&[
        "course",
        "1d",
        "--input",
        input.to_str().unwrap(),
        "--components",
        tmp("c").to_str().unwrap(),
        "-o",
        tmp("t.png").to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "1D is unshaded: components are an error"
    );
}

#[test]
fn course_1f_2021_and_its_components_write_the_course_images() {
    let Some(input) = refdata("2021/proj1f_geometry.vtk") else {
        return;
    };
    let dir = tmp("comps");
    let o = meshshot(&[
        "course",
        "1f",
        "--edition",
        "2021",
        "--input",
        input.to_str().unwrap(),
        "-o",
        tmp("f.png").to_str().unwrap(),
        "--components",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["ambient.png", "diffuse.png", "specular.png", "shade.pfm"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    // The image and each component against the course's (SPEC §7: 0 pixels differ).
    for (ours, reference) in [
        (tmp("f.png"), "2021/1f/proj1F_answer.png"),
        (dir.join("ambient.png"), "2021/1f/ambient.png"),
        (dir.join("diffuse.png"), "2021/1f/diffuse.png"),
        (dir.join("specular.png"), "2021/1f/specular.png"),
    ] {
        let Some(reference) = refdata(reference) else {
            return;
        };
        assert_same_pixels(&ours, &reference);
    }
    let pfm = std::fs::read(dir.join("shade.pfm")).unwrap();
    let (w, h, values) = meshshot_core::io::pfm::read_pfm(&pfm).unwrap();
    assert_eq!((w, h), (1000, 1000));
    // Covered pixels hold Ka + Kd*diffuse + spec >= Ka = 0.3.
    assert!(values
        .iter()
        .filter(|v| v.is_finite())
        .all(|&v| v >= 0.3 - 1e-6));
}

#[test]
fn render_demo_and_bad_options() {
    let out = tmp("demo.png");
    let o = meshshot(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "160x120",
        "--resolution",
        "24",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let img = meshshot_core::io::image::read_image(&out).unwrap();
    assert_eq!((img.width, img.height), (160, 120));
    assert!(
        img.rgb.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count() > 1000,
        "the demo draws something"
    );
    for bad in [
        vec!["--size", "0x10"],
        vec!["--camera", "orbit:5"],
        vec!["--camera", "eye=1,2:focus=0,0,0"],
        vec!["--range", "3,1"],
        vec!["--background", "#12"],
    ] {
        let mut args = vec!["render", "-o", out.to_str().unwrap()];
        args.extend(bad.iter());
        let o = meshshot(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?} should be rejected");
    }
    for cmd in [
        "course", "render", "diff", "info", "generate", "movie", "bench",
    ] {
        let o = meshshot(&[cmd, "--help"]);
        assert_eq!(o.status.code(), Some(0), "{cmd} --help");
    }
}
