#!/usr/bin/env python3
"""luz against POV-Ray 3.7 for speed: render a list of scenes with luz and with `povray`
in the same run, interleaved (luz, POV-Ray, luz, POV-Ray, ...), best of N wall times each,
both with antialiasing 0.3 on the same number of threads, check that the two images agree
(mean LDR FLIP), and write the times and their ratio into BENCH.md, with a perf profile
summary (luz's hottest functions) for every scene where luz takes more than 0.5x POV-Ray's
time.

Usage (from the repository root, after `cargo build --release`):
    bench/speed.py [--set issue|corpus|language] [--reps 3] [--threads 2] [--out BENCH.md]
                   [--no-profile] [SCENE_SUBSTRING...]

Sets:
  issue   the speed issue's scenes: POV-Ray's advanced/benchmark/benchmark.pov at
          200 x 150, the others at 400 x 300 (chess2, Tango, woodbox, wineglass,
          glasses/glass, lamppost, teapot4, arealit3, focalblur, ../shared whitted.pov)
  corpus  every POV-Ray sample scene that COMPAT.md lists as a match, at 640 x 480
  language  the language issue's speed scenes at 640 x 480 without antialiasing: every
          sample scene with an isosurface (but benchmark.pov and balcony.pov, which take
          POV-Ray minutes, and optics.pov, whose time is its photons) and the scenes
          with the most `text` objects

Needs povray (Debian povray, povray-includes, povray-examples), the Python packages
flip-evaluator, numpy and pillow, and perf (Debian linux-perf) for the profiles.
"""
import argparse
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image
import flip_evaluator as flip

ROOT = Path(__file__).resolve().parent.parent
SCENES = Path("/usr/share/povray-3.7/scenes")
INCLUDE = "/usr/share/povray-3.7/include"
AGREE = 0.05
SLOW = 0.5

ISSUE_SET = [
    ("advanced/benchmark/benchmark.pov", 200, 150),
    ("advanced/chess2.pov", 400, 300),
    ("bsp/Tango.pov", 400, 300),
    ("advanced/woodbox.pov", 400, 300),
    ("advanced/wineglass.pov", 400, 300),
    ("incdemo/glasses/glass.pov", 400, 300),
    ("advanced/lamppost.pov", 400, 300),
    ("advanced/teapot/teapot4.pov", 400, 300),
    ("lights/arealit3.pov", 400, 300),
    ("camera/focalblur.pov", 400, 300),
    ("shared:whitted.pov", 400, 300),
]

LANGUAGE_SET = [(n, 640, 480) for n in [
    # isosurfaces
    "objects/isosurfaces.pov", "advanced/isocacti.pov", "advanced/landscape.pov",
    "advanced/abyss.pov", "advanced/biscuit.pov", "advanced/blocks/stackergold.pov",
    "incdemo/i_internal.pov", "language/trace2.pov", "portfolio/allobjects.pov",
    "portfolio/allpat1iso.pov", "portfolio/allpat2iso.pov", "textures/patterns/crackle2.pov",
    "textures/patterns/crackle3.pov", "textures/patterns/crackle_form.pov",
    # text
    "objects/ttf1.pov", "incdemo/circletext.pov", "advanced/float5.pov",
    "language/macros/macro4.pov", "animations/float4/float4.pov", "lights/circular.pov",
    "lights/orient.pov", "language/arrays/array3.pov",
]]


def scene_path(name):
    if name.startswith("shared:"):
        return ROOT.parent / "shared" / "scenes" / name.split(":", 1)[1]
    return SCENES / name


def load(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float32) / 255.0


def timed(cmd, cwd, timeout):
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                           errors="replace")
        ok = p.returncode == 0
        log = p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        ok, log = False, "timeout"
    return ok, time.monotonic() - t0, log


def luz_cmd(args, scene, w, h, out):
    aa = ["--antialias", "0.3"] if args.aa else []
    return [str(args.luz), "render", scene.name, "--width", str(w), "--height", str(h)] + aa + [
            "--threads", str(args.threads), "--include-path", INCLUDE,
            "--output", str(out), "--quiet"]


def pov_cmd(args, scene, w, h, out):
    return ["povray", f"+I{scene.name}", f"+O{out}", f"+W{w}", f"+H{h}", "+A0.3" if args.aa else "-A", "+FN",
            "-D", "-V", f"+WT{args.threads}", f"+L{INCLUDE}"]


def profile(args, scene, w, h, tmp):
    """luz's hottest functions on `scene` (self time, perf's sampling), as text."""
    if shutil.which("perf") is None:
        return "perf is not installed"
    data = tmp / "perf.data"
    cmd = ["perf", "record", "-F", "499", "-o", str(data), "--"] + luz_cmd(
        args, scene, w, h, tmp / "profile.png")
    p = subprocess.run(cmd, cwd=scene.parent, capture_output=True, text=True, errors="replace",
                       timeout=args.timeout * 2)
    if p.returncode != 0:
        return "perf record failed"
    rep = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--stdio",
                          "--percent-limit", "3"], capture_output=True, text=True,
                         errors="replace").stdout
    top = []
    for line in rep.splitlines():
        m = re.match(r"\s+([0-9.]+)%\s+\S+\s+\S+\s+\[\.\]\s+(.*)", line)
        if m:
            name = m.group(2).strip()
            # The function's own name without its module path and generics.
            name = re.sub(r"<[^<>]*>", "", re.sub(r"<[^<>]*>", "", name))
            parts = [p for p in name.split("::") if p.strip()]
            top.append(f"{float(m.group(1)):.0f} % `{'::'.join(parts[-2:]) or name}`")
        if len(top) == 5:
            break
    return ", ".join(top) if top else "no samples"


def corpus_scenes():
    compat = ROOT / "COMPAT.md"
    out = []
    for line in compat.read_text().splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 3 and cells[2] == "match":
            out.append((cells[1] + ".pov", 640, 480))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--set", choices=["issue", "corpus", "language"], default="issue")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--timeout", type=int, default=600)
    ap.add_argument("--out", type=Path, default=None,
                    help="default: BENCH.md, BENCH-language.md for --set language")
    ap.add_argument("--luz", type=Path, default=ROOT / "target" / "release" / "luz")
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("only", nargs="*")
    args = ap.parse_args()
    args.aa = args.set != "language"
    if args.out is None:
        args.out = ROOT / ("BENCH-language.md" if args.set == "language" else "BENCH.md")
    args.luz = args.luz.resolve()
    if not args.luz.exists():
        sys.exit(f"{args.luz} is missing: run cargo build --release first")
    if shutil.which("povray") is None:
        sys.exit("povray is not installed (apt-get install povray povray-includes povray-examples)")
    scenes = {"issue": ISSUE_SET, "language": LANGUAGE_SET}.get(args.set) or corpus_scenes()
    if args.only:
        scenes = [s for s in scenes if any(o in s[0] for o in args.only)]
    tmp = Path(tempfile.mkdtemp())
    rows = []
    for name, w, h in scenes:
        scene = scene_path(name)
        luz_png, pov_png = tmp / "luz.png", tmp / "pov.png"
        best_l = best_p = None
        ok = True
        err = ""
        for _ in range(args.reps):
            okl, tl, logl = timed(luz_cmd(args, scene, w, h, luz_png), scene.parent, args.timeout)
            okp, tp, logp = timed(pov_cmd(args, scene, w, h, pov_png), scene.parent, args.timeout)
            if not (okl and okp):
                ok = False
                err = "luz: " + logl.strip()[-120:] if not okl else "povray: " + logp.strip()[-120:]
                break
            best_l = tl if best_l is None else min(best_l, tl)
            best_p = tp if best_p is None else min(best_p, tp)
        if not ok:
            rows.append(dict(scene=name, size=f"{w}×{h}", error=err.replace("\n", " ")))
            print(f"{name}: failed: {err}", flush=True)
            continue
        a, b = load(pov_png), load(luz_png)
        f = float(flip.evaluate(a, b, "LDR")[1]) if a.shape == b.shape else float("nan")
        ratio = best_l / best_p
        prof = ""
        if ratio > SLOW and not args.no_profile:
            prof = profile(args, scene, w, h, tmp)
        rows.append(dict(scene=name, size=f"{w}×{h}", luz=best_l, pov=best_p, ratio=ratio,
                         flip=f, profile=prof))
        print(f"{name} {w}x{h}: luz {best_l:.2f} s, POV-Ray {best_p:.2f} s, ratio {ratio:.3f}, "
              f"FLIP {f:.3f} {prof}", flush=True)
    done = [r for r in rows if "ratio" in r]
    tl = sum(r["luz"] for r in done)
    tp = sum(r["pov"] for r in done)
    slow = [r for r in done if r["ratio"] > SLOW]
    agree = [r for r in done if r["flip"] <= AGREE]
    cpu = "unknown CPU"
    try:
        m = re.search(r"model name\s*:\s*(.*)", Path("/proc/cpuinfo").read_text())
        cpu = m.group(1).strip() if m else cpu
    except OSError:
        pass
    cmd = "python3 bench/speed.py --set " + args.set + (" " + " ".join(args.only) if args.only else "")
    lines = [
        "# Speed against POV-Ray 3.7",
        "",
        f"Written by `{cmd}` on {time.strftime('%Y-%m-%d')}: {cpu}, {os.cpu_count()} cores, "
        f"{platform.system()}. Each scene rendered by luz and by POV-Ray 3.7 in turn, "
        f"{args.reps} times each, {'with antialiasing 0.3' if args.aa else 'without antialiasing'} "
        f"on {args.threads} threads, the scene's "
        "folder as the working directory; the best wall time of each (parse, photons and "
        f"radiosity included). *agrees*: mean LDR FLIP between the two images ≤ {AGREE}. "
        f"*profile*: luz's hottest functions (perf, self time) where luz takes over {SLOW}× "
        "POV-Ray's time.",
        "",
        f"- scenes timed: **{len(done)}** of {len(rows)}; images agree on **{len(agree)}**",
        f"- total: luz **{tl:.2f} s**, POV-Ray **{tp:.2f} s**: **{tl / max(tp, 1e-9):.3f}×**",
        f"- scenes above {SLOW}×: **{len(slow)}**"
        + (f"; the slowest {max(r['ratio'] for r in done):.2f}×" if done else ""),
        "",
        "| scene | size | luz s | POV-Ray s | ratio | FLIP | agrees | profile |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['scene']} | {r['size']} | | | | | | failed: {r['error'].replace('|', '/')} |")
            continue
        lines.append(f"| {r['scene']} | {r['size']} | {r['luz']:.2f} | {r['pov']:.2f} | "
                     f"{r['ratio']:.3f} | {r['flip']:.3f} | {'yes' if r['flip'] <= AGREE else 'no'} | "
                     f"{r['profile']} |")
    args.out.write_text("\n".join(lines) + "\n")
    print(f"total luz {tl:.2f} s, POV-Ray {tp:.2f} s ({tl / max(tp, 1e-9):.3f}x); "
          f"{len(slow)} above {SLOW}x; wrote {args.out}")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
