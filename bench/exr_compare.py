#!/usr/bin/env python3
"""Compare linear EXR renders against a reference: HDR-FLIP (NVIDIA's
flip-evaluator) and each channel's mean. Usage: exr_compare.py REF.exr TEST.exr..."""
import sys

import flip_evaluator as flip
import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")


def load(path):
    return np.array(mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32), dtype=np.float32)


ref = load(sys.argv[1])
for test_path in sys.argv[2:]:
    test = load(test_path)
    _, mean, _ = flip.evaluate(ref, test, "HDR")
    rel = test.reshape(-1, 3).mean(0) / ref.reshape(-1, 3).mean(0) - 1.0
    nan = int(np.isnan(test).sum())
    print(f"{test_path}: HDR-FLIP {mean:.4f}  channel means {' '.join(f'{100*r:+.2f}%' for r in rel)}  NaN {nan}")
