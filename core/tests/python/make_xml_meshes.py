"""VTK XML test files, written by VTK's own writers, and what VTK's own readers read from them.

    make_xml_meshes.py OUTDIR          writes the files and, for each, OUTDIR/<file>.dump
    make_xml_meshes.py --dump FILE OUT  writes OUT: what VTK reads from FILE (any VTK XML file)

A dump lists the data sets VTK's reader gives, in order (the leaves of a multiblock file; for a
parallel summary file, each piece file read on its own), in a line format the Rust test
(core/tests/vtk_xml.rs) parses: floats are printed with repr() (shortest round trip, exact).
OUTDIR/manifest.txt lists the files, one per line, with the file the dump compares against.
"""

import math
import os
import struct
import sys

import numpy as np
import vtk
from vtk.util import numpy_support as ns

# ----------------------------------------------------------------------------------------------
# Dumping what VTK reads


def reader_for(path):
    ext = os.path.splitext(path)[1].lower()
    return {
        ".vtp": vtk.vtkXMLPolyDataReader,
        ".vtu": vtk.vtkXMLUnstructuredGridReader,
        ".vti": vtk.vtkXMLImageDataReader,
        ".vtr": vtk.vtkXMLRectilinearGridReader,
        ".vts": vtk.vtkXMLStructuredGridReader,
        ".vtm": vtk.vtkXMLMultiBlockDataReader,
    }[ext]()


def type_name(a):
    dt = ns.vtk_to_numpy(a).dtype
    return {
        ("i", 1): "Int8",
        ("u", 1): "UInt8",
        ("i", 2): "Int16",
        ("u", 2): "UInt16",
        ("i", 4): "Int32",
        ("u", 4): "UInt32",
        ("i", 8): "Int64",
        ("u", 8): "UInt64",
        ("f", 4): "Float32",
        ("f", 8): "Float64",
    }[(dt.kind, dt.itemsize)]


def nums(values):
    return " ".join(repr(float(v)) if isinstance(v, float) else str(v) for v in values)


def dump_arrays(out, where, data, attributes):
    kinds = {0: "Scalars", 1: "Vectors", 2: "Normals", 3: "Other", 4: "Other"}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        if a is None or a.GetDataType() == vtk.VTK_BIT:
            continue  # string and bit arrays: meshshot skips them
        kind = "Field"
        if attributes:
            kind = kinds.get(data.IsArrayAnAttribute(i), "Field")
        v = ns.vtk_to_numpy(a).reshape(-1)
        floats = v.dtype.kind == "f"
        values = [float(x) for x in v] if floats else [int(x) for x in v]
        out.append(
            f"array {where} {a.GetName().encode().hex() or '-'} {kind} {type_name(a)} "
            f"{a.GetNumberOfComponents()} {len(values)}"
        )
        out.append(nums(values))


def dump_dataset(out, ds, name):
    out.append("set")
    kinds = {
        vtk.VTK_POLY_DATA: "PolyData",
        vtk.VTK_UNSTRUCTURED_GRID: "UnstructuredGrid",
        vtk.VTK_IMAGE_DATA: "ImageData",
        vtk.VTK_RECTILINEAR_GRID: "RectilinearGrid",
        vtk.VTK_STRUCTURED_GRID: "StructuredGrid",
    }
    kind = kinds[ds.GetDataObjectType()]
    out.append(f"kind {kind}")
    out.append(f"name {name.encode().hex() or '-'}")
    if kind in ("ImageData", "RectilinearGrid", "StructuredGrid"):
        d = [0, 0, 0]
        ds.GetDimensions(d)
        out.append("dims " + " ".join(map(str, d)))
    else:
        out.append("dims 0 0 0")
    n = ds.GetNumberOfPoints()
    out.append(f"points {n}")
    pts = []
    for i in range(n):
        pts.extend(ds.GetPoint(i))
    out.append(nums(pts))
    if kind in ("PolyData", "UnstructuredGrid"):
        nc = ds.GetNumberOfCells()
        types, offsets, conn, faces = [], [0], [], []
        ids = vtk.vtkIdList()
        for c in range(nc):
            t = ds.GetCellType(c)
            types.append(t)
            ds.GetCellPoints(c, ids)
            conn.extend(ids.GetId(k) for k in range(ids.GetNumberOfIds()))
            offsets.append(len(conn))
            if t == vtk.VTK_POLYHEDRON:
                fs = vtk.vtkIdList()
                ds.GetFaceStream(c, fs)
                faces.append(f"faces {c} " + " ".join(str(fs.GetId(k)) for k in range(fs.GetNumberOfIds())))
        out.append(f"cells {nc}")
        out.append("types " + " ".join(map(str, types)))
        out.append("offsets " + " ".join(map(str, offsets)))
        out.append("conn " + " ".join(map(str, conn)))
        out.extend(faces)
    dump_arrays(out, "point", ds.GetPointData(), True)
    dump_arrays(out, "cell", ds.GetCellData(), True)
    dump_arrays(out, "field", ds.GetFieldData(), False)
    out.append("end")


def read_with_vtk(path):
    r = reader_for(path)
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise RuntimeError(f"VTK could not read {path}")
    return r.GetOutputDataObject(0)


def dump_file(path, out_path):
    out = []
    obj = read_with_vtk(path)
    if obj.IsA("vtkMultiBlockDataSet"):
        it = obj.NewTreeIterator()
        it.VisitOnlyLeavesOn()
        it.SkipEmptyNodesOn()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            md = it.GetCurrentMetaData()
            name = md.Get(vtk.vtkCompositeDataSet.NAME()) if md.Has(vtk.vtkCompositeDataSet.NAME()) else ""
            dump_dataset(out, it.GetCurrentDataObject(), name or "")
            it.GoToNextItem()
    else:
        dump_dataset(out, obj, "")
    with open(out_path, "w") as f:
        f.write("\n".join(out) + "\n")


def dump_pieces(summary, pieces, out_path):
    """A parallel summary: each piece file read by VTK's serial reader, in order."""
    out = []
    for p in pieces:
        dump_dataset(out, read_with_vtk(p), os.path.basename(p))
    with open(out_path, "w") as f:
        f.write("\n".join(out) + "\n")


# ----------------------------------------------------------------------------------------------
# Meshes


def add(data, name, values, comps=1, active=None):
    a = ns.numpy_to_vtk(np.ascontiguousarray(values), deep=1)
    a.SetName(name)
    if comps > 1:
        a.SetNumberOfComponents(comps)
    data.AddArray(a)
    if active == "scalars":
        data.SetActiveScalars(name)
    elif active == "normals":
        data.SetActiveNormals(name)
    elif active == "vectors":
        data.SetActiveVectors(name)
    elif active == "tcoords":
        data.SetActiveTCoords(name)
    elif active == "tensors":
        data.SetActiveTensors(name)


def typed_arrays(data, n, seed):
    """One array of each integer type, with the type's extreme values."""
    rng = np.random.default_rng(seed)
    for dt in (np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32):
        info = np.iinfo(dt)
        v = rng.integers(info.min, info.max, size=n, endpoint=True).astype(dt)
        v[0], v[-1] = info.min, info.max
        add(data, f"t_{np.dtype(dt).name}", v)
    # 64-bit values within 2^53 (exact as f64), plus a large one that is exactly representable.
    add(data, "t_int64", np.array([(-1) ** i * (2**53 - i) for i in range(n)], dtype=np.int64))
    add(data, "t_uint64", np.array([2**63 + 2**40 * i for i in range(n)], dtype=np.uint64))


def strings(data, name, n):
    s = vtk.vtkStringArray()
    s.SetName(name)
    for i in range(n):
        s.InsertNextValue(f"label {i}")
    data.AddArray(s)


def field_data(ds):
    fd = ds.GetFieldData()
    add(fd, "time", np.array([1.25], dtype=np.float64))
    add(fd, "ints", np.array([[1, -2, 3], [4, 5, -6]], dtype=np.int32), comps=3)
    strings(fd, "names", 2)


def point_cell_data(ds, seed):
    rng = np.random.default_rng(seed)
    n = ds.GetNumberOfPoints()
    nc = ds.GetNumberOfCells()
    pd, cd = ds.GetPointData(), ds.GetCellData()
    add(pd, "temperature", rng.normal(size=n).astype(np.float32), active="scalars")
    nrm = rng.normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    add(pd, "Normals", nrm.astype(np.float32), comps=3, active="normals")
    add(pd, "velocity", rng.normal(size=(n, 3)) * 1e3, comps=3, active="vectors")
    add(pd, "uv", rng.random(size=(n, 2)).astype(np.float32), comps=2, active="tcoords")
    add(pd, "tiny and huge", np.array([1e-300 * (i + 1) if i % 2 else 1e300 / (i + 1) for i in range(n)]))
    typed_arrays(pd, n, seed + 1)
    strings(pd, "point labels", n)
    add(cd, "cell id", np.arange(nc, dtype=np.int32), active="scalars")
    add(cd, "stress", rng.normal(size=(nc, 6)), comps=6, active="tensors")
    add(cd, "pressure", rng.normal(size=nc).astype(np.float32))
    typed_arrays(cd, nc, seed + 2)
    field_data(ds)


def poly_mesh():
    rng = np.random.default_rng(1)
    pd = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    pts.SetDataTypeToFloat()
    for p in rng.normal(size=(40, 3)) * 3.0:
        pts.InsertNextPoint(*p)
    pd.SetPoints(pts)

    def cells(lists):
        ca = vtk.vtkCellArray()
        for l in lists:
            ca.InsertNextCell(len(l), l)
        return ca

    # Set in an order other than VTK's (verts, lines, polys, strips) on purpose.
    pd.SetStrips(cells([[20, 21, 22, 23, 24], [25, 26, 27, 28]]))
    pd.SetPolys(cells([[0, 1, 2], [3, 4, 5, 6], [7, 8, 9, 10, 11], [12, 13, 14]]))
    pd.SetLines(cells([[30, 31], [32, 33, 34, 35]]))
    pd.SetVerts(cells([[36], [37, 38, 39]]))
    point_cell_data(pd, 10)
    return pd


def ug_mesh():
    ug = vtk.vtkUnstructuredGrid()
    pts = vtk.vtkPoints()
    pts.SetDataTypeToDouble()
    cube = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
    for k in range(3):
        for p in cube:
            pts.InsertNextPoint(p[0] + 2 * k + 0.1, p[1] * 1.5, p[2] - 0.25 * k)
    ug.SetPoints(pts)
    ug.InsertNextCell(vtk.VTK_HEXAHEDRON, 8, list(range(8)))
    ug.InsertNextCell(vtk.VTK_TETRA, 4, [8, 9, 10, 12])
    ug.InsertNextCell(vtk.VTK_TRIANGLE, 3, [13, 14, 15])
    ug.InsertNextCell(vtk.VTK_QUAD, 4, [8, 9, 13, 12])
    fa = vtk.vtkCellArray()
    for f in [[16, 19, 18, 17], [20, 21, 22, 23], [16, 17, 21, 20], [17, 18, 22, 21], [18, 19, 23, 22], [19, 16, 20, 23]]:
        fa.InsertNextCell(len(f), f)
    ug.InsertNextCell(vtk.VTK_POLYHEDRON, 8, list(range(16, 24)), fa)
    ug.InsertNextCell(vtk.VTK_WEDGE, 6, [0, 1, 2, 4, 5, 6])
    ug.InsertNextCell(vtk.VTK_PYRAMID, 5, [0, 1, 2, 3, 7])
    ug.InsertNextCell(vtk.VTK_LINE, 2, [1, 23])
    ug.InsertNextCell(vtk.VTK_VERTEX, 1, [5])
    ug.InsertNextCell(vtk.VTK_QUADRATIC_TRIANGLE, 6, [0, 1, 2, 3, 4, 5])
    fb = vtk.vtkCellArray()
    for f in [[8, 10, 9], [8, 9, 11], [9, 10, 11], [10, 8, 11]]:
        fb.InsertNextCell(len(f), f)
    ug.InsertNextCell(vtk.VTK_POLYHEDRON, 4, [8, 9, 10, 11], fb)
    point_cell_data(ug, 20)
    return ug


def image_mesh(rotated):
    img = vtk.vtkImageData()
    if rotated:
        img.SetExtent(1, 4, -2, 1, 3, 5)
        img.SetOrigin(0.1, -2.3, 7.77)
        img.SetSpacing(0.3, 1.7, 0.11)
        a, b = 0.3, 0.7
        rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
        rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
        img.SetDirectionMatrix(*(rz @ rx).flatten())
    else:
        img.SetExtent(-2, 3, 0, 4, 7, 7)  # a plane
        img.SetOrigin(-1.5, 0.25, 3.0)
        img.SetSpacing(0.1, 0.3, 1.0)
    point_cell_data(img, 30 if rotated else 40)
    return img


def rect_mesh():
    r = vtk.vtkRectilinearGrid()
    r.SetExtent(0, 3, 1, 3, -1, 0)
    r.SetXCoordinates(ns.numpy_to_vtk(np.array([0.0, 0.1, 0.5, 2.0]), deep=1))
    r.SetYCoordinates(ns.numpy_to_vtk(np.array([1.0, 1.5, 1.75], dtype=np.float32), deep=1))
    r.SetZCoordinates(ns.numpy_to_vtk(np.array([-3.0, 3.0]), deep=1))
    point_cell_data(r, 50)
    return r


def sgrid_mesh():
    s = vtk.vtkStructuredGrid()
    s.SetExtent(0, 4, 0, 3, 0, 1)
    pts = vtk.vtkPoints()
    for k in range(2):
        for j in range(4):
            for i in range(5):
                a = 0.4 * i
                pts.InsertNextPoint((1 + j) * math.cos(a), (1 + j) * math.sin(a), 0.5 * k + 0.01 * i * j)
    s.SetPoints(pts)
    point_cell_data(s, 60)
    return s


WRITERS = {
    "vtp": vtk.vtkXMLPolyDataWriter,
    "vtu": vtk.vtkXMLUnstructuredGridWriter,
    "vti": vtk.vtkXMLImageDataWriter,
    "vtr": vtk.vtkXMLRectilinearGridWriter,
    "vts": vtk.vtkXMLStructuredGridWriter,
}


def configure(w, mode, encode, comp, header, idtype):
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
    w.SetEncodeAppendedData(encode)
    {"none": w.SetCompressorTypeToNone, "zlib": w.SetCompressorTypeToZLib, "lz4": w.SetCompressorTypeToLZ4, "lzma": w.SetCompressorTypeToLZMA}[comp]()
    {"u32": w.SetHeaderTypeToUInt32, "u64": w.SetHeaderTypeToUInt64}[header]()
    {"i32": w.SetIdTypeToInt32, "i64": w.SetIdTypeToInt64}[idtype]()
    if comp != "none":
        w.SetBlockSize(1024)  # several blocks per array, the last one partial


def variants():
    yield ("ascii", 0, "none", "u32", "i64")
    for mode, encodes in (("binary", [0]), ("appended", [0, 1])):
        for enc in encodes:
            for comp in ("none", "zlib", "lz4", "lzma"):
                for header in ("u32", "u64"):
                    yield (mode, enc, comp, header, "i32" if header == "u32" else "i64")
    yield ("appended", 0, "none", "u32", "i64")
    yield ("binary", 0, "zlib", "u64", "i32")


def write(ds, ext, path, v):
    w = WRITERS[ext]()
    w.SetInputData(ds)
    w.SetFileName(path)
    configure(w, *v)
    if w.Write() != 1:
        raise RuntimeError(f"VTK could not write {path}")


# ----------------------------------------------------------------------------------------------
# Files VTK cannot write (big-endian, the pre-9.4 polyhedron layout): written by hand


def big_endian_files(outdir):
    pts = [0.0, 0.0, 0.0, 1.0, 0.0, 0.5, 0.0, 1.0, -0.25, 1.0, 1.0, 2.0]
    conn = [0, 1, 2, 1, 3, 2]
    offs = [3, 6]
    scal = [1, 65535, 7, 300]
    dbl = [math.pi, -1e-310, 2.5e300, -0.0]
    arrays = [
        ("Float32", "Points", 3, struct.pack(">12f", *pts), "points"),
        ("Int64", "connectivity", 1, struct.pack(">6q", *conn), "conn"),
        ("Int64", "offsets", 1, struct.pack(">2q", *offs), "offs"),
        ("UInt16", "level", 1, struct.pack(">4H", *scal), "pd"),
        ("Float64", "exact", 1, struct.pack(">4d", *dbl), "pd"),
    ]
    import base64
    import zlib

    def xml(body_for, header_type, compressor, appended=""):
        comp = f' compressor="{compressor}"' if compressor else ""
        pd = "".join(body_for(a) for a in arrays if a[4] == "pd")
        pt = "".join(body_for(a) for a in arrays if a[4] == "points")
        cs = "".join(body_for(a) for a in arrays if a[4] in ("conn", "offs"))
        return (
            f'<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="BigEndian" header_type="{header_type}"{comp}>\n'
            f'<PolyData>\n<Piece NumberOfPoints="4" NumberOfPolys="2">\n<PointData Scalars="level">\n{pd}</PointData>\n'
            f"<Points>\n{pt}</Points>\n<Polys>\n{cs}</Polys>\n</Piece>\n</PolyData>\n{appended}</VTKFile>\n"
        ).encode()

    # binary (base64) with a UInt32 header
    def inline(a):
        t, name, nc, data, _ = a
        head = struct.pack(">I", len(data))
        return f'<DataArray type="{t}" Name="{name}" NumberOfComponents="{nc}" format="binary">\n{base64.b64encode(head + data).decode()}\n</DataArray>\n'

    with open(os.path.join(outdir, "be_binary.vtp"), "wb") as f:
        f.write(xml(inline, "UInt32", None))

    # binary zlib: header [nblocks, blocksize, lastblocksize, csize...] in big-endian UInt32,
    # blocks of 8 bytes
    def inline_zlib(a):
        t, name, nc, data, _ = a
        bs = 8
        blocks = [data[i : i + bs] for i in range(0, len(data), bs)]
        comp = [zlib.compress(b) for b in blocks]
        last = len(blocks[-1]) if len(blocks[-1]) < bs else 0
        head = struct.pack(f">{3 + len(comp)}I", len(blocks), bs, last, *map(len, comp))
        return (
            f'<DataArray type="{t}" Name="{name}" NumberOfComponents="{nc}" format="binary">\n'
            f"{base64.b64encode(head).decode()}{base64.b64encode(b''.join(comp)).decode()}\n</DataArray>\n"
        )

    with open(os.path.join(outdir, "be_binary_zlib.vtp"), "wb") as f:
        f.write(xml(inline_zlib, "UInt32", "vtkZLibDataCompressor"))

    # appended raw with a UInt64 header
    blob = bytearray()
    offsets = {}
    for a in arrays:
        offsets[a[1]] = len(blob)
        blob += struct.pack(">Q", len(a[3])) + a[3]

    def app(a):
        t, name, nc, _, _ = a
        return f'<DataArray type="{t}" Name="{name}" NumberOfComponents="{nc}" format="appended" offset="{offsets[name]}"/>\n'

    tail = b'<AppendedData encoding="raw">\n_' + bytes(blob) + b"\n</AppendedData>\n"
    text = xml(app, "UInt64", None, appended="@@").replace(b"@@", tail)
    with open(os.path.join(outdir, "be_appended.vtp"), "wb") as f:
        f.write(text)


def old_polyhedron_file(outdir):
    """An ASCII .vtu in the layout VTK < 9.4 wrote: faces / faceoffsets (end offsets, -1)."""
    pts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1), (2, 0, 0), (2, 1, 0)]
    cells = [
        (vtk.VTK_TETRA, [0, 1, 3, 4], None),
        (vtk.VTK_POLYHEDRON, list(range(8)), [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]),
        (vtk.VTK_TRIANGLE, [1, 8, 9], None),
        (vtk.VTK_POLYHEDRON, [1, 8, 9, 2, 5], [[1, 8, 9, 2], [1, 8, 5], [8, 9, 5], [9, 2, 5], [2, 1, 5]]),
    ]
    conn, offs, types, faces, faceoffs = [], [], [], [], []
    for t, ids, fl in cells:
        conn += ids
        offs.append(len(conn))
        types.append(t)
        if fl is None:
            faceoffs.append(-1)
        else:
            faces.append(len(fl))
            for f in fl:
                faces += [len(f)] + f
            faceoffs.append(len(faces))
    j = lambda v: " ".join(map(str, v))
    text = f"""<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">
  <UnstructuredGrid>
    <Piece NumberOfPoints="{len(pts)}" NumberOfCells="{len(cells)}">
      <CellData Scalars="c">
        <DataArray type="Int32" Name="c" format="ascii">{j(range(len(cells)))}</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float32" NumberOfComponents="3" format="ascii">{j(c for p in pts for c in p)}</DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">{j(conn)}</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">{j(offs)}</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">{j(types)}</DataArray>
        <DataArray type="Int64" Name="faces" format="ascii">{j(faces)}</DataArray>
        <DataArray type="Int64" Name="faceoffsets" format="ascii">{j(faceoffs)}</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
"""
    with open(os.path.join(outdir, "old_polyhedra.vtu"), "w") as f:
        f.write(text)


# ----------------------------------------------------------------------------------------------
# Parallel and multiblock files


def parallel_files(outdir, manifest):
    wave = vtk.vtkRTAnalyticSource()
    wave.SetWholeExtent(-3, 3, -3, 3, -2, 2)
    tets = vtk.vtkDataSetTriangleFilter()
    tets.SetInputConnection(wave.GetOutputPort())
    sphere = vtk.vtkSphereSource()
    sphere.SetThetaResolution(12)
    sphere.SetPhiResolution(9)
    rect = vtk.vtkImageDataToPointSet()  # a StructuredGrid from the wavelet
    rect.SetInputConnection(wave.GetOutputPort())
    jobs = [
        ("pieces_ug", "pvtu", vtk.vtkXMLPUnstructuredGridWriter(), tets, 3, "vtu"),
        ("pieces_poly", "pvtp", vtk.vtkXMLPPolyDataWriter(), sphere, 2, "vtp"),
        ("pieces_image", "pvti", vtk.vtkXMLPImageDataWriter(), wave, 2, "vti"),
        ("pieces_sgrid", "pvts", vtk.vtkXMLPStructuredGridWriter(), rect, 2, "vts"),
    ]
    for base, ext, w, src, n, pext in jobs:
        path = os.path.join(outdir, f"{base}.{ext}")
        w.SetInputConnection(src.GetOutputPort())
        w.SetFileName(path)
        w.SetNumberOfPieces(n)
        w.SetStartPiece(0)
        w.SetEndPiece(n - 1)
        w.SetCompressorTypeToZLib()
        if w.Write() != 1:
            raise RuntimeError(f"VTK could not write {path}")
        pieces = [os.path.join(outdir, f"{base}_{i}.{pext}") for i in range(n)]
        for p in pieces:
            if not os.path.exists(p):
                raise RuntimeError(f"the parallel writer did not write {p}")
        dump_pieces(path, pieces, path + ".dump")
        manifest.append(os.path.basename(path))

    # A rectilinear grid in pieces: the parallel writer with an input that has several pieces
    # is awkward to set up, so the pieces are written by the serial writer and the summary by hand.
    r = rect_mesh()
    ext = r.GetExtent()
    parts = [(ext[0], 1, ext[2], ext[3], ext[4], ext[5]), (1, ext[1], ext[2], ext[3], ext[4], ext[5])]
    pieces = []
    for i, e in enumerate(parts):
        sub = vtk.vtkExtractRectilinearGrid()
        sub.SetInputData(r)
        sub.SetVOI(*e)
        sub.Update()
        p = os.path.join(outdir, f"pieces_rect_{i}.vtr")
        write(sub.GetOutput(), "vtr", p, ("appended", 0, "lz4", "u64", "i64"))
        pieces.append(p)
    summary = os.path.join(outdir, "pieces_rect.pvtr")
    with open(summary, "w") as f:
        f.write(
            '<?xml version="1.0"?>\n<VTKFile type="PRectilinearGrid" version="1.0">\n'
            f'  <PRectilinearGrid WholeExtent="{" ".join(map(str, ext))}" GhostLevel="0">\n'
            + "".join(f'    <Piece Extent="{" ".join(map(str, e))}" Source="{os.path.basename(p)}"/>\n' for e, p in zip(parts, pieces))
            + "  </PRectilinearGrid>\n</VTKFile>\n"
        )
    dump_pieces(summary, pieces, summary + ".dump")
    manifest.append(os.path.basename(summary))

    # MultiBlock: nested blocks, an empty block, names.
    mb = vtk.vtkMultiBlockDataSet()
    mb.SetBlock(0, poly_mesh())
    mb.GetMetaData(0).Set(vtk.vtkCompositeDataSet.NAME(), "surface")
    inner = vtk.vtkMultiBlockDataSet()
    inner.SetBlock(0, ug_mesh())
    inner.GetMetaData(0).Set(vtk.vtkCompositeDataSet.NAME(), "volume")
    inner.SetBlock(1, image_mesh(True))
    inner.GetMetaData(1).Set(vtk.vtkCompositeDataSet.NAME(), "image block")
    mb.SetBlock(1, inner)
    mb.GetMetaData(1).Set(vtk.vtkCompositeDataSet.NAME(), "group")
    mb.SetBlock(2, None)
    mb.SetBlock(3, rect_mesh())
    mb.GetMetaData(3).Set(vtk.vtkCompositeDataSet.NAME(), "grid")
    path = os.path.join(outdir, "blocks.vtm")
    w = vtk.vtkXMLMultiBlockDataWriter()
    w.SetInputData(mb)
    w.SetFileName(path)
    if w.Write() != 1:
        raise RuntimeError(f"VTK could not write {path}")
    dump_file(path, path + ".dump")
    manifest.append(os.path.basename(path))


def render_files(outdir):
    """A triangle mesh as .vtp (VTK XML) and .vtk (legacy), for the pixel comparison."""
    s = vtk.vtkSphereSource()
    s.SetThetaResolution(48)
    s.SetPhiResolution(32)
    s.SetRadius(8.0)
    s.Update()
    pd = vtk.vtkPolyData()
    pd.DeepCopy(s.GetOutput())
    n = pd.GetNumberOfPoints()
    pts = ns.vtk_to_numpy(pd.GetPoints().GetData())
    h = (3.5 + 2.4 * np.sin(pts[:, 0]) * np.cos(pts[:, 1] * 0.5)).astype(np.float32)  # within 1..6
    add(pd.GetPointData(), "hardyglobal", h, active="scalars")
    w = vtk.vtkXMLPolyDataWriter()
    w.SetInputData(pd)
    w.SetFileName(os.path.join(outdir, "render_sphere.vtp"))
    w.Write()
    lw = vtk.vtkPolyDataWriter()
    lw.SetInputData(pd)
    lw.SetFileName(os.path.join(outdir, "render_sphere.vtk"))
    lw.SetFileTypeToBinary()
    lw.Write()
    assert n > 0


def main(outdir):
    os.makedirs(outdir, exist_ok=True)
    manifest = []
    meshes = [
        ("poly", "vtp", poly_mesh()),
        ("ug", "vtu", ug_mesh()),
        ("image_rot", "vti", image_mesh(True)),
        ("image_plane", "vti", image_mesh(False)),
        ("rect", "vtr", rect_mesh()),
        ("sgrid", "vts", sgrid_mesh()),
    ]
    for base, ext, ds in meshes:
        for v in variants():
            mode, enc, comp, header, idt = v
            tag = mode if mode != "appended" else ("appended_b64" if enc else "appended_raw")
            name = f"{base}_{tag}_{comp}_{header}_{idt}.{ext}"
            path = os.path.join(outdir, name)
            write(ds, ext, path, v)
            dump_file(path, path + ".dump")
            manifest.append(name)
    big_endian_files(outdir)
    old_polyhedron_file(outdir)
    for name in ("be_binary.vtp", "be_binary_zlib.vtp", "be_appended.vtp", "old_polyhedra.vtu"):
        path = os.path.join(outdir, name)
        dump_file(path, path + ".dump")
        manifest.append(name)
    parallel_files(outdir, manifest)
    render_files(outdir)
    with open(os.path.join(outdir, "manifest.txt"), "w") as f:
        f.write("\n".join(manifest) + "\n")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--dump":
        dump_file(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 2:
        main(sys.argv[1])
    else:
        sys.exit(__doc__)
