"""The GIL is released while meshshot renders: other Python threads run meanwhile, and renders
in several threads at once give the same bytes as one at a time."""

import threading
import time

import numpy as np

import meshshot


def test_other_threads_run_while_rendering():
    mesh = meshshot.demo_mesh(64)
    meshshot.render(mesh, size=(64, 64))  # warm up
    # A render long enough for the check to mean something, however fast the machine: the side
    # grows until one render alone takes 0.1 s (at most 8000 px).
    side = 1600
    while True:
        t0 = time.perf_counter()
        meshshot.render(mesh, size=(side, side), threads=1)
        alone = time.perf_counter() - t0
        if alone > 0.1 or side >= 8000:
            break
        side = min(8000, side * 2)
    done = threading.Event()
    stamps = []

    def work():
        meshshot.render(mesh, size=(side, side), threads=1)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    start = time.perf_counter()
    while not done.is_set():
        stamps.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    took = time.perf_counter() - start
    gaps = np.diff([start] + stamps)
    # Holding the GIL through the render would stall this loop for the whole render; released,
    # it ticks all along (allowing for a loaded machine's scheduling).
    assert alone > 0.05, f"the render is too quick ({alone:.3f} s) for this check to mean anything"
    assert len(stamps) > 10, f"{len(stamps)} ticks in {took:.3f} s"
    assert gaps.max() < 0.5 * took, f"the longest stall was {gaps.max():.3f} s of {took:.3f} s"


def test_concurrent_renders_give_the_same_bytes():
    mesh = meshshot.demo_mesh(32)
    cameras = ["orbit:0/1000", "orbit:300/1000", "orbit:600/1000", "orbit:900/1000"]
    alone = [meshshot.render(mesh, size=(200, 150), camera=c) for c in cameras]
    results = [None] * len(cameras)

    def work(i):
        results[i] = meshshot.render(mesh, size=(200, 150), camera=cameras[i], threads=2)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(cameras))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, results):
        np.testing.assert_array_equal(a, b)
