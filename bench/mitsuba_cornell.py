#!/usr/bin/env python3
"""Render Mitsuba 3's built-in Cornell box (the scene ../shared/scenes/cornell_box.pov
reproduces) with a given variant, spp and thread count, and print the wall time.
Usage: mitsuba_cornell.py VARIANT SPP THREADS OUT.exr"""
import sys
import time

import mitsuba as mi

variant, spp, threads, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
mi.set_variant(variant)
mi.set_log_level(mi.LogLevel.Warn)
try:
    mi.set_thread_count(threads)
except AttributeError:
    import drjit as dr
    dr.set_thread_count(threads)
d = mi.cornell_box()
d["integrator"]["max_depth"] = 8
d["sensor"]["sampler"]["sample_count"] = spp
scene = mi.load_dict(d)
# Warm-up (LLVM variants compile their kernels on the first render).
mi.render(scene, spp=1)
t = time.perf_counter()
img = mi.render(scene, spp=spp, seed=1)
mi.Bitmap(img).write(out)
print(f"{variant} {spp} spp on {threads} threads: {time.perf_counter() - t:.3f} s")
