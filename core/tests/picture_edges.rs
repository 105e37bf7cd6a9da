//! Edges over the surface and pictures of several inputs, by their stated rules: the edges
//! against VTK's own `vtkExtractEdges` (through `MESHSHOT_PYTHON`); the depth offset against
//! the edges drawn alone (an edge on its own surface shows at every angle) and against the
//! front surface drawn alone (an edge behind a surface stays hidden); the joined scene against
//! the combined mesh, byte for byte; the opacity vector by hand; a golden image (looked at
//! once), the same on the plain path and at every thread count.

use meshshot_core::framing::{
    combine, dress_scene, prepare, scene_of_inputs, CameraSpec, EdgeStyle, InputStyle, ViewSpec,
};
use meshshot_core::geometry::edges::cell_edges;
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use meshshot_core::raster::DeviceScene;
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, ShadingMode};
use meshshot_core::Framebuffer;
use std::collections::BTreeSet;
use std::path::PathBuf;

const EDGE: [u8; 3] = [255, 0, 255];

fn edges(color: [u8; 3], width: u32) -> Option<EdgeStyle> {
    Some(EdgeStyle { color, width })
}

/// An `n` x `n` grid of unit quads in the plane z = `z`, each quad one cell of two triangles
/// (the fan (p0, p1, p2), (p0, p2, p3)), spanning [-n/2, n/2]² around the origin.
fn grid(n: u32, z: f64, size: f64) -> Mesh {
    let mut m = Mesh::default();
    let step = size / n as f64;
    for j in 0..=n {
        for i in 0..=n {
            m.positions.push([
                -size / 2.0 + i as f64 * step,
                -size / 2.0 + j as f64 * step,
                z,
            ]);
        }
    }
    let at = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            let (p0, p1, p2, p3) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            m.triangles.push([p0, p1, p2]);
            m.triangles.push([p0, p2, p3]);
            let cell = j * n + i;
            m.triangle_cells.extend([cell, cell]);
        }
    }
    m
}

fn scalar(mesh: &mut Mesh, f: impl Fn([f64; 3]) -> f64) {
    let values = mesh.positions.iter().map(f).collect();
    mesh.point_arrays.push(DataArray {
        name: "s".into(),
        kind: ArrayKind::Scalars,
        data_type: ScalarType::F64,
        components: 1,
        values,
    });
}

fn spec(w: usize, h: usize) -> ViewSpec {
    ViewSpec {
        width: w,
        height: h,
        ..ViewSpec::default()
    }
}

fn scene_of(mesh: &Mesh, spec: &ViewSpec) -> (meshshot_core::scene::Scene, RenderOptions) {
    let p = prepare(mesh, spec).unwrap();
    let mut scene = build_scene(&p.mesh, &p.scene).unwrap();
    dress_scene(&mut scene, &p.mesh, spec);
    (scene, p.render)
}

fn pixels(fb: &Framebuffer) -> impl Iterator<Item = (usize, usize)> + '_ {
    (0..fb.height).flat_map(move |r| (0..fb.width).map(move |c| (c, r)))
}

#[test]
fn an_edge_on_its_own_surface_shows_at_every_angle() {
    // A grid seen from ever more grazing angles (0 to 89.5 degrees from its normal) with edges
    // 1 and 3 pixels wide: every pixel the edges cover when drawn alone (no surface) shows the
    // edge colour with the surface drawn under them.
    let mesh = grid(6, 0.0, 6.0);
    for deg in [0.0f64, 30.0, 60.0, 80.0, 85.0, 89.0, 89.5] {
        for width in [1, 3] {
            let a = deg.to_radians();
            let camera = CameraSpec::Explicit {
                eye: [0.0, -20.0 * a.sin(), 20.0 * a.cos()],
                focus: [0.0; 3],
                up: [0.0, a.cos(), a.sin()],
                angle: 30.0,
            };
            let s = ViewSpec {
                camera,
                edges: edges(EDGE, width),
                color: Some([200, 200, 200]),
                ..spec(160, 120)
            };
            let (scene, r) = scene_of(&mesh, &s);
            let full = render(&scene, &r, RenderPath::Plain);
            let mut alone: DeviceScene = scene.device.clone();
            alone.triangles.clear();
            alone.face_shade = alone.face_shade.map(|_| Vec::new());
            let only = render(&alone, &r, RenderPath::Plain);
            let mut covered = 0;
            for (c, row) in pixels(&only) {
                if only.get(c, row) == EDGE {
                    covered += 1;
                    assert_eq!(
                        full.get(c, row),
                        EDGE,
                        "{deg} degrees, width {width}: edge pixel ({c}, {row}) hidden by its surface"
                    );
                }
            }
            assert!(covered > 50, "{deg} degrees: the edges draw ({covered})");
        }
    }
}

#[test]
fn an_edge_behind_a_surface_stays_hidden() {
    // A front square (one quad) 0.3 in front of a finely gridded back square (5% of its size),
    // each with 2-pixel edges of its own colour. The back edges' lift d is 2 pixels' worth of
    // the back plane's depth slope plus 1e-9: 1e-9 head-on (slope 0), about 0.13 (45 degrees)
    // and 0.37 (70 degrees) in world units along the view (a pixel is about 0.067 wide there),
    // less than the 0.3, 0.42 and 0.88 the front square is in front along the view. So wherever
    // the front square's picture (surface and edges, drawn alone in the same scene) has a pixel,
    // the two together show that same pixel: no back edge comes through; outside it the back
    // edges do show.
    let front = grid(1, 0.3, 4.0);
    let back = grid(12, 0.0, 6.0);
    for deg in [0.0f64, 45.0, 70.0] {
        let a = deg.to_radians();
        let s = ViewSpec {
            camera: CameraSpec::Explicit {
                eye: [20.0 * a.sin(), 0.0, 20.0 * a.cos()],
                focus: [0.0; 3],
                up: [0.0, 1.0, 0.0],
                angle: 30.0,
            },
            color: Some([200, 200, 200]),
            edges: edges(EDGE, 2),
            ..spec(200, 160)
        };
        let back_style = InputStyle {
            edges: Some(Some([0, 255, 0])),
            ..InputStyle::default()
        };
        let inputs = [(&front, s.clone()), (&back, back_style.apply(&s))];
        let (scene, r) = scene_of_inputs(&inputs, &s).unwrap();
        let both = render(&scene, &r, RenderPath::Plain);
        // The front input's own primitives: its triangles come first, its edges first of the
        // segments.
        let mut alone = scene.device.clone();
        alone.triangles.truncate(front.triangles.len());
        alone.segments.truncate(cell_edges(&front).len());
        let only = render(&alone, &r, RenderPath::Plain);
        let mut back_edges = 0;
        for (c, row) in pixels(&only) {
            if only.get(c, row) != [0, 0, 0] {
                assert_eq!(
                    both.get(c, row),
                    only.get(c, row),
                    "{deg} degrees: ({c}, {row}) shows what is behind the front square"
                );
            } else if both.get(c, row) == [0, 255, 0] {
                back_edges += 1;
            }
        }
        assert!(
            back_edges > 100,
            "{deg} degrees: back edges outside ({back_edges})"
        );
    }
}

#[test]
fn two_inputs_joined_equal_the_combined_mesh() {
    // Two meshes with one scalar, in front of and through each other, edges on: the scene of
    // the two inputs (each built alone, then joined) draws the combined mesh's image exactly,
    // on the plain path and at every thread count, perspective and orthographic.
    let mut a = grid(5, 0.0, 4.0);
    scalar(&mut a, |p| p[0] + 2.0 * p[1]);
    let mut b = grid(4, 0.5, 3.0);
    for p in b.positions.make_f64_mut() {
        *p = [p[0] + 1.0, p[2] + 0.3 * p[0], p[1]];
    }
    scalar(&mut b, |p| 5.0 - p[2]);
    let combined = combine(&[a.clone(), b.clone()]).unwrap();
    for projection in [
        meshshot_core::framing::ProjectionKind::Perspective,
        meshshot_core::framing::ProjectionKind::Orthographic,
    ] {
        let s = ViewSpec {
            projection,
            edges: edges([0, 0, 0], 2),
            camera: CameraSpec::Orbit {
                frame: 120,
                frames: 1000,
            },
            ..spec(150, 110)
        };
        let (one, r1) = scene_of(&combined, &s);
        let want = render(&one, &r1, RenderPath::Plain);
        let (two, r2) = scene_of_inputs(&[(&a, s.clone()), (&b, s.clone())], &s).unwrap();
        assert_eq!(r1, r2);
        assert!(
            two.opacity.is_none(),
            "every input opaque: no opacity vector"
        );
        for path in [
            RenderPath::Plain,
            RenderPath::Fast { threads: 1 },
            RenderPath::Fast { threads: 2 },
            RenderPath::Fast { threads: 3 },
        ] {
            let got = render(&two, &r2, path);
            assert!(got.rgb == want.rgb, "{projection:?} {path:?}");
        }
        assert!(want.non_black() > 2000);
    }
}

#[test]
fn cell_colours_of_one_input_keep_their_pixels_when_joined_with_point_colours() {
    // Input A coloured by a cell colour array, B by a solid colour: the joined scene gives A's
    // primitives points of their own (only some parts have cell colours). The same picture as
    // when B's solid colour is a cell colour array too (every part has cell colours: joined as
    // they are).
    let cells = |m: &Mesh, f: &dyn Fn(u32) -> [f64; 3]| DataArray {
        name: "rgb".into(),
        kind: ArrayKind::ColorScalars,
        data_type: ScalarType::F64,
        components: 3,
        values: (0..m.triangle_cells.iter().max().unwrap() + 1)
            .flat_map(f)
            .collect(),
    };
    let mut a = grid(4, 0.0, 4.0);
    a.cell_arrays.push(cells(&a, &|c| {
        [c as f64 / 16.0, 0.5, 1.0 - c as f64 / 16.0]
    }));
    let b = grid(3, 0.4, 3.0);
    let mut b_cells = b.clone();
    b_cells
        .cell_arrays
        .push(cells(&b, &|_| [255.0 / 255.0, 165.0 / 255.0, 0.0]));
    let s = ViewSpec {
        edges: edges([0, 0, 0], 1),
        color_by: Some("rgb".into()),
        ..spec(120, 100)
    };
    let solid = ViewSpec {
        color: Some([255, 165, 0]),
        color_by: None,
        ..s.clone()
    };
    let (mixed, r) = scene_of_inputs(&[(&a, s.clone()), (&b, solid)], &s).unwrap();
    assert!(
        mixed.cell_colors.is_none(),
        "mixed parts: colours on the points"
    );
    let (all, r2) = scene_of_inputs(&[(&a, s.clone()), (&b_cells, s.clone())], &s).unwrap();
    assert!(all.cell_colors.is_some());
    let want = render(&all, &r2, RenderPath::Plain);
    for path in [RenderPath::Plain, RenderPath::Fast { threads: 2 }] {
        assert!(render(&mixed, &r, path).rgb == want.rgb, "{path:?}");
    }
}

#[test]
fn the_opacity_vector_follows_the_id_order() {
    // A: 2 triangles, 4 edges, at 0.25; B: 8 triangles, 12 edges, opaque. Ids: A's triangles,
    // B's, A's segments, B's.
    let a = grid(1, 0.0, 1.0);
    let b = grid(2, 1.0, 2.0);
    let s = ViewSpec {
        edges: edges([0, 0, 0], 1),
        ..spec(64, 64)
    };
    let quarter = InputStyle {
        opacity: Some(0.25),
        ..InputStyle::default()
    };
    let (scene, _) = scene_of_inputs(&[(&a, quarter.apply(&s)), (&b, s.clone())], &s).unwrap();
    let want: Vec<f64> = [(2, 0.25), (8, 1.0), (4, 0.25), (12, 1.0)]
        .iter()
        .flat_map(|&(n, v)| std::iter::repeat_n(v, n))
        .collect();
    assert_eq!(scene.opacity.as_deref(), Some(&want[..]));
    // One mesh at a global opacity: every primitive, its edges included.
    let (one, _) = scene_of(
        &a,
        &ViewSpec {
            opacity: 0.5,
            ..s.clone()
        },
    );
    assert_eq!(one.opacity, Some(vec![0.5; 6]));
    let (opaque, _) = scene_of(&a, &s);
    assert_eq!(opaque.opacity, None);
}

#[test]
fn concat_refuses_parts_that_do_not_fit() {
    let a = grid(1, 0.0, 1.0);
    let (sa, _) = scene_of(&a, &spec(32, 32));
    let (sb, _) = scene_of(&a, &spec(32, 16));
    let (sc, _) = scene_of(
        &a,
        &ViewSpec {
            shading: ShadingMode::Flat,
            ..spec(32, 32)
        },
    );
    use meshshot_core::raster::ConcatError;
    assert_eq!(DeviceScene::concat(&[]).unwrap_err(), ConcatError::Empty);
    assert!(matches!(
        DeviceScene::concat(&[sa.device.clone(), sb.device.clone()]),
        Err(ConcatError::Size { part: 1, .. })
    ));
    assert_eq!(
        DeviceScene::concat(&[sa.device.clone(), sc.device.clone()]).unwrap_err(),
        ConcatError::Shading(1)
    );
    let mut bad = sa.device.clone();
    bad.opacity = Some(vec![0.5]);
    assert_eq!(
        DeviceScene::concat(&[sa.device.clone(), bad]).unwrap_err(),
        ConcatError::Opacity(1)
    );
}

#[test]
fn edges_match_their_golden_image_on_every_path() {
    // A torus-like tube of quads (each quad one cell) and a pentagon fan, Phong-shaded, with
    // two-pixel edges: reviewed by eye once (the quads' outlines only, no diagonals; the back
    // of the tube hidden), then exact.
    let mut mesh = Mesh::default();
    let (nu, nv) = (24u32, 10u32);
    for j in 0..nv {
        for i in 0..nu {
            let (u, v) = (
                i as f64 / nu as f64 * std::f64::consts::TAU,
                j as f64 / nv as f64 * std::f64::consts::TAU,
            );
            let r = 3.0 + v.cos();
            mesh.positions.push([r * u.cos(), v.sin(), r * u.sin()]);
        }
    }
    let at = |i: u32, j: u32| (j % nv) * nu + (i % nu);
    for j in 0..nv {
        for i in 0..nu {
            let cell = j * nu + i;
            let (p0, p1, p2, p3) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            mesh.triangles.extend([[p0, p1, p2], [p0, p2, p3]]);
            mesh.triangle_cells.extend([cell, cell]);
        }
    }
    scalar(&mut mesh, |p| p[1] + 2.0);
    let s = ViewSpec {
        edges: edges([0, 0, 0], 2),
        camera: CameraSpec::Orbit {
            frame: 80,
            frames: 1000,
        },
        ..spec(240, 180)
    };
    let (scene, r) = scene_of(&mesh, &s);
    let fb = render(&scene, &r, RenderPath::Plain);
    for path in [
        RenderPath::Fast { threads: 1 },
        RenderPath::Fast { threads: 2 },
        RenderPath::Fast { threads: 3 },
    ] {
        assert!(
            render(&scene, &r, path).rgb == fb.rgb,
            "{path:?} differs from the plain path"
        );
    }
    let golden =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/picture_edges.png");
    let img = meshshot_core::io::image::RgbImage::from_framebuffer(&fb);
    if std::env::var_os("MESHSHOT_BLESS").is_some() {
        meshshot_core::io::image::write_image(&img, &golden, Default::default()).unwrap();
    }
    let want = meshshot_core::io::image::read_image(&golden).unwrap();
    assert!(
        want.rgb == img.rgb && (want.width, want.height) == (img.width, img.height),
        "the edges picture differs from {}",
        golden.display()
    );
}

/// VTK's reference: the files and `vtkExtractEdges`' edges of each, as coordinate pairs.
const VTK_EDGES: &str = r#"
import sys, vtk
out = sys.argv[1]

def write(ds, name, writer):
    w = writer()
    w.SetFileName(f"{out}/{name}.vtk")
    w.SetInputData(ds)
    w.SetFileTypeToASCII()
    w.Write()
    e = vtk.vtkExtractEdges()
    e.SetInputData(ds)
    e.UseAllPointsOn()
    e.Update()
    lines = e.GetOutput()
    with open(f"{out}/{name}.edges", "w") as f:
        ids = vtk.vtkIdList()
        lines.GetLines().InitTraversal()
        while lines.GetLines().GetNextCell(ids):
            a, b = (lines.GetPoint(ids.GetId(k)) for k in (0, 1))
            f.write(" ".join(repr(float(v)) for v in a + b) + "\n")

def points(coords):
    p = vtk.vtkPoints()
    p.SetDataTypeToDouble()
    for c in coords:
        p.InsertNextPoint(*c)
    return p

# Polygons: a 3x2 grid of quads, a convex pentagon, a concave (L-shaped) hexagon, triangles.
coords, polys = [], []
def add(ps):
    base = len(coords)
    coords.extend(ps)
    return [base + k for k in range(len(ps))]
g = add([(x, y, 0.0) for y in range(3) for x in range(4)])
for y in range(2):
    for x in range(3):
        polys.append([g[y*4+x], g[y*4+x+1], g[(y+1)*4+x+1], g[(y+1)*4+x]])
polys.append(add([(10, 0, 0), (12, 0, 0), (13, 1.5, 0), (11, 3, 0), (9, 1.5, 0)]))
polys.append(add([(20, 0, 0), (23, 0, 0), (23, 1, 0), (21, 1, 0), (21, 3, 0), (20, 3, 0)]))
t = add([(30, 0, 0), (31, 0, 0), (30, 1, 1), (31, 1, 1)])
polys += [[t[0], t[1], t[2]], [t[1], t[3], t[2]]]
pd = vtk.vtkPolyData()
pd.SetPoints(points(coords))
cells = vtk.vtkCellArray()
for c in polys:
    cells.InsertNextCell(len(c), c)
pd.SetPolys(cells)
write(pd, "polygons", vtk.vtkPolyDataWriter)

# 3-D cells, apart: a hexahedron, a tetrahedron, a wedge, a pyramid.
coords = []
ug = vtk.vtkUnstructuredGrid()
cubes = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
hexa = add([(x, y, z * 1.5) for x, y, z in cubes])
tet = add([(5, 0, 0), (6, 0, 0), (5, 1, 0), (5, 0, 1)])
wedge = add([(10, 0, 0), (11, 0, 0), (10, 1, 0), (10, 0, 2), (11, 0, 2), (10, 1, 2)])
pyr = add([(15, 0, 0), (16, 0, 0), (16, 1, 0), (15, 1, 0), (15.5, 0.5, 1)])
ug.SetPoints(points(coords))
for kind, ids in [(vtk.VTK_HEXAHEDRON, hexa), (vtk.VTK_TETRA, tet), (vtk.VTK_WEDGE, wedge), (vtk.VTK_PYRAMID, pyr)]:
    ug.InsertNextCell(kind, len(ids), ids)
write(ug, "volumes", vtk.vtkUnstructuredGridWriter)
"#;

type Pair = ([u64; 3], [u64; 3]);

fn unordered(a: [f64; 3], b: [f64; 3]) -> Pair {
    let (a, b) = (a.map(f64::to_bits), b.map(f64::to_bits));
    (a.min(b), a.max(b))
}

#[test]
fn edges_are_vtk_extract_edges_of_the_cells() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (needed for vtkExtractEdges' reference)");
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("picture_edges");
    std::fs::create_dir_all(&dir).unwrap();
    let run = std::process::Command::new(&python)
        .args(["-c", VTK_EDGES])
        .arg(&dir)
        .output()
        .expect("MESHSHOT_PYTHON could not be started");
    assert!(
        run.status.success(),
        "the VTK script failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for name in ["polygons", "volumes"] {
        let mesh = meshshot_core::io::read_mesh(&dir.join(format!("{name}.vtk"))).unwrap();
        let mine = cell_edges(&mesh);
        let got: BTreeSet<Pair> = mine
            .iter()
            .map(|&[a, b]| {
                unordered(
                    mesh.positions.get(a as usize),
                    mesh.positions.get(b as usize),
                )
            })
            .collect();
        assert_eq!(got.len(), mine.len(), "{name}: an edge given twice");
        let want: BTreeSet<Pair> = std::fs::read_to_string(dir.join(format!("{name}.edges")))
            .unwrap()
            .lines()
            .map(|l| {
                let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
                unordered([v[0], v[1], v[2]], [v[3], v[4], v[5]])
            })
            .collect();
        assert_eq!(
            got, want,
            "{name}: meshshot's edges against vtkExtractEdges'"
        );
        assert!(want.len() > 20, "{name}: {} edges", want.len());
    }
}
