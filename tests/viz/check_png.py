#!/usr/bin/python3
"""check_png.py — asserts that a rendered PNG shows something, and optionally a colour map.

    check_png.py IMAGE [--min-fraction 0.02] [--colormap viridis --min-colormap-fraction 0.01]
                 [--colormap-range 0.4,0.9] [--region 0.34,0.67]

Background is the white palette. "Something" = at least min-fraction of the pixels differ from
white. With --colormap, at least min-colormap-fraction of the pixels in the image's central
region (where no colour bar is drawn) have the hue of some colour of that map: their RGB direction
is within 0.05 of it (shading scales brightness, not direction). --colormap-range takes only that
part of the map (inferno's reds and oranges, say, which viridis lacks); --region looks at that
band of the image's width instead (one panel of a layout), for both checks.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import colormaps  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("image")
    p.add_argument("--min-fraction", type=float, default=0.02)
    p.add_argument("--colormap")
    p.add_argument("--min-colormap-fraction", type=float, default=0.01)
    p.add_argument("--colormap-range", default="0,1", help="LO,HI: the part of the map to match")
    p.add_argument("--region", help="X0,X1: the band of the width to look at (fractions)")
    p.add_argument("--rgb", help="R,G,B (0-255) a figure must contain, e.g. matplotlib's C0")
    p.add_argument("--min-rgb-fraction", type=float, default=0.001)
    a = p.parse_args()
    rgb = mpimg.imread(a.image)[..., :3].astype(float)
    if rgb.max() > 1.0:
        rgb /= 255.0
    band = None
    if a.region:
        x0, x1 = (float(v) for v in a.region.split(","))
        band = (int(x0 * rgb.shape[1]), int(x1 * rgb.shape[1]))
        rgb = rgb[:, band[0]:band[1]]
    drawn = np.any(rgb < 0.97, axis=-1).mean()
    print("%s%s: %dx%d, %.1f %% drawn" % (a.image, " columns %d-%d" % band if band else "",
                                          rgb.shape[1], rgb.shape[0], 100 * drawn))
    ok = drawn >= a.min_fraction
    if not ok:
        print("FAIL: only %.2f %% of the pixels differ from the background (need %.2f %%)"
              % (100 * drawn, 100 * a.min_fraction))
    if a.colormap:
        h, w = rgb.shape[:2]
        if band:
            centre = rgb[int(0.05 * h):int(0.95 * h)].reshape(-1, 3)
        else:
            centre = rgb[int(0.1 * h):int(0.9 * h), int(0.15 * w):int(0.7 * w)].reshape(-1, 3)
        lo, hi = (float(v) for v in a.colormap_range.split(","))
        lut = colormaps[a.colormap](np.linspace(lo, hi, 64))[:, :3]
        unit = lambda v: v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)
        d = np.linalg.norm(unit(centre)[:, None, :] - unit(lut)[None, :, :], axis=-1).min(axis=1)
        bright = np.linalg.norm(centre, axis=-1) > 0.15
        coloured = np.mean((d < 0.05) & bright & np.any(centre < 0.97, axis=-1))
        print("  %.2f %% of the pixels looked at in %s colours %s" % (100 * coloured, a.colormap,
                                                                  a.colormap_range))
        if coloured < a.min_colormap_fraction:
            print("FAIL: need %.1f %%" % (100 * a.min_colormap_fraction))
            ok = False
    if a.rgb:
        want = np.array([float(x) for x in a.rgb.split(",")]) / 255.0
        share = np.mean(np.all(np.abs(rgb - want) < 12 / 255.0, axis=-1))
        print("  %.2f %% of the pixels are %s" % (100 * share, a.rgb))
        if share < a.min_rgb_fraction:
            print("FAIL: need %.2f %%" % (100 * a.min_rgb_fraction))
            ok = False
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
