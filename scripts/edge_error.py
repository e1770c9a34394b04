#!/usr/bin/env python3
"""Where an image's error against a reference sits: at edges or inside surfaces.

    python3 scripts/edge_error.py REF.exr IMAGE.exr [THRESHOLD]

Needs numpy and OpenEXR (`pip install numpy OpenEXR`). REF.var.exr or REF_var.exr beside the
reference, if present, is its per-pixel variance, subtracted from the squared errors as
`ir render --compare` does. The luminaire (pixels brighter than half the brightest) and a
one-pixel border around it are left out. An edge pixel is one whose reference luminance differs
from one of its four neighbours by more than THRESHOLD (default 0.2) of its own: silhouettes,
creases and corners, and sharp shadow edges. Prints the share of the squared error in the edge
pixels, and the relative RMSE of all, of the edges and of the rest.
"""

import os
import sys

import Imath
import numpy as np
import OpenEXR


def load(path):
    f = OpenEXR.InputFile(path)
    dw = f.header()["dataWindow"]
    w, h = dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1
    pt = Imath.PixelType(Imath.PixelType.FLOAT)
    chans = [np.frombuffer(f.channel(c, pt), np.float32).reshape(h, w) for c in "RGB"]
    return np.stack(chans, -1).astype(np.float64)


def neighbours(a):
    return [np.roll(a, s, (0, 1)) for s in [(0, 1), (1, 0), (0, -1), (-1, 0)]]


def main():
    ref, img = load(sys.argv[1]), load(sys.argv[2])
    threshold = float(sys.argv[3]) if len(sys.argv) > 3 else 0.2
    base = os.path.splitext(sys.argv[1])[0]
    var = np.zeros(ref.shape[:2])
    for vp in (base + ".var.exr", base + "_var.exr"):
        if os.path.isfile(vp):
            var = load(vp).sum(-1)
            break
    lum = ref.mean(-1)
    luminaire = lum > 0.5 * lum.max()
    for s in [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]:
        luminaire = luminaire | np.roll(luminaire, s, (0, 1))
    keep = (lum > 0) & ~luminaire
    grad = np.max([np.abs(n - lum) for n in neighbours(lum)], axis=0) / np.maximum(lum, 1e-30)
    edge = keep & (grad > threshold)
    inner = keep & ~edge
    d2 = ((img - ref) ** 2).sum(-1)
    r2 = (ref**2).sum(-1)

    def rmse(m):
        return 100 * np.sqrt(max(0.0, (d2[m] - var[m]).sum()) / r2[m].sum())

    share = 100 * d2[edge].sum() / d2[keep].sum()
    print(
        f"edges {100 * edge.sum() / keep.sum():.1f} % of {keep.sum()} pixels, "
        f"{share:.1f} % of the squared error; relative RMSE all {rmse(keep):.2f} %, "
        f"edges {rmse(edge):.2f} %, inside {rmse(inner):.2f} %"
    )


if __name__ == "__main__":
    main()
