"""The two rooms' room-A pixel mask and EXR reading, shared by scripts/two-rooms-study and
scripts/vpl_pictures.py (needs numpy and OpenEXR).

Room A is x < 4, where the camera is; a pixel belongs to it when its primary hit, found by
casting ir's pinhole camera rays against the scene's OBJ triangles, lies there.
"""
import os
import tomllib

import numpy as np
import OpenEXR


def exr(path):
    """The RGB channels of an EXR as a (height, width, 3) float64 array."""
    with OpenEXR.File(path) as f:
        return np.asarray(f.channels()['RGB'].pixels, dtype=np.float64)


def room_a_mask(data, w, h):
    """Boolean (h, w) mask of the pixels whose primary hit has x < 4 (the scene in `data`)."""
    cam = tomllib.load(open(os.path.join(data, 'two_rooms.toml'), 'rb'))['camera']
    verts, tris = [], []
    for line in open(os.path.join(data, 'two_rooms.obj')):
        t = line.split()
        if t and t[0] == 'v':
            verts.append([float(x) for x in t[1:4]])
        elif t and t[0] == 'f':
            tris.append([int(x.split('/')[0]) - 1 for x in t[1:4]])
    V, T = np.array(verts), np.array(tris)
    o = np.array(cam['position'])
    fwd = np.array(cam['look_at']) - o
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, cam['up'])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    tan = np.tan(np.radians(cam['fov_deg']) / 2)
    xs = (np.arange(w) + 0.5) / w * 2 - 1
    ys = 1 - (np.arange(h) + 0.5) / h * 2
    sx, sy = np.meshgrid(xs, ys)
    d = fwd + right * (tan * w / h) * sx[..., None] + up * tan * sy[..., None]
    d = d.reshape(-1, 3)
    best = np.full(len(d), np.inf)
    hitx = np.full(len(d), np.nan)
    # Möller–Trumbore against every triangle, keeping the nearest hit.
    for a, b, c in V[T]:
        e1, e2 = b - a, c - a
        p = np.cross(d, e2)
        det = p @ e1
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
        s = o - a
        u = (p @ s) * inv
        q = np.cross(s, e1)
        v = (d @ q) * inv
        t = (q @ e2) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6) & (t < best)
        best = np.where(hit, t, best)
        hitx = np.where(hit, o[0] + t * d[:, 0], hitx)
    return (hitx < 4.0 - 1e-4).reshape(h, w)


def relative_rmse(img, ref, var, mask):
    """Relative RMSE over `mask` with the reference's noise (its per-pixel variance of the
    mean, `var`) subtracted, and the relative error of the mask's mean."""
    r2 = (ref[mask] ** 2).sum()
    d2 = ((img[mask] - ref[mask]) ** 2).sum() - var[mask].sum()
    return np.sqrt(max(d2, 0) / r2), img[mask].mean() / ref[mask].mean() - 1
