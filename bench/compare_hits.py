#!/usr/bin/env python3
"""Compare luz's and Embree's per-ray answers on the shared bench files, and
settle each disagreement in double precision.

Usage: bench/compare_hits.py MESH.obj RAYS.rays LUZ.dump EMBREE.dump

The dumps are little-endian {float32 t (inf: miss), uint32 triangle (0xffffffff:
miss)} per ray: `LUZ_BENCH_DUMP=FILE luz bench accel ...` and
`embree_files_bench --dump FILE ...` write them.

For every ray where the two differ, the triangle each one reports is
re-intersected in float64 (the ray's float32 origin and direction, the mesh's
float32 vertices): the distance of the hit point inside its triangle, against
a few float32 ulps of the coordinates, says whether the disagreement is a
shared edge (same t), a ray within float32 rounding of an edge (both answers
defensible), or a leak (one tracer missed a triangle the ray clearly hits, and
reported a farther one or nothing). Needs numpy.
"""

import sys

import numpy as np


def read_obj(path):
    verts, tris = [], []
    with open(path, "rb") as f:
        for line in f:
            if line.startswith(b"v "):
                verts.append([np.float32(x) for x in line.split()[1:4]])
            elif line.startswith(b"f "):
                idx = []
                for e in line.split()[1:]:
                    i = int(e.split(b"/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(idx) - 1):
                    tris.append((idx[0], idx[k], idx[k + 1]))
    return np.array(verts, dtype=np.float32), np.array(tris, dtype=np.int64)


def hit64(o, d, p0, p1, p2):
    """(t, signed distance of the hit point inside the triangle) in float64:
    the distance to the nearest edge line, negative when outside."""
    e1, e2 = p1 - p0, p2 - p0
    n = np.cross(e1, e2)
    den = n @ d
    two_area = np.sqrt(n @ n)
    if den == 0.0 or two_area == 0.0:
        return np.inf, -np.inf
    t = (n @ (p0 - o)) / den
    x = o + t * d
    dist = np.inf
    for a, b in ((p1, p2), (p2, p0), (p0, p1)):
        signed_area2 = np.cross(b - x, a - x) @ n / two_area  # twice the sub-area, signed
        dist = min(dist, -signed_area2 / np.sqrt((b - a) @ (b - a)))
    return t, dist


def main():
    mesh, rays_path, luz_path, emb_path = sys.argv[1:5]
    verts, tris = read_obj(mesh)
    rays = np.fromfile(rays_path, dtype="<f4").reshape(-1, 6)
    dt = np.dtype([("t", "<f4"), ("tri", "<u4")])
    luz = np.fromfile(luz_path, dtype=dt)
    emb = np.fromfile(emb_path, dtype=dt)
    assert len(luz) == len(emb) == len(rays)
    differ = np.nonzero(luz["tri"] != emb["tri"])[0]
    print(f"{len(rays)} rays; luz hits {np.sum(luz['tri'] != 0xFFFFFFFF)}, "
          f"embree hits {np.sum(emb['tri'] != 0xFFFFFFFF)}; {len(differ)} rays differ")
    verdict = {"same distance (shared edge)": 0, "within float32 rounding of an edge": 0,
               "luz leaked": 0, "embree leaked": 0}
    for i in differ:
        o = rays[i, :3].astype(np.float64)
        d = rays[i, 3:].astype(np.float64)
        rows = []
        for who, r in (("luz", luz[i]), ("embree", emb[i])):
            if r["tri"] == 0xFFFFFFFF:
                rows.append((who, None, np.inf, None, 0.0))
                continue
            p = verts[tris[r["tri"]]].astype(np.float64)
            t, dist = hit64(o, d, *p)
            # float32 resolution at this triangle: a few ulps of its coordinates.
            tol = 4.0 * np.abs(p).max() * 2.0**-23
            rows.append((who, int(r["tri"]), t, dist, tol))
        (wa, ta, xa, da, tola), (wb, tb, xb, db, tolb) = rows
        if ta is not None and tb is not None and abs(xa - xb) <= 1e-6 * abs(xa):
            kind = "same distance (shared edge)"
        else:
            # The nearer report: is its hit point clearly inside its triangle?
            near = min((r for r in rows if r[1] is not None), key=lambda r: r[2])
            far = [r for r in rows if r is not near][0]
            if near[3] > near[4]:
                kind = f"{far[0]} leaked"
            else:
                kind = "within float32 rounding of an edge"
        verdict[kind] += 1
        desc = "; ".join(
            f"{who}: " + ("miss" if tri is None else f"tri {tri} t={t:.9g} inside by {dist:.2e} (f32 tol {tol:.1e})")
            for who, tri, t, dist, tol in rows
        )
        print(f"  ray {i}: {desc} -> {kind}")
    print("; ".join(f"{k}: {v}" for k, v in verdict.items()))


if __name__ == "__main__":
    main()
