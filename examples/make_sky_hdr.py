#!/usr/bin/env python3
"""Writes examples/sky.hdr: a 256 x 128 latitude-longitude Radiance HDR sky
(map_type 1: longitude from +x towards +z, the top row straight up) with a blue
gradient, a brown ground and a small sun of radiance ~230, for the HDR
environment example. Standard library only:  python3 examples/make_sky_hdr.py"""
import math
import os

W, H = 256, 128
SUN = (0.45, 0.62, -0.64)  # towards the sun, POV-Ray's axes (y up)
SUN_RADIUS = math.radians(4.0)


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes(4)
    f, e = math.frexp(m)
    s = f * 256.0 / m
    return bytes([int(r * s), int(g * s), int(b * s), e + 128])


def radiance(d):
    n = math.sqrt(sum(c * c for c in SUN))
    sun = [c / n for c in SUN]
    if sum(a * b for a, b in zip(d, sun)) > math.cos(SUN_RADIUS):
        return (240.0, 228.0, 195.0)
    if d[1] < 0.0:
        return (0.16, 0.13, 0.10)
    t = d[1]
    return (0.35 + 0.25 * (1 - t), 0.5 + 0.2 * (1 - t), 0.95)


def main():
    out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (H, W))
    for y in range(H):
        lat = math.pi / 2 - math.pi * (y + 0.5) / H
        for x in range(W):
            lon = 2 * math.pi * (x + 0.5) / W
            d = (math.cos(lat) * math.cos(lon), math.sin(lat), math.cos(lat) * math.sin(lon))
            out += rgbe(*radiance(d))
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sky.hdr")
    with open(path, "wb") as f:
        f.write(out)


if __name__ == "__main__":
    main()
