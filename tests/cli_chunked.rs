//! `render` and `course` draw a mesh bigger than `--chunk-triangles` in chunks: the same
//! picture bytes as one scene on the plain path, for perspective and orthographic views (whose
//! map is applied to each chunk, not to a copy of the mesh), with `--stats` saying so; and
//! `--chunk-triangles 0` or an edge overlay keeps one scene.

mod common;
use common::*;

/// A torus and a sphere of about 20k triangles, written once per test binary.
fn mesh(kind: &str) -> std::path::PathBuf {
    let path = tmp(&format!("{kind}.vtk"));
    ok(&["generate", kind, "--triangles", "20k", "-o", s(&path)]);
    path
}

fn same_files(a: &std::path::Path, b: &std::path::Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

#[test]
fn render_in_chunks_is_the_plain_picture() {
    for kind in ["torus", "sphere"] {
        let input = mesh(kind);
        for projection in ["perspective", "orthographic"] {
            for extra in [&[][..], &["--shading", "flat"][..], &["--ssaa", "2"][..]] {
                let name =
                    |what: &str| tmp(&format!("{kind}-{projection}-{}-{what}.png", extra.len()));
                let (chunked, plain) = (name("chunked"), name("plain"));
                let mut args = vec![
                    "render",
                    s(&input),
                    "--size",
                    "160x120",
                    "--projection",
                    projection,
                    "--chunk-triangles",
                    "1500",
                    "--stats",
                ];
                args.extend_from_slice(extra);
                let out = ok(&[&args[..], &["-o", s(&chunked)]].concat());
                let err = stderr(&out);
                assert!(err.contains("chunks)"), "{kind} {projection}: {err}");
                let out = ok(&[&args[..], &["-o", s(&plain), "--plain"]].concat());
                assert!(!stderr(&out).contains("chunks)"));
                same_files(&chunked, &plain);
            }
        }
    }
}

#[test]
fn normals_computed_for_chunks_are_the_whole_meshs() {
    // An STL has no point normals: one scene computes them from the whole mesh (in pixel
    // space for an orthographic view), and so must the chunks.
    let stl = tmp("sphere.stl");
    ok(&["convert", s(&mesh("sphere")), s(&stl)]);
    for projection in ["perspective", "orthographic"] {
        let (chunked, plain) = (
            tmp(&format!("stl-{projection}-c.png")),
            tmp(&format!("stl-{projection}-p.png")),
        );
        let args = [
            "render",
            s(&stl),
            "--size",
            "150x100",
            "--projection",
            projection,
            "--stats",
        ];
        let out = ok(&[&args[..], &["--chunk-triangles", "2000", "-o", s(&chunked)]].concat());
        assert!(stderr(&out).contains(" chunks)"), "{}", stderr(&out));
        ok(&[&args[..], &["--plain", "-o", s(&plain)]].concat());
        same_files(&chunked, &plain);
    }
}

#[test]
fn course_in_chunks_is_the_plain_picture() {
    let input = mesh("torus");
    let (chunked, plain) = (tmp("course-chunked.png"), tmp("course-plain.png"));
    let args = [
        "course",
        "1e",
        "--edition",
        "2016",
        "--input",
        s(&input),
        "--stats",
    ];
    let out = ok(&[&args[..], &["--chunk-triangles", "999", "-o", s(&chunked)]].concat());
    assert!(stderr(&out).contains(" chunks)"), "{}", stderr(&out));
    ok(&[&args[..], &["--plain", "-o", s(&plain)]].concat());
    same_files(&chunked, &plain);
}

#[test]
fn one_scene_when_asked_or_when_a_chunk_cannot_draw_it() {
    let input = mesh("sphere");
    let base = ["render", s(&input), "--size", "96x96", "--stats"];
    let one = tmp("one.png");
    let out = ok(&[&base[..], &["--chunk-triangles", "0", "-o", s(&one)]].concat());
    assert!(!stderr(&out).contains("chunks)"));
    // A mesh under the limit is one scene too.
    let out = ok(&[&base[..], &["-o", s(&tmp("default.png"))]].concat());
    assert!(!stderr(&out).contains("chunks)"));
    let edges = ["--chunk-triangles", "1000", "--edges=black", "-o"];
    let out = ok(&[&base[..], &edges[..], &[s(&tmp("edges.png"))]].concat());
    assert!(!stderr(&out).contains("chunks)"), "{}", stderr(&out));
}

#[test]
fn movie_frames_in_chunks_are_the_one_scene_frames() {
    let input = mesh("torus");
    for extra in [
        &[][..],
        &["--ssaa", "2", "--projection", "orthographic"][..],
    ] {
        let dirs = [tmp_dir("movie-chunked"), tmp_dir("movie-one")];
        for (dir, chunk) in dirs.iter().zip(["1500", "0"]) {
            let mut args = vec![
                "movie",
                s(&input),
                "-q",
                "--frames",
                "5",
                "--size",
                "120x90",
                "--chunk-triangles",
                chunk,
                "-o",
                s(dir),
            ];
            args.extend_from_slice(extra);
            ok(&args);
        }
        let names = |d: &std::path::Path| {
            let mut v: Vec<_> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            v.sort();
            v
        };
        let frames = names(&dirs[0]);
        assert_eq!(frames.len(), 5);
        assert_eq!(frames, names(&dirs[1]));
        for f in &frames {
            same_files(&dirs[0].join(f), &dirs[1].join(f));
        }
    }
}
