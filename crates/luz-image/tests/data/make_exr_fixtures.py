# Writes OpenEXR fixtures with the official OpenEXR library (pip OpenEXR 3.5).
import OpenEXR, numpy as np
W, H = 9, 37
y, x = np.mgrid[0:H, 0:W]
def base(c):
    return ((x * 7 + y * 13 + c * 5) % 32) * 0.125 - 1.0
def fine(c):
    return base(c) + x / 4096.0 + y / 65536.0
def write(name, compression, dtype, value, extra=None, window=None, names="RGB"):
    channels = {}
    for c, n in enumerate(names):
        channels[n] = value(c).astype(dtype)
    if extra:
        channels.update(extra)
    header = {"compression": compression, "type": OpenEXR.scanlineimage}
    if window is not None:
        header["dataWindow"] = window
        header["displayWindow"] = window
    OpenEXR.File(header, channels).write(name)
write("zip_float.exr", OpenEXR.ZIP_COMPRESSION, np.float32, fine)
write("zips_half.exr", OpenEXR.ZIPS_COMPRESSION, np.float16, base)
write("rle_float_alpha.exr", OpenEXR.RLE_COMPRESSION, np.float32, fine,
      extra={"A": np.full((H, W), 0.5, np.float32)})
write("none_half_window.exr", OpenEXR.NO_COMPRESSION, np.float16, base,
      window=(np.array([3, -2], np.int32), np.array([3 + W - 1, -2 + H - 1], np.int32)))
write("zip_luminance.exr", OpenEXR.ZIP_COMPRESSION, np.float32, fine, names="Y")
write("piz_float.exr", OpenEXR.PIZ_COMPRESSION, np.float32, fine)
for n in ["zip_float", "zips_half", "rle_float_alpha", "none_half_window", "zip_luminance", "piz_float"]:
    f = OpenEXR.File(n + ".exr")
    print(n, f.header()["compression"], list(f.channels().keys()))
