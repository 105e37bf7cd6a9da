"""meshshot.render against PyVista's off-screen screenshot of the same mesh (BENCHMARKS.md, Python)."""
import time, sys
import numpy as np, pyvista as pv
import meshshot
pv.OFF_SCREEN = True
for res in (50, 158, 500):
    # a sphere with about 2*res*res... use pyvista Sphere resolution to get ~10k, 100k, 1M triangles
    m = pv.Sphere(theta_resolution=2*res, phi_resolution=res).triangulate()
    m["s"] = m.points[:, 2]
    n = m.n_cells
    p = pv.Plotter(off_screen=True, window_size=(1000, 1000))
    p.add_mesh(m, scalars="s")
    p.screenshot()  # first frame: context
    t = time.perf_counter(); reps = 5
    for _ in range(reps):
        p.render(); img = p.screenshot(return_img=True)
    tpv = (time.perf_counter() - t) / reps
    mm = meshshot.as_mesh(m) if hasattr(meshshot, "as_mesh") else m
    meshshot.render(mm, size=(1000, 1000), color_by="s")
    t = time.perf_counter()
    for _ in range(reps):
        meshshot.render(mm, size=(1000, 1000), color_by="s")
    tms = (time.perf_counter() - t) / reps
    t = time.perf_counter()
    for _ in range(reps):
        meshshot.render(m, size=(1000, 1000), color_by="s")
    tms2 = (time.perf_counter() - t) / reps
    print(f"{n} triangles: pyvista screenshot {tpv*1e3:.1f} ms, meshshot.render(Mesh) {tms*1e3:.1f} ms, meshshot.render(pyvista) {tms2*1e3:.1f} ms, ratio {tpv/tms:.1f}x / {tpv/tms2:.1f}x")
    p.close()
