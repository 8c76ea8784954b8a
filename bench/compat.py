#!/usr/bin/env python3
"""POV-Ray compatibility report: render POV-Ray 3.7's sample scenes with luz and with
`povray` at 320 x 240 without antialiasing (each scene's own folder as the working
directory), compare them by mean LDR FLIP, and write COMPAT.md.

Usage:
    bench/compat.py [--jobs N] [--timeout S] [--cache DIR] [--out COMPAT.md] [SCENE_SUBSTRING...]

POV-Ray's images are cached under --cache (they only change when POV-Ray does); luz's are
rendered every run. With SCENE_SUBSTRING arguments only the matching scenes are rendered again,
and the report is written from those results merged with the cached results of the others.

Needs: povray, povray-includes, povray-examples, fonts-povray (Debian), the Python packages
flip-evaluator, numpy and pillow, and a release build of luz (cargo build --release).
"""
import argparse
import concurrent.futures as cf
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image
import flip_evaluator as flip

ROOT = Path(__file__).resolve().parent.parent
MATCH = 0.05


def load(path):
    img = Image.open(path).convert("RGB")
    return np.asarray(img, dtype=np.float32) / 255.0


def run(cmd, cwd, timeout):
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                           errors="replace")
        return p.returncode, p.stdout + p.stderr, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", time.monotonic() - t0


def povray(scene, out, args):
    cmd = ["povray", f"+I{scene.name}", f"+O{out}", "+W320", "+H240", "-A", "+FN", "-D",
           "-V", "+WT1", f"+L{args.include}"]
    rc, log, secs = run(cmd, scene.parent, args.timeout)
    ok = rc == 0 and out.exists()
    return {"pov_ok": ok, "pov_secs": round(secs, 3),
            "pov_error": None if ok else ("timeout" if rc == "timeout" else last_error(log))}


def last_error(log):
    lines = [l.strip() for l in log.splitlines() if l.strip()]
    for l in lines:
        if "error" in l.lower():
            return l[:160]
    return lines[-1][:160] if lines else "no output"


def luz(scene, out, args):
    cmd = [str(args.luz), "render", scene.name, "--width", "320", "--height", "240",
           "--output", str(out), "--threads", "1", "--include-path", args.include]
    rc, log, secs = run(cmd, scene.parent, args.timeout)
    warnings = []
    for l in log.splitlines():
        m = re.search(r"warning: (.*)", l)
        if m:
            w = re.sub(r" \(\d+ times in all\)", "", m.group(1)).strip()
            if w not in warnings:
                warnings.append(w)
    if rc == 0 and out.exists():
        return {"luz_ok": True, "luz_secs": round(secs, 3), "warnings": warnings[:3]}
    if rc == "timeout":
        why = f"timeout ({args.timeout} s)"
    elif "panicked" in log:
        why = "panic: " + next(l for l in log.splitlines() if "panicked" in l)[:160]
    else:
        m = re.search(r"error: (.*)", log)
        why = m.group(1)[:160] if m else f"exit {rc}"
    return {"luz_ok": False, "luz_secs": round(secs, 3), "luz_error": why, "warnings": warnings[:3]}


def one(scene, args):
    rel = scene.relative_to(args.scenes).with_suffix("")
    key = str(rel).replace("/", "__")
    pov_png = args.cache / "povray" / f"{key}.png"
    pov_meta = args.cache / "povray" / f"{key}.json"
    if pov_meta.exists():
        res = json.loads(pov_meta.read_text())
    else:
        pov_png.parent.mkdir(parents=True, exist_ok=True)
        res = povray(scene, pov_png, args)
        pov_meta.write_text(json.dumps(res))
    res = dict(res, scene=str(rel))
    luz_png = args.cache / "luz" / f"{key}.png"
    luz_png.parent.mkdir(parents=True, exist_ok=True)
    if luz_png.exists():
        luz_png.unlink()
    res.update(luz(scene, luz_png, args))
    if res["pov_ok"] and res["luz_ok"]:
        a, b = load(pov_png), load(luz_png)
        if a.shape == b.shape:
            _, mean, _ = flip.evaluate(a, b, "LDR")
            res["flip"] = round(float(mean), 4)
        else:
            res["flip"] = None
            res["luz_error"] = f"image size {b.shape[1]}x{b.shape[0]}, POV-Ray's {a.shape[1]}x{a.shape[0]}"
    return res


def status(r):
    if not r["pov_ok"]:
        return "povray fails"
    if not r["luz_ok"] or r.get("flip") is None:
        return "fails"
    return "match" if r["flip"] <= MATCH else "differs"


def report(results, args):
    rs = sorted(results.values(), key=lambda r: r["scene"])
    counted = [r for r in rs if r["pov_ok"]]
    n = len(counted)
    rendered = sum(1 for r in counted if r["luz_ok"])
    match = sum(1 for r in counted if status(r) == "match")
    luz_t = sum(r["luz_secs"] for r in counted if r["luz_ok"])
    pov_t = sum(r["pov_secs"] for r in counted if r["luz_ok"])
    lines = [
        "# POV-Ray compatibility",
        "",
        "luz against POV-Ray 3.7 on POV-Ray's own sample scenes (Debian `povray-examples`), each",
        "at 320 × 240 without antialiasing, one thread each, the scene's folder as the working",
        "directory. *match*: mean LDR FLIP ≤ 0.05 against POV-Ray's image. Written by",
        "`bench/compat.py`; times are wall seconds on the machine that ran it, parse included.",
        "",
        f"- Scenes POV-Ray renders: **{n}** (of {len(rs)}; the others fail or time out in POV-Ray too)",
        f"- luz renders without error: **{rendered}** ({100 * rendered / max(n, 1):.1f} %)",
        f"- match POV-Ray's image: **{match}** ({100 * match / max(n, 1):.1f} %)",
        f"- total time over the scenes both render: luz {luz_t:.0f} s, POV-Ray {pov_t:.0f} s",
        "",
        "| scene | status | FLIP | luz s | POV-Ray s | why (luz's first warnings or error) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rs:
        st = status(r)
        why = r.get("luz_error") or "; ".join(r.get("warnings", []))
        if st == "povray fails":
            why = r.get("pov_error") or ""
        why = why.replace("|", "\\|").replace("\n", " ")
        f = "" if r.get("flip") is None else f"{r['flip']:.3f}"
        lines.append(f"| {r['scene']} | {st} | {f} | {r['luz_secs']:.2f} | {r['pov_secs']:.2f} | {why} |")
    args.out.write_text("\n".join(lines) + "\n")
    print(f"{n} scenes POV-Ray renders; luz renders {rendered}, matches {match} "
          f"({100 * match / max(n, 1):.1f} %); wrote {args.out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=Path, default=Path("/usr/share/povray-3.7/scenes"))
    ap.add_argument("--include", default="/usr/share/povray-3.7/include")
    ap.add_argument("--cache", type=Path, default=Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "luz-compat")
    ap.add_argument("--out", type=Path, default=ROOT / "COMPAT.md")
    ap.add_argument("--luz", type=Path, default=ROOT / "target" / "release" / "luz")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--timeout", type=int, default=300)
    ap.add_argument("only", nargs="*")
    args = ap.parse_args()
    args.luz = args.luz.resolve()
    if not args.luz.exists():
        sys.exit(f"{args.luz} is missing: run cargo build --release first")
    scenes = sorted(p for p in args.scenes.rglob("*.pov"))
    if args.only:
        scenes = [s for s in scenes if any(o in str(s) for o in args.only)]
    store = args.cache / "results.json"
    results = json.loads(store.read_text()) if store.exists() else {}
    done = 0
    with cf.ThreadPoolExecutor(args.jobs) as ex:
        futs = {ex.submit(one, s, args): s for s in scenes}
        for fu in cf.as_completed(futs):
            r = fu.result()
            results[r["scene"]] = r
            done += 1
            print(f"[{done}/{len(scenes)}] {r['scene']}: {status(r)} {r.get('flip', '')} "
                  f"{r.get('luz_error', '')}", flush=True)
            store.write_text(json.dumps(results, indent=0))
    report(results, args)


if __name__ == "__main__":
    main()
