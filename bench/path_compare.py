#!/usr/bin/env python3
"""luz's path tracer against Mitsuba 3 on the Cornell box, in one run, on the same
machine: wall time per sample count and HDR-FLIP against Mitsuba's 8192-spp
reference, then the time each needs to reach the HDR-FLIP that Mitsuba's
llvm_ad_rgb reaches at the largest sample count (interpolated in log time).

Usage (from the repository root, after `cargo build --release`):
    python3 bench/path_compare.py [--threads 2] [--spp 64,256,1024] [--variants llvm_ad_rgb,scalar_rgb]
Needs PyPI `mitsuba` and `flip-evaluator`; `llvm_ad_rgb` needs Debian's `libllvm19`.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import flip_evaluator as flip
import mitsuba as mi
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
shared = os.path.join(os.path.dirname(repo), "shared")
scene = os.path.join(shared, "scenes", "cornell_box.pov")
reference = os.path.join(shared, "reference", "cornell_box.mitsuba.8192spp.exr")


def load(path):
    mi.set_variant("scalar_rgb")
    return np.array(mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32), dtype=np.float32)


def luz(spp, threads, out):
    t = time.perf_counter()
    subprocess.run([os.path.join(repo, "target", "release", "luz"), "render", scene, "--method", "path",
                    "--spp", str(spp), "--max-depth", "8", "--width", "256", "--height", "256",
                    "--threads", str(threads), "--output", out, "--quiet"], check=True)
    return time.perf_counter() - t


def mitsuba(variant, spp, threads, out):
    # Each render in a process of its own: variants cannot be mixed in one process.
    r = subprocess.run([sys.executable, os.path.join(here, "mitsuba_cornell.py"), variant, str(spp),
                        str(threads), out], check=True, capture_output=True, text=True)
    return float(r.stdout.split(":")[-1].split()[0])


def time_to(target, points):
    """Interpolated time at which FLIP falls to `target`, from (time, flip) points."""
    points = sorted(points)
    for (t0, f0), (t1, f1) in zip(points, points[1:]):
        if f0 >= target >= f1 and f0 != f1:
            a = (f0 - target) / (f0 - f1)
            return math.exp(math.log(t0) + a * (math.log(t1) - math.log(t0)))
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--spp", default="64,256,1024")
    ap.add_argument("--variants", default="llvm_ad_rgb,scalar_rgb")
    ap.add_argument("--extend", type=int, default=0,
                    help="after the table, render at this many spp each renderer that has not "
                         "reached llvm_ad_rgb's HDR-FLIP, so its time to it can be interpolated")
    a = ap.parse_args()
    ref = load(reference)
    spps = [int(s) for s in a.spp.split(",")]
    results = {}
    tmp = tempfile.mkdtemp()
    def run(who, spp):
        out = os.path.join(tmp, f"{who}_{spp}.exr")
        secs = luz(spp, a.threads, out) if who == "luz" else mitsuba(who, spp, a.threads, out)
        img = load(out)
        _, f, _ = flip.evaluate(ref, img, "HDR")
        rel = img.reshape(-1, 3).mean(0) / ref.reshape(-1, 3).mean(0) - 1
        results.setdefault(who, []).append((secs, float(f)))
        print(f"{who:12s} {spp:5d} spp: {secs:7.2f} s  HDR-FLIP {f:.4f}  means "
              + " ".join(f"{100 * r:+.2f}%" for r in rel), flush=True)
    for spp in spps:
        for who in ["luz"] + a.variants.split(","):
            run(who, spp)
    target = results["llvm_ad_rgb"][-1][1] if "llvm_ad_rgb" in results else None
    walls = {who: pts[-1][0] for who, pts in results.items()}
    if target is not None and a.extend:
        for who in list(results):
            if min(f for _, f in results[who]) > target:
                run(who, a.extend)
    print()
    for who, pts in results.items():
        wall = walls[who]
        line = f"{who:12s} wall at {spps[-1]} spp {wall:7.2f} s"
        if "luz" in results and who != "luz":
            line += f"  (luz takes {walls['luz'] / wall:.2f}x its time)"
        if target is not None:
            t = time_to(target, pts)
            line += f"; time to HDR-FLIP {target:.4f}: " + (f"{t:.2f} s" if t else "not reached")
        print(line)


main()
