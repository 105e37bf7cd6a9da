"""Test data for core/tests/stl_ply_obj.rs, made by other people's writers and readers.

Usage: python make_stl_ply_obj.py OUTDIR

For each case it writes
  NAME.<stl|ply|obj>   the file, written by trimesh, meshio, numpy (numpy-stl's record layout),
                       VTK's own writers, or by hand where no library writes the feature
                       (negative OBJ indices, line continuation, extra PLY elements);
  NAME.vtk             what VTK's reader (vtkSTLReader / vtkPLYReader / vtkOBJReader, defaults)
                       makes of it, written by vtkPolyDataWriter (binary legacy VTK);
  NAME.dump            the same reader output as text: points, cells, arrays (see dump()),
                       plus `expect` lines for what VTK's reader does not read (PLY edges and
                       extra properties) taken from the data the script wrote;
and cases.txt: one line per case, `NAME EXT IMAGE` (IMAGE: exact or coverage).
"""

import os
import struct
import sys

import numpy as np
import trimesh
import meshio
import vtk

OUT = sys.argv[1]
os.makedirs(OUT, exist_ok=True)
CASES = []


def path(name):
    return os.path.join(OUT, name)


def r(v):
    return repr(float(v))


def vtk_read(fname):
    ext = fname.rsplit(".", 1)[1]
    rd = {"stl": vtk.vtkSTLReader, "ply": vtk.vtkPLYReader, "obj": vtk.vtkOBJReader}[ext]()
    rd.SetFileName(fname)
    rd.Update()
    return rd.GetOutput()


def dump(poly, extra=()):
    """points N / x y z lines; verts|lines|polys K / `n id...` lines; parray NAME TYPE NCOMP
    NTUPLES / values; expect lines as given."""
    out = []
    pts = poly.GetPoints()
    n = poly.GetNumberOfPoints()
    out.append(f"points {n}")
    for i in range(n):
        out.append(" ".join(r(v) for v in pts.GetPoint(i)))
    for label, arr in (("verts", poly.GetVerts()), ("lines", poly.GetLines()), ("polys", poly.GetPolys())):
        conn = arr.GetConnectivityArray()
        offs = arr.GetOffsetsArray()
        k = arr.GetNumberOfCells()
        out.append(f"{label} {k}")
        for c in range(k):
            a, b = int(offs.GetValue(c)), int(offs.GetValue(c + 1))
            ids = [str(int(conn.GetValue(j))) for j in range(a, b)]
            out.append(" ".join([str(b - a)] + ids))
    pd = poly.GetPointData()
    for k in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(k)
        if a is None:
            continue
        nc, nt = a.GetNumberOfComponents(), a.GetNumberOfTuples()
        out.append(f"parray {a.GetName()} {a.GetDataTypeAsString().replace(' ', '_')} {nc} {nt}")
        for t in range(nt):
            out.append(" ".join(r(v) for v in a.GetTuple(t)))
    out.extend(extra)
    return "\n".join(out) + "\n"


def case(name, ext, image="exact", extra=()):
    fname = path(f"{name}.{ext}")
    poly = vtk_read(fname)
    assert poly.GetNumberOfPoints() > 0, f"VTK read nothing from {fname}"
    # meshshot's legacy reader has no string arrays: drop the field data vtkOBJReader adds
    # (MaterialNames); it holds no geometry.
    fd = poly.GetFieldData()
    for k in reversed(range(fd.GetNumberOfArrays())):
        if fd.GetAbstractArray(k).IsA("vtkStringArray"):
            fd.RemoveArray(k)
    # vtkOBJReader 9.7 gives GroupIds one tuple per polygon, not per cell, when the file has
    # lines or points: a legacy file with it is invalid, so drop cell arrays of the wrong size.
    cd = poly.GetCellData()
    for k in reversed(range(cd.GetNumberOfArrays())):
        if cd.GetAbstractArray(k).GetNumberOfTuples() != poly.GetNumberOfCells():
            cd.RemoveArray(k)
    w = vtk.vtkPolyDataWriter()
    w.SetFileName(path(f"{name}.vtk"))
    w.SetInputData(poly)
    w.SetFileTypeToBinary()
    assert w.Write() == 1
    with open(path(f"{name}.dump"), "w") as f:
        f.write(dump(poly, extra))
    CASES.append(f"{name} {ext} {image}")


# --- meshes ------------------------------------------------------------------------------------
sphere = trimesh.creation.icosphere(subdivisions=2, radius=2.0)
sphere.vertices = sphere.vertices.astype(np.float32).astype(np.float64)
box = trimesh.creation.box(extents=(1.0, 2.0, 0.5))

# --- STL ---------------------------------------------------------------------------------------
# trimesh binary (zero header) and ASCII.
with open(path("stl_trimesh_binary.stl"), "wb") as f:
    f.write(trimesh.exchange.stl.export_stl(sphere))
case("stl_trimesh_binary", "stl")
with open(path("stl_trimesh_ascii.stl"), "w") as f:
    f.write(trimesh.exchange.stl.export_stl_ascii(sphere))
case("stl_trimesh_ascii", "stl")

# numpy-stl's record layout with a header that starts with "solid" (as numpy-stl, SolidWorks and
# others write binary files), plus facets that merging makes degenerate and a -0.0 corner.
tri = sphere.vertices[sphere.faces].astype(np.float32)
extra = np.array(
    [
        [tri[0][0], tri[0][1], tri[0][0]],  # two equal corners: dropped after merging
        [tri[1][0], tri[1][1], tri[1][2]],  # a repeat of facet 1
    ],
    dtype=np.float32,
)
# A repeat of a facet that has a zero coordinate, with -0.0 there (merged: -0.0 == 0.0).
zf = next(i for i, f in enumerate(sphere.faces) if (sphere.vertices[f] == 0).any())
neg = tri[zf].copy()
neg[neg == 0] = np.float32(-0.0)
assert np.signbit(neg).any()
tri = np.concatenate([tri, extra, neg[None]])
rec = np.zeros(len(tri), dtype=[("normals", "<f4", (3,)), ("vectors", "<f4", (3, 3)), ("attr", "<u2")])
rec["vectors"] = tri
rec["normals"] = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
rec["attr"] = 7
with open(path("stl_solid_header_binary.stl"), "wb") as f:
    f.write(b"solid numpy-stl style binary header".ljust(80, b" "))
    f.write(struct.pack("<I", len(rec)))
    f.write(rec.tobytes())
case("stl_solid_header_binary", "stl")

# VTK's own ASCII writer, on the box (two solids would be merged; one here).
w = vtk.vtkSTLWriter()
src = vtk.vtkCubeSource()
src.SetXLength(1.5)
tris = vtk.vtkTriangleFilter()
tris.SetInputConnection(src.GetOutputPort())
w.SetInputConnection(tris.GetOutputPort())
w.SetFileName(path("stl_vtk_ascii.stl"))
w.SetFileTypeToASCII()
w.Write()
case("stl_vtk_ascii", "stl")

# --- PLY ---------------------------------------------------------------------------------------
# trimesh ascii: normals, RGBA bytes, an extra float property.
m = sphere.copy()
nv = len(m.vertices)
colors = np.stack(
    [(np.arange(nv) * 37) % 256, (np.arange(nv) * 91) % 256, (np.arange(nv) * 13 + 50) % 256, np.full(nv, 255)],
    axis=1,
).astype(np.uint8)
m.visual.vertex_colors = colors
quality = (np.arange(nv, dtype=np.float32) * 0.25).astype(np.float32)
m.vertex_attributes["quality"] = quality
m.vertex_normals  # computed once by trimesh, float64 (written as float)
with open(path("ply_trimesh_ascii.ply"), "wb") as f:
    f.write(trimesh.exchange.ply.export_ply(m, encoding="ascii", vertex_normal=True, include_attributes=True))
case("ply_trimesh_ascii", "ply", extra=[f"expect parray quality {nv} " + " ".join(r(v) for v in quality)])
with open(path("ply_trimesh_binary.ply"), "wb") as f:
    f.write(trimesh.exchange.ply.export_ply(m, encoding="binary", vertex_normal=True, include_attributes=True))
case("ply_trimesh_binary", "ply", extra=[f"expect parray quality {nv} " + " ".join(r(v) for v in quality)])

# meshio binary little-endian and ascii: float points, a double point property, quads.
bv = box.vertices.astype(np.float32)
quads = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]])
temp = np.arange(len(bv), dtype=np.float64) * 1.5 + 0.125
mm = meshio.Mesh(bv, [("quad", quads)], point_data={"temp": temp})
for binary, nm in ((True, "ply_meshio_binary"), (False, "ply_meshio_ascii")):
    mm.write(path(f"{nm}.ply"), file_format="ply", binary=binary)
    case(nm, "ply", extra=[f"expect parray temp {len(bv)} " + " ".join(r(v) for v in temp)])

# VTK's own writer, big-endian, with RGB colours and normals.
pd = vtk.vtkPolyData()
vp = vtk.vtkPoints()
for p in sphere.vertices:
    vp.InsertNextPoint(*p)
pd.SetPoints(vp)
cells = vtk.vtkCellArray()
for f3 in sphere.faces:
    cells.InsertNextCell(3, [int(i) for i in f3])
pd.SetPolys(cells)
rgb = vtk.vtkUnsignedCharArray()
rgb.SetName("RGB")
rgb.SetNumberOfComponents(3)
for i in range(nv):
    rgb.InsertNextTuple3(*[int(c) for c in colors[i][:3]])
pd.GetPointData().SetScalars(rgb)
nrm = vtk.vtkFloatArray()
nrm.SetName("Normals")
nrm.SetNumberOfComponents(3)
for v in sphere.vertex_normals:
    nrm.InsertNextTuple3(*v)
pd.GetPointData().SetNormals(nrm)
pw = vtk.vtkPLYWriter()
pw.SetInputData(pd)
pw.SetFileName(path("ply_vtk_big_endian.ply"))
pw.SetFileTypeToBinary()
pw.SetDataByteOrderToBigEndian()
pw.SetArrayName("RGB")
pw.SetColorModeToDefault()
pw.Write()
case("ply_vtk_big_endian", "ply")

# By hand (no library writes these): faces with ushort counts and uint indices, per-face colours
# and a tag, an edge element, then two other elements (one with a list); binary little-endian.
# (vtkPLYReader 9.7 crashes on an unknown element between the vertices and the faces.)
hv = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 1.5], [3, 1, 0.5]], dtype=np.float32)
hf = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [1, 5, 2], [0, 3, 2, 1]]
edges = [[0, 5], [3, 5]]
head = [
    "ply",
    "format binary_little_endian 1.0",
    "comment written by make_stl_ply_obj.py",
    f"element vertex {len(hv)}",
    "property float x",
    "property float y",
    "property float z",
    "property short level",
    f"element face {len(hf)}",
    "property list ushort uint vertex_indices",
    "property uchar red",
    "property uchar green",
    "property uchar blue",
    "property int tag",
    f"element edge {len(edges)}",
    "property int vertex1",
    "property int vertex2",
    "element material 2",
    "property float shine",
    "property int id",
    "element trailer 1",
    "property list uint short junk",
    "end_header",
]
body = b""
for i, p in enumerate(hv):
    body += struct.pack("<3fh", *p, -i)
for k, f4 in enumerate(hf):
    body += struct.pack(f"<H{len(f4)}I", len(f4), *f4) + struct.pack("<3Bi", 10 * k, 20 * k, 30 * k, 100 + k)
for e in edges:
    body += struct.pack("<2i", *e)
body += struct.pack("<fi", 0.5, 1) + struct.pack("<fi", 0.25, 2)
body += struct.pack("<I3h", 3, 1, 2, 3)
with open(path("ply_hand_elements.ply"), "wb") as f:
    f.write(("\n".join(head) + "\n").encode() + body)
case(
    "ply_hand_elements",
    "ply",
    extra=[
        "expect edges " + " ".join(f"{a} {b}" for a, b in edges),
        f"expect parray level {len(hv)} " + " ".join(r(-i) for i in range(len(hv))),
        f"expect carray tag {len(hf)} " + " ".join(r(100 + k) for k in range(len(hf))),
    ],
)

# --- OBJ ---------------------------------------------------------------------------------------
# trimesh: consistent per-point normals (`f a//a`), and with texture coordinates (`a/a/a`).
with open(path("obj_trimesh_normals.obj"), "w") as f:
    f.write(trimesh.exchange.obj.export_obj(sphere, include_normals=True, include_texture=False))
case("obj_trimesh_normals", "obj")
uv = (sphere.vertices[:, :2] * 0.25 + 0.5).astype(np.float64)
tex = trimesh.Trimesh(
    sphere.vertices, sphere.faces, visual=trimesh.visual.TextureVisuals(uv=uv), process=False
)
with open(path("obj_trimesh_vt_vn.obj"), "w") as f:
    f.write(trimesh.exchange.obj.export_obj(tex, include_normals=True, include_texture=True, write_texture=False))
case("obj_trimesh_vt_vn", "obj")

# By hand: `v` corners, negative indices, polygons, lines, points, ignored statements, a
# continued line, vertex colours k/255 (so that VTK's bytes are exact). (vtkOBJReader drops
# lines and points, and duplicates points, once texture coordinates appear: those are below.)
lines = ["# by make_stl_ply_obj.py", "mtllib none.mtl", "o thing", "g part1"]
for j in range(4):
    for i in range(4):
        x, y, z = i * 0.5, j * 0.5, ((i * 7 + j * 3) % 5) * 0.1
        c = [((i * 60 + 20) % 256) / 255, ((j * 70 + 10) % 256) / 255, (((i + j) * 30) % 256) / 255]
        lines.append(f"v {r(x)} {r(y)} {r(z)} {r(c[0])} {r(c[1])} {r(c[2])}")
lines += ["usemtl m1", "s 1"]
lines.append("f 1 2 6")
lines.append("f 2 3 \\")
lines.append("  7 6")  # a quad, continued
lines.append("f -14 -13 -9 -10")  # points 3 4 8 7 (16 defined): a quad by relative indices
lines.append("g part2")
lines.append("f 9 10 14 13 12")  # a pentagon (non-planar is fine: a fan)
lines.append("f 10 11 15 14")
lines.append("f -6 -5 -1")
lines.append("s off")
lines.append("l 1 2 3 4")
lines.append("l 5 9")
lines.append("l -1 -2")
lines.append("p 13")
lines.append("p 14 15 16")
with open(path("obj_hand_forms.obj"), "w") as f:
    f.write("\n".join(lines) + "\n")
case("obj_hand_forms", "obj")

# By hand: `v/vt` corners, absolute and relative. vtkOBJReader gives each corner its own point,
# so normals computed from its connectivity are per face, meshshot's (shared points) smooth:
# only the covered pixels can agree.
lines = []
for j in range(3):
    for i in range(3):
        lines.append(f"v {r(i * 0.75)} {r(j * 0.5)} {r(((i + 2 * j) % 3) * 0.2)}")
lines += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
lines.append("f 1/1 2/2 5/3 4/4")
lines.append("f 2/1 3/2 6/3")
lines.append("f -4/-4 -3/-3 -1/-2")  # points 6 7 9
lines.append("f 4/1 5/2 8/3 7/4")
with open(path("obj_hand_vt.obj"), "w") as f:
    f.write("\n".join(lines) + "\n")
case("obj_hand_vt", "obj", image="coverage")

# By hand: a crease (a point with two different normals): meshshot ignores the normals, VTK keeps
# them per corner, so only the covered pixels can agree.
crease = [
    "v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 0.5 0.5 0.7",
    "vn 0 0 1", "vn 0 0.6 0.8", "vn 0.6 0 0.8",
    "f 1//1 2//1 5//2", "f 2//3 3//3 5//3", "f 3//1 4//1 5//1", "f 4//2 1//2 5//2",
]
with open(path("obj_hand_crease.obj"), "w") as f:
    f.write("\n".join(crease) + "\n")
case("obj_hand_crease", "obj", image="coverage")

with open(path("cases.txt"), "w") as f:
    f.write("\n".join(CASES) + "\n")
print(f"{len(CASES)} cases in {OUT}")
