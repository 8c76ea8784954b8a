#!/usr/bin/env python3
"""--method photon against --method path on examples/cornell_glass.pov: the photon
method's error falls as the photons grow. Renders the path tracer once at many samples
(the reference), then the photon method at each photon count, and reports the relative
RMSE of 8 x 8-pixel block means (block means keep the comparison about bias, not the
per-pixel noise of either render), the image mean's difference and the wall time.
Writes the figures as a table and, with --svg FILE, as a plot (no plotting library
needed).

Usage (from the repository root, after `cargo build --release`):
    python3 bench/photon_converge.py [--size 128] [--ref-spp 4096] [--spp 256]
        [--photons 25000,100000,400000,1600000] [--svg docs/images/photon_convergence.svg]
Needs PyPI `mitsuba` (to read EXR files) and numpy.
"""
import argparse
import math
import os
import subprocess
import tempfile
import time

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
scene = os.path.join(repo, "examples", "cornell_glass.pov")
luz = os.path.join(repo, "target", "release", "luz")


def load(path):
    b = mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32)
    return np.array(b, dtype=np.float64)


def render(out, size, args):
    t = time.time()
    subprocess.run([luz, "render", scene, "--width", str(size), "--height", str(size),
                    "--output", out, "--quiet"] + args, check=True)
    return time.time() - t


def blocks(img, s=8):
    h, w, _ = img.shape
    return img[: h // s * s, : w // s * s].reshape(h // s, s, w // s, s, 3).mean((1, 3))


def svg_plot(rows, path):
    """Relative block RMSE against photons, log-log, with the time of each."""
    W, H, L, R, T, B = 520, 320, 70, 20, 30, 50
    xs = [math.log10(r[0]) for r in rows]
    ys = [math.log10(r[1]) for r in rows]
    x0, x1 = math.floor(min(xs)), math.ceil(max(xs))
    y0, y1 = math.floor(min(ys) * 2) / 2, math.ceil(max(ys) * 2) / 2
    if y1 - y0 < 0.5:
        y1 = y0 + 0.5
    px = lambda x: L + (x - x0) / (x1 - x0) * (W - L - R)
    py = lambda y: T + (y1 - y) / (y1 - y0) * (H - T - B)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    for e in range(x0, x1 + 1):
        out.append(f'<line x1="{px(e):.1f}" y1="{T}" x2="{px(e):.1f}" y2="{H - B}" stroke="#ddd"/>')
        out.append(f'<text x="{px(e):.1f}" y="{H - B + 16}" text-anchor="middle">10<tspan dy="-5" font-size="9">{e}</tspan></text>')
    y = y0
    while y <= y1 + 1e-9:
        out.append(f'<line x1="{L}" y1="{py(y):.1f}" x2="{W - R}" y2="{py(y):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{L - 6}" y="{py(y) + 4:.1f}" text-anchor="end">{100 * 10 ** y:.2g} %</text>')
        y += 0.5
    pts = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(xs, ys))
    out.append(f'<polyline points="{pts}" fill="none" stroke="#1f5fbf" stroke-width="2"/>')
    for (n, err, _, secs), x, y in zip(rows, xs, ys):
        out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="4" fill="#1f5fbf"/>')
        out.append(f'<text x="{px(x) + 6:.1f}" y="{py(y) - 8:.1f}">{secs:.1f} s</text>')
    out.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">photons traced</text>')
    out.append(f'<text x="16" y="{(T + H - B) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 16 {(T + H - B) / 2})">error against the path tracer</text>')
    out.append('</svg>')
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--photons", default="25000,100000,400000,1600000")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--svg")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    ref_path = os.path.join(tmp, "path.exr")
    t_ref = render(ref_path, a.size, ["--method", "path", "--spp", str(a.ref_spp), "--threads", a.threads])
    ref = load(ref_path)
    rb = blocks(ref)
    print(f"reference: --method path --spp {a.ref_spp}, {a.size} x {a.size}, {t_ref:.1f} s")
    print("| photons | block RMSE | image mean | wall (s) |")
    print("|---|---|---|---|")
    rows = []
    for n in [int(x) for x in a.photons.split(",")]:
        out = os.path.join(tmp, f"photon{n}.exr")
        secs = render(out, a.size, ["--method", "photon", "--photons", str(n), "--spp", str(a.spp),
                                    "--threads", a.threads])
        img = load(out)
        b = blocks(img)
        err = math.sqrt(((b - rb) ** 2).mean()) / rb.mean()
        mean = img.mean() / ref.mean() - 1.0
        rows.append((n, err, mean, secs))
        print(f"| {n:,} | {100 * err:.2f} % | {100 * mean:+.2f} % | {secs:.1f} |")
    if a.svg:
        svg_plot(rows, a.svg)
        print(f"wrote {a.svg}")


if __name__ == "__main__":
    main()
