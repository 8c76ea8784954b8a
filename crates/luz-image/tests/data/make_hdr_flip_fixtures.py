# Writes the synthetic HDR pairs used by tests/hdr_flip.rs and prints NVIDIA's
# HDR-FLIP results for them (pip OpenEXR 3.5, flip-evaluator 1.7):
#     python3 make_hdr_flip_fixtures.py
# Each pair is NAME_reference.exr / NAME_test.exr, 24x16 linear sRGB, FLOAT
# channels, ZIP compression.
import OpenEXR, numpy as np, flip_evaluator as flip

W, H = 24, 16
y, x = np.mgrid[0:H, 0:W].astype(np.float32)
rng = np.random.default_rng(2021)


def lamp_noise():
    # A dim coloured gradient with a bright lamp; the test adds Monte
    # Carlo-like multiplicative noise.
    t = (x + y) / (W + H - 2)
    ref = np.stack([0.02 + 0.8 * t, 0.03 + 0.5 * t, 0.05 + 0.2 * (1 - t)], -1)
    lamp = (x - 17) ** 2 + (y - 5) ** 2 < 9
    ref[lamp] = [40.0, 30.0, 20.0]
    noise = np.maximum(0.0, 1.0 + 0.25 * rng.standard_normal((H, W, 1)))
    return ref, ref * noise


def mostly_black():
    # Over half the pixels are black (median luminance 0), a lit window and a
    # very bright light; the test has fireflies and a 5% brighter window.
    ref = np.zeros((H, W, 3), np.float32)
    window = (x >= 4) & (x < 14) & (y >= 3) & (y < 10)
    ref[window] = np.stack([0.3 + 0.2 * x, 0.3 + 0.1 * y, 0.5 + 0.05 * x], -1)[window]
    ref[12, 19] = [200.0, 180.0, 150.0]
    test = ref.copy()
    test[window] *= 1.05
    for (r, c) in [(1, 2), (13, 8), (14, 22)]:
        test[r, c] = [50.0, 50.0, 50.0]
    return ref, test


def shifted_tiles():
    # A checkerboard of bright warm and dim cool tiles; the test is shifted
    # by one pixel and its bright tiles have another hue.
    def board(shift, bright):
        on = (((x + shift) // 4 + y // 4) % 2 == 0)[..., None]
        return np.where(on, np.array(bright, np.float32), np.array([0.04, 0.06, 0.1], np.float32))
    return board(0, [6.0, 3.0, 1.0]), board(1, [5.0, 3.5, 1.5])


def write(name, image):
    image = np.ascontiguousarray(image.astype(np.float32))
    channels = {c: image[..., i].copy() for i, c in enumerate("RGB")}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    OpenEXR.File(header, channels).write(name)


def read(name):
    f = OpenEXR.File(name)
    channels = f.channels()
    if "RGB" in channels:  # the bindings group R, G and B on reading
        return channels["RGB"].pixels.astype(np.float32)
    return np.stack([channels[c].pixels for c in "RGB"], -1).astype(np.float32)


for name, make in [("lamp_noise", lamp_noise), ("mostly_black", mostly_black),
                   ("shifted_tiles", shifted_tiles)]:
    ref, test = make()
    write(f"{name}_reference.exr", ref)
    write(f"{name}_test.exr", test)
    ref, test = read(f"{name}_reference.exr"), read(f"{name}_test.exr")
    _, mean, p = flip.evaluate(ref, test, "HDR")
    print(f"{name}: mean {mean:.6f} start {p['startExposure']:.6f} "
          f"stop {p['stopExposure']:.6f} count {p['numExposures']}")
