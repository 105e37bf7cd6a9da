"""Reference data for core/tests/geometry_vtk.rs, made by VTK itself.

usage: geometry_cases.py OUTDIR

For every case it writes, under OUTDIR:
  NAME.cells.txt   the input data set in a plain text form the Rust test parses (points as
                   Python reprs, which round-trip exactly; cells; polyhedron faces; scalars)
  NAME.42.vtk      the input, legacy VTK 4.2 (unstructured grids: vtkUnstructuredGridWriter)
  NAME.51.vtk      the input, legacy VTK 5.1 (OFFSETS / CONNECTIVITY layout)
  NAME.gf.vtk      vtkGeometryFilter's surface, legacy POLYDATA (binary, exact)
  NAME.dssf.vtk    vtkDataSetSurfaceFilter's surface (NonlinearSubdivisionLevel 0: corners only)
  NAME.tri.vtk     vtkTriangleFilter of the geometry filter's surface (VTK's triangulation of
                   its polygons, concave ones included)
  NAME.faces.txt   vtkGeometryFilter's output cells as original point and cell ids
                   (vtkOriginalPointIds / vtkOriginalCellIds), one per line: `P cell id...`,
                   `L cell id...`, `V cell id...` (only where those ids are meaningful)
  NAME.contour.vtk vtkContourFilter's output (contour cases)
and a manifest OUTDIR/cases.txt, one line per case: `NAME KIND REFS...` where REFS name the
surfaces the test compares coverage with, plus `faces` when NAME.faces.txt is to be matched
exactly, `sequence` when in order too, and `contour=ARRAY:v1,v2` for contour cases.
"""

import os
import random
import sys

import vtk

OUT = sys.argv[1]
os.makedirs(OUT, exist_ok=True)
MANIFEST = []
rng = random.Random(441)


def dyadic_jitter(scale=1.0 / 8.0):
    """A small offset that float32 and %g print exactly (a multiple of 1/128)."""
    return rng.randint(-16, 16) / 128.0 * (scale * 8.0)


def jitter_points(ds, scale=1.0 / 8.0, only=None):
    pts = ds.GetPoints()
    for i in range(pts.GetNumberOfPoints()):
        if only is not None and i not in only:
            continue
        x = pts.GetPoint(i)
        pts.SetPoint(i, x[0] + dyadic_jitter(scale), x[1] + dyadic_jitter(scale), x[2] + dyadic_jitter(scale))
    pts.Modified()


def kind_of(ds):
    if ds.IsA("vtkUnstructuredGrid"):
        return "UnstructuredGrid"
    if ds.IsA("vtkPolyData"):
        return "PolyData"
    if ds.IsA("vtkImageData"):
        return "ImageData"
    if ds.IsA("vtkRectilinearGrid"):
        return "RectilinearGrid"
    if ds.IsA("vtkStructuredGrid"):
        return "StructuredGrid"
    raise ValueError(ds.GetClassName())


def polyhedron_faces(ds, c):
    cell = ds.GetCell(c)
    out = []
    for f in range(cell.GetNumberOfFaces()):
        face = cell.GetFace(f)
        out.append([face.GetPointId(k) for k in range(face.GetNumberOfPoints())])
    return out


def dump_cells(ds, path):
    lines = ["kind " + kind_of(ds)]
    if ds.IsA("vtkImageData") or ds.IsA("vtkRectilinearGrid") or ds.IsA("vtkStructuredGrid"):
        dims = [0, 0, 0]
        ds.GetDimensions(dims)
        lines.append("dims %d %d %d" % tuple(dims))
    n = ds.GetNumberOfPoints()
    lines.append("points %d" % n)
    for i in range(n):
        lines.append("%r %r %r" % tuple(ds.GetPoint(i)))
    if ds.IsA("vtkUnstructuredGrid") or ds.IsA("vtkPolyData"):
        m = ds.GetNumberOfCells()
        lines.append("cells %d" % m)
        faces = []
        for c in range(m):
            t = ds.GetCellType(c)
            ids = vtk.vtkIdList()
            if t == vtk.VTK_POLYHEDRON:
                fl = polyhedron_faces(ds, c)
                seen = []
                for f in fl:
                    for p in f:
                        if p not in seen:
                            seen.append(p)
                ids_l = seen
                faces.append((c, fl))
            else:
                ds.GetCellPoints(c, ids)
                ids_l = [ids.GetId(k) for k in range(ids.GetNumberOfIds())]
            lines.append("%d %d %s" % (t, len(ids_l), " ".join(map(str, ids_l))))
        for c, fl in faces:
            lines.append("polyfaces %d %d" % (c, len(fl)))
            for f in fl:
                lines.append("%d %s" % (len(f), " ".join(map(str, f))))
    pd = ds.GetPointData()
    for a in range(pd.GetNumberOfArrays()):
        arr = pd.GetArray(a)
        if arr is None or arr.GetNumberOfComponents() != 1:
            continue
        lines.append("scalar %s %d" % (arr.GetName(), arr.GetNumberOfTuples()))
        lines.append(" ".join(repr(arr.GetValue(i)) for i in range(arr.GetNumberOfTuples())))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_input(ds, name):
    writers = {
        "UnstructuredGrid": vtk.vtkUnstructuredGridWriter,
        "PolyData": vtk.vtkPolyDataWriter,
        "ImageData": vtk.vtkStructuredPointsWriter,
        "RectilinearGrid": vtk.vtkRectilinearGridWriter,
        "StructuredGrid": vtk.vtkStructuredGridWriter,
    }
    for version, binary in ((42, False), (51, True)):
        w = writers[kind_of(ds)]()
        w.SetInputData(ds)
        w.SetFileName(os.path.join(OUT, "%s.%d.vtk" % (name, version)))
        w.SetFileVersion(version)
        if binary:
            w.SetFileTypeToBinary()
        w.Write()


def write_polydata(pd, path):
    """A surface without its arrays (only geometry is compared), binary legacy (exact)."""
    clean = vtk.vtkPolyData()
    clean.ShallowCopy(pd)
    clean.GetPointData().Initialize()
    clean.GetCellData().Initialize()
    clean.GetFieldData().Initialize()
    w = vtk.vtkPolyDataWriter()
    w.SetInputData(clean)
    w.SetFileName(path)
    w.SetFileVersion(42)
    w.SetFileTypeToBinary()
    w.Write()


def surfaces(ds, name, ids_valid):
    gf = vtk.vtkGeometryFilter()
    gf.SetInputData(ds)
    gf.SetPassThroughPointIds(True)
    gf.SetPassThroughCellIds(True)
    gf.Update()
    out = gf.GetOutput()
    write_polydata(out, os.path.join(OUT, name + ".gf.vtk"))
    tri = vtk.vtkTriangleFilter()
    tri.SetInputData(out)
    tri.Update()
    write_polydata(tri.GetOutput(), os.path.join(OUT, name + ".tri.vtk"))
    ds_f = vtk.vtkDataSetSurfaceFilter()
    ds_f.SetInputData(ds)
    ds_f.SetNonlinearSubdivisionLevel(0)
    ds_f.Update()
    write_polydata(ds_f.GetOutput(), os.path.join(OUT, name + ".dssf.vtk"))
    if ids_valid:
        pid = out.GetPointData().GetArray("vtkOriginalPointIds")
        cid = out.GetCellData().GetArray("vtkOriginalCellIds")
        lines = []
        for c in range(out.GetNumberOfCells()):
            cell = out.GetCell(c)
            dim = cell.GetCellDimension()
            tag = {0: "V", 1: "L", 2: "P"}[dim]
            ids = [int(pid.GetValue(cell.GetPointId(k))) for k in range(cell.GetNumberOfPoints())]
            lines.append("%s %d %s" % (tag, int(cid.GetValue(c)), " ".join(map(str, ids))))
        with open(os.path.join(OUT, name + ".faces.txt"), "w") as f:
            f.write("\n".join(lines) + "\n")


def case(ds, name, refs, ids_valid=True, sequence=False, extra=()):
    dump_cells(ds, os.path.join(OUT, name + ".cells.txt"))
    write_input(ds, name)
    surfaces(ds, name, ids_valid)
    flags = list(refs)
    if ids_valid:
        flags.append("faces")
    if sequence:
        flags.append("sequence")
    flags.extend(extra)
    MANIFEST.append("%s %s %s" % (name, kind_of(ds), " ".join(flags)))


def cell_source(cell_type, blocks=(2, 2, 2), order=None):
    s = vtk.vtkCellTypeSource()
    s.SetCellType(cell_type)
    s.SetBlocksDimensions(*blocks)
    if order is not None:
        s.SetCellOrder(order)
    s.SetOutputPrecision(vtk.vtkAlgorithm.DOUBLE_PRECISION)
    s.Update()
    ug = vtk.vtkUnstructuredGrid()
    ug.DeepCopy(s.GetOutput())
    ug.GetPointData().Initialize()
    ug.GetCellData().Initialize()
    return ug


def corner_ids(ug, corners):
    ids = set()
    for c in range(ug.GetNumberOfCells()):
        pts = vtk.vtkIdList()
        ug.GetCellPoints(c, pts)
        for k in range(corners):
            ids.add(pts.GetId(k))
    return ids


def append(*grids):
    a = vtk.vtkAppendFilter()
    for g in grids:
        a.AddInputData(g)
    a.SetMergePoints(False)
    a.Update()
    ug = vtk.vtkUnstructuredGrid()
    ug.DeepCopy(a.GetOutput())
    return ug


def translated(ug, dx, dy, dz):
    t = vtk.vtkTransform()
    t.Translate(dx, dy, dz)
    f = vtk.vtkTransformFilter()
    f.SetTransform(t)
    f.SetInputData(ug)
    f.Update()
    out = vtk.vtkUnstructuredGrid()
    out.DeepCopy(f.GetOutput())
    return out


def hide_one_cell(ug, keep_every=5):
    """A block with holes: drops every `keep_every`-th cell so that inner faces show."""
    out = vtk.vtkUnstructuredGrid()
    out.SetPoints(ug.GetPoints())
    for c in range(ug.GetNumberOfCells()):
        if c % keep_every == 2:
            continue
        ids = vtk.vtkIdList()
        ug.GetCellPoints(c, ids)
        out.InsertNextCell(ug.GetCellType(c), ids)
    return out


# ---- linear volume cells: jittered corners, exact faces --------------------------------------
LINEAR = [
    ("tetra", vtk.VTK_TETRA),
    ("voxel", vtk.VTK_VOXEL),
    ("hexahedron", vtk.VTK_HEXAHEDRON),
    ("wedge", vtk.VTK_WEDGE),
    ("pyramid", vtk.VTK_PYRAMID),
]
for name, t in LINEAR:
    ug = cell_source(t, (3, 2, 2))
    if t != vtk.VTK_VOXEL:  # a voxel stays axis-aligned
        jitter_points(ug)
    case(hide_one_cell(ug), name, ["gf", "dssf"])


def prism_block(sides, rings=2, layers=2):
    """Pentagonal or hexagonal prisms around a centre, `layers` high, sharing side faces."""
    import math

    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    ug = vtk.vtkUnstructuredGrid()
    ug.SetPoints(pts)
    index = {}

    def point(cx, cy, k, z):
        key = (round(cx, 6), round(cy, 6), k, z)
        if key not in index:
            index[key] = pts.InsertNextPoint(cx, cy, z)
        return index[key]

    cells = []
    for r in range(rings):
        cx = 2.0 * r
        base = []
        for k in range(sides):
            a = 2.0 * math.pi * (k + 0.5) / sides
            # exact-ish coordinates rounded to 1/64
            base.append((round((cx + math.cos(a)) * 64) / 64, round(math.sin(a) * 64) / 64))
        for z in range(layers):
            bottom = [point(x, y, None, float(z)) for x, y in base]
            top = [point(x, y, None, float(z + 1)) for x, y in base]
            cells.append(bottom + top)
    t = vtk.VTK_PENTAGONAL_PRISM if sides == 5 else vtk.VTK_HEXAGONAL_PRISM
    for c in cells:
        ug.InsertNextCell(t, len(c), c)
    return ug


case(prism_block(5), "pentagonal_prism", ["gf", "dssf"])
case(prism_block(6), "hexagonal_prism", ["gf", "dssf"])


def polyhedra():
    """A 3x2x1 block of cubes as polyhedra, the middle one an L-shaped prism (concave faces)."""
    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    ug = vtk.vtkUnstructuredGrid()
    ug.SetPoints(pts)
    index = {}

    def p(x, y, z):
        if (x, y, z) not in index:
            index[(x, y, z)] = pts.InsertNextPoint(x, y, z)
        return index[(x, y, z)]

    def insert(faces):
        stream = vtk.vtkIdList()
        stream.InsertNextId(len(faces))
        for f in faces:
            stream.InsertNextId(len(f))
            for i in f:
                stream.InsertNextId(i)
        ug.InsertNextCell(vtk.VTK_POLYHEDRON, stream)

    def cube(x, y, z):
        c = [p(x, y, z), p(x + 1, y, z), p(x + 1, y + 1, z), p(x, y + 1, z),
             p(x, y, z + 1), p(x + 1, y, z + 1), p(x + 1, y + 1, z + 1), p(x, y + 1, z + 1)]
        return [[c[0], c[3], c[2], c[1]], [c[4], c[5], c[6], c[7]], [c[0], c[1], c[5], c[4]],
                [c[1], c[2], c[6], c[5]], [c[2], c[3], c[7], c[6]], [c[3], c[0], c[4], c[7]]]

    for x in range(3):
        insert(cube(x, 0, 0))
    # An L-shaped prism on top: its L faces are concave hexagons; start the L at a corner whose
    # fan would spill outside the L.
    L = [(1, 0), (2, 0), (2, 2), (0, 2), (0, 1), (1, 1)]
    bottom = [p(x + 4, y, 0) for x, y in L]
    top = [p(x + 4, y, 1) for x, y in L]
    faces = [list(reversed(bottom)), top]
    for k in range(6):
        a, b = k, (k + 1) % 6
        faces.append([bottom[a], bottom[b], top[b], top[a]])
    insert(faces)
    return ug


case(polyhedra(), "polyhedron", ["tri"])

# ---- higher-order cells: corners only (mid-nodes displaced, so using them would show) --------
HIGHER = [
    ("quadratic_tetra", vtk.VTK_QUADRATIC_TETRA, None, 4),
    ("quadratic_hexahedron", vtk.VTK_QUADRATIC_HEXAHEDRON, None, 8),
    ("quadratic_wedge", vtk.VTK_QUADRATIC_WEDGE, None, 6),
    ("quadratic_pyramid", vtk.VTK_QUADRATIC_PYRAMID, None, 5),
    ("triquadratic_hexahedron", vtk.VTK_TRIQUADRATIC_HEXAHEDRON, None, 8),
    ("lagrange_hexahedron", vtk.VTK_LAGRANGE_HEXAHEDRON, 2, 8),
    ("lagrange_tetra", vtk.VTK_LAGRANGE_TETRAHEDRON, 2, 4),
    ("lagrange_wedge", vtk.VTK_LAGRANGE_WEDGE, 2, 6),
    ("bezier_hexahedron", vtk.VTK_BEZIER_HEXAHEDRON, 2, 8),
]
for name, t, order, corners in HIGHER:
    ug = cell_source(t, (2, 2, 1), order)
    keep = corner_ids(ug, corners)
    mids = set(range(ug.GetNumberOfPoints())) - keep
    jitter_points(ug, scale=0.25, only=mids)
    case(ug, name, ["dssf"], ids_valid=False)

# ---- 2-D and 1-D higher-order cells in an unstructured grid ---------------------------------
for name, t, order in [
    ("quadratic_triangle", vtk.VTK_QUADRATIC_TRIANGLE, None),
    ("quadratic_quad", vtk.VTK_QUADRATIC_QUAD, None),
    ("lagrange_quadrilateral", vtk.VTK_LAGRANGE_QUADRILATERAL, 2),
    ("lagrange_triangle", vtk.VTK_LAGRANGE_TRIANGLE, 2),
]:
    ug = cell_source(t, (3, 2, 1), order)
    case(ug, name, ["dssf"], ids_valid=False)

# ---- mixed: tetra, hexahedra, wedges, a pyramid block, 2-D cells, lines and vertices ---------
mixed = append(
    hide_one_cell(cell_source(vtk.VTK_HEXAHEDRON, (2, 2, 2))),
    translated(cell_source(vtk.VTK_TETRA, (2, 2, 1)), 2.0, 0.0, 0.0),
    translated(cell_source(vtk.VTK_WEDGE, (2, 1, 2)), 0.0, 2.0, 0.0),
    translated(cell_source(vtk.VTK_PYRAMID, (1, 1, 1)), 2.0, 2.0, 0.0),
    translated(cell_source(vtk.VTK_QUAD, (2, 2, 1)), 0.0, 0.0, 3.0),
    translated(cell_source(vtk.VTK_TRIANGLE, (2, 2, 1)), 2.0, 0.0, 3.0),
)
jitter_points(mixed, scale=1.0 / 16.0)
case(mixed, "mixed", ["gf", "dssf"])

# ---- structured data: 3-D, 2-D, 1-D, a single point ------------------------------------------


def image(dims):
    d = vtk.vtkImageData()
    d.SetDimensions(*dims)
    d.SetSpacing(0.5, 0.75, 1.0)
    d.SetOrigin(-1.0, 0.5, 0.25)
    return d


def rectilinear(dims):
    d = vtk.vtkRectilinearGrid()
    d.SetDimensions(*dims)
    for ax, setter in enumerate((d.SetXCoordinates, d.SetYCoordinates, d.SetZCoordinates)):
        a = vtk.vtkDoubleArray()
        x = 0.0
        for i in range(dims[ax]):
            a.InsertNextValue(x)
            x += 0.25 * (1 + (i % 3))
        setter(a)
    return d


def curvilinear(dims):
    d = vtk.vtkStructuredGrid()
    d.SetDimensions(*dims)
    p = vtk.vtkPoints()
    p.SetDataTypeToDouble()
    for k in range(dims[2]):
        for j in range(dims[1]):
            for i in range(dims[0]):
                # a bent, sheared block (non-planar quads)
                p.InsertNextPoint(i + 0.125 * j * j, j + 0.0625 * i * k, k + 0.125 * i * i / 4.0)
    d.SetPoints(p)
    return d


for maker, tag in ((image, "image"), (rectilinear, "rectilinear"), (curvilinear, "structured")):
    for dims, dtag in (((4, 3, 5), "3d"), ((2, 2, 2), "3d_one_cell"), ((4, 1, 3), "2d"),
                       ((1, 4, 3), "2d_yz"), ((5, 1, 1), "1d"), ((1, 1, 1), "point")):
        case(maker(dims), "%s_%s" % (tag, dtag), ["gf"], sequence=True)

# ---- concave polygons: an L and a star, against vtkTriangleFilter ---------------------------


def polygons():
    import math

    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    polys = vtk.vtkCellArray()

    def add(xy, z=0.0, dx=0.0):
        ids = [pts.InsertNextPoint(x + dx, y, z) for x, y in xy]
        polys.InsertNextCell(len(ids))
        for i in ids:
            polys.InsertCellPoint(i)

    # The L, starting next to its reflex corner (its fan would cover the missing square).
    add([(2, 1), (1, 1), (1, 2), (0, 2), (0, 0), (2, 0)])
    # A five-pointed star, starting at an inner corner.
    star = []
    for k in range(10):
        r = 1.0 if k % 2 else 0.375
        a = math.pi * (0.5 + (k + 0.5) / 5.0)
        star.append((round(r * math.cos(a) * 256) / 256, round(r * math.sin(a) * 256) / 256))
    add(star, dx=3.5)
    # A comb (several reflex corners), tilted out of the xy plane.
    comb = [(0, 0), (5, 0), (5, 2), (4, 2), (4, 1), (3, 1), (3, 2), (2, 2), (2, 1), (1, 1), (1, 2), (0, 2)]
    ids = [pts.InsertNextPoint(x * 0.5 + 6.0, y * 0.5, 0.25 * x * 0.5) for x, y in comb]
    polys.InsertNextCell(len(ids))
    for i in ids:
        polys.InsertCellPoint(i)
    # A convex hexagon and a quad (must keep the fan).
    add([(0, 0), (1, 0), (1.5, 0.5), (1, 1), (0, 1), (-0.5, 0.5)], dx=0.0, z=0.0)
    pd = vtk.vtkPolyData()
    pd.SetPoints(pts)
    pd.SetPolys(polys)
    # move the hexagon away from the L
    for i in range(pts.GetNumberOfPoints() - 6, pts.GetNumberOfPoints()):
        x = pts.GetPoint(i)
        pts.SetPoint(i, x[0], x[1] - 2.5, x[2])
    return pd


case(polygons(), "concave_polygons", ["tri"], ids_valid=False)

# ---- contours ---------------------------------------------------------------------------------


def with_scalar(ds, name, f):
    arr = vtk.vtkDoubleArray()
    arr.SetName(name)
    for i in range(ds.GetNumberOfPoints()):
        arr.InsertNextValue(f(ds.GetPoint(i)))
    ds.GetPointData().AddArray(arr)
    return ds


def contour_case(ds, name, array, values, refs=("contour",)):
    cf = vtk.vtkContourFilter()
    cf.SetInputData(ds)
    cf.SetInputArrayToProcess(0, 0, 0, vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, array)
    for k, v in enumerate(values):
        cf.SetValue(k, v)
    cf.Update()
    write_polydata(cf.GetOutput(), os.path.join(OUT, name + ".contour.vtk"))
    dump_cells(ds, os.path.join(OUT, name + ".cells.txt"))
    write_input(ds, name)
    MANIFEST.append("%s %s %s contour=%s:%s" % (
        name, kind_of(ds), " ".join(refs), array, ",".join(repr(v) for v in values)))


def blob(p):
    x, y, z = p
    return (x - 1.9) ** 2 + (y - 1.6) ** 2 + 1.5 * (z - 1.4) ** 2 + 0.3 * x * y


tets = cell_source(vtk.VTK_TETRA, (6, 6, 5))
tets.GetPoints().SetPoint(0, 0.0, 0.0, 0.0)
jitter_points(tets, scale=1.0 / 24.0)
contour_case(with_scalar(tets, "f", blob), "contour_tetra", "f", [1.0, 2.6])
hexes = cell_source(vtk.VTK_HEXAHEDRON, (6, 6, 5))
jitter_points(hexes, scale=1.0 / 24.0)
contour_case(with_scalar(hexes, "f", blob), "contour_hexahedron", "f", [1.0, 2.6])
wedges = cell_source(vtk.VTK_WEDGE, (6, 6, 5))
contour_case(with_scalar(wedges, "f", blob), "contour_wedge", "f", [1.7])
img = vtk.vtkImageData()
img.SetDimensions(25, 21, 18)
img.SetSpacing(0.25, 0.25, 0.25)
img.SetOrigin(-1.0, -1.0, -0.75)
contour_case(with_scalar(img, "f", blob), "contour_image", "f", [3.0, 6.5])

with open(os.path.join(OUT, "cases.txt"), "w") as f:
    f.write("\n".join(MANIFEST) + "\n")
print("wrote %d cases to %s" % (len(MANIFEST), OUT))
