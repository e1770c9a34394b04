"""Pictures of the three VPL samplings (needs numpy, OpenEXR and matplotlib); run by
scripts/two-rooms-pictures.

  vpl_pictures.py vpls OUT.png DATA A.csv B.csv C.csv
      the VPLs of three `ir render --vpls-out` files seen from above (x–z), over the rooms'
      outlines, the door and the luminaire, coloured and sized by power
  vpl_pictures.py renders OUT.png DATA REF.exr A.exr B.exr C.exr
      the renders beside the reference, one tone map for all, with time and room-A error
  vpl_pictures.py error-time OUT.png TITLE YLABEL STUDY.csv
      error against time, log-log, one line per method (means over seeds, seeds as dots)
  vpl_pictures.py ratios STUDY.csv
      each method's error over the standard walk's at the standard walk's times (log-log
      interpolation of the mean curves; times outside a method's range are left out)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from two_rooms_mask import exr, relative_rmse, room_a_mask  # noqa: E402

METHODS = ['standard', 'bidirectional', 'metropolis', 'bidirectional-reverse']
COLOURS = {'standard': 'tab:blue', 'bidirectional': 'tab:orange', 'metropolis': 'tab:green',
           'bidirectional-reverse': 'tab:red'}


def luminance(rgb):
    return rgb @ np.array([0.2126, 0.7152, 0.0722])


def camera(data):
    import tomllib
    return tomllib.load(open(os.path.join(data, 'two_rooms.toml'), 'rb'))['camera']


def outline(ax, cam):
    """The rooms (x 0–8, z 0–5), the shared wall x = 4 with its door (z 3.2–4.2), the
    luminaire (x 6.5–7.5, z 0.5–1.5) and the camera with its horizontal field of view."""
    k = dict(color='black', lw=1.2)
    ax.plot([0, 8, 8, 0, 0], [0, 0, 5, 5, 0], **k)
    ax.plot([4, 4], [0, 3.2], **k)
    ax.plot([4, 4], [4.2, 5], **k)
    ax.fill([6.5, 7.5, 7.5, 6.5], [0.5, 0.5, 1.5, 1.5], fc='none', ec='goldenrod', lw=1.5)
    o, at = np.array(cam['position']), np.array(cam['look_at'])
    d = (at - o)[[0, 2]]
    d /= np.linalg.norm(d)
    half = np.radians(cam['fov_deg']) / 2
    for s in (-half, half):
        r = np.array([[np.cos(s), -np.sin(s)], [np.sin(s), np.cos(s)]]) @ d
        ax.plot([o[0], o[0] + 1.2 * r[0]], [o[2], o[2] + 1.2 * r[1]], color='dimgray', lw=0.8)
    ax.plot(o[0], o[2], 'k^', ms=6)
    ax.text(1.0, 4.6, 'A', fontsize=14)
    ax.text(7.3, 4.6, 'B', fontsize=14)


def read_vpls(path):
    rows = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)
    return rows[:, 0:3], luminance(rows[:, 6:9]), rows[:, 9]


def vpls(out, data, files):
    cam = camera(data)
    fig, axes = plt.subplots(1, len(files), figsize=(4.6 * len(files) + 1, 3.4), squeeze=False,
                             layout='constrained')
    pos_all = [read_vpls(f) for f in files]
    lum = np.concatenate([p[1] for p in pos_all])
    lum = lum[lum > 0]
    norm = matplotlib.colors.LogNorm(np.percentile(lum, 1), np.percentile(lum, 99.9))
    for ax, f, (p, power, depth) in zip(axes[0], files, pos_all):
        method = os.path.basename(f).split('-')[0]
        in_a = p[:, 0] < 4
        share = power[in_a].sum() / power.sum()
        order = np.argsort(power)
        size = 2 + 30 * np.sqrt(power / np.median(power[power > 0]))[order] / 4
        sc = ax.scatter(p[order, 0], p[order, 2], c=np.maximum(power[order], norm.vmin), s=size,
                        norm=norm, cmap='inferno', alpha=0.6, linewidths=0)
        outline(ax, cam)
        ax.set_title(f'{method}: {len(p):,} VPLs\n{in_a.sum():,} in room A, '
                     f'{100 * share:.1f} % of their power', fontsize=9)
        ax.set_aspect('equal')
        ax.set_xlim(-0.2, 8.2)
        ax.set_ylim(-0.2, 5.2)
        ax.set_xlabel('x (m)')
        ax.set_ylabel('z (m)')
    fig.colorbar(sc, ax=axes[0].tolist(), label='VPL power (luminance, W)', shrink=0.9)
    fig.savefig(out, dpi=110)


def srgb(x):
    x = np.clip(x, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def renders(out, data, ref_path, files):
    ref = exr(ref_path)
    var = exr(ref_path.replace('.exr', '.var.exr'))
    h, w, _ = ref.shape
    mask = room_a_mask(data, w, h)
    # One exposure for every panel: room A's 99th luminance percentile of the reference to 1.
    exposure = 1 / np.percentile(luminance(ref[mask]), 99)
    panels = [('reference', ref, None)]
    for f in files:
        rec = json.load(open(f.replace('.exr', '.json')))
        e, bias = relative_rmse(exr(f), ref, var, mask)
        panels.append((f'{os.path.basename(f).split("-")[0]}, {rec["settings"]["paths"]:,} paths'
                       f'\n{rec["time_s"]["total"]:.2f} s, room A {100 * e:.1f} % RMSE, '
                       f'mean {100 * bias:+.1f} %', exr(f), rec))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels), 3.7),
                             layout='constrained')
    for ax, (label, img, _) in zip(axes, panels):
        ax.imshow(srgb(exposure * img), interpolation='nearest')
        ax.set_title(label, fontsize=8)
        ax.axis('off')
    fig.savefig(out, dpi=110)


def curves(study):
    """Per method: path counts, mean times and mean errors over the seeds; the rows."""
    rows = list(csv.DictReader(open(study)))
    err = [k for k in rows[0] if k.endswith('relative_rmse')][0]
    out = {}
    # The known methods in their order, then any others (such as bidirectional-k8-g16) as they come.
    named = [m for m in METHODS if any(r['method'] == m for r in rows)]
    for m in named + [m for m in dict.fromkeys(r['method'] for r in rows) if m not in named]:
        rs = [r for r in rows if r['method'] == m]
        paths = sorted({int(r['paths']) for r in rs})
        t = [np.mean([float(r['time_s']) for r in rs if int(r['paths']) == n]) for n in paths]
        e = [np.mean([float(r[err]) for r in rs if int(r['paths']) == n]) for n in paths]
        out[m] = (paths, t, e, [(float(r['time_s']), float(r[err])) for r in rs])
    return out


def ratios(study):
    c = curves(study)
    _, ts, es, _ = c['standard']
    others = [m for m in c if m != 'standard']
    print('| standard paths | time | standard error | ' +
          ' | '.join(f'{m} / standard' for m in others) + ' |')
    print('|---' * (3 + len(others)) + '|')
    for n, t, e in zip(c['standard'][0], ts, es):
        cells = []
        for m in others:
            _, tm, em, _ = c[m]
            order = np.argsort(tm)
            lt, le = np.log(np.array(tm)[order]), np.log(np.array(em)[order])
            ok = lt[0] <= np.log(t) <= lt[-1]
            cells.append(f'{np.exp(np.interp(np.log(t), lt, le)) / e:.2f}' if ok else '–')
        print(f'| {n:,} | {t:.2f} s | {100 * e:.2f} % | ' + ' | '.join(cells) + ' |')


def error_time(out, title, ylabel, study):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    # Methods without a colour of their own take the ones the four named methods leave.
    spare = iter(['tab:purple', 'tab:brown', 'tab:pink', 'tab:gray', 'tab:olive', 'tab:cyan'])
    for m, (paths, t, e, rs) in curves(study).items():
        colour = COLOURS.get(m) or next(spare, 'black')
        ax.loglog(t, e, 'o-', color=colour, label=m)
        ax.scatter([r[0] for r in rs], [r[1] for r in rs], color=colour, s=8, alpha=0.4)
        for n, x, y in zip(paths, t, e):
            ax.annotate(f'{n}', (x, y), textcoords='offset points', xytext=(4, 4), fontsize=6)
    # Plain tick labels on both log axes (matplotlib's minor labels overlap on short ranges).
    lo, hi = ax.get_xlim()
    xt = [t for t in (0.5, 1, 2, 3, 5, 10, 20, 30, 50, 100) if lo <= t <= hi]
    ax.set_xticks(xt, [f'{t:g}' for t in xt])
    lo, hi = ax.get_ylim()
    yt = [e for e in (0.01, 0.015, 0.02, 0.03, 0.04, 0.06, 0.1, 0.15, 0.2, 0.3) if lo <= e <= hi]
    ax.set_yticks(yt, [f'{100 * e:g} %' for e in yt])
    ax.minorticks_off()
    ax.set_xlabel('wall time of ir render (s)')
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, which='both', alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == '__main__':
    cmd, out = sys.argv[1], sys.argv[2]
    if cmd == 'vpls':
        vpls(out, sys.argv[3], sys.argv[4:])
    elif cmd == 'renders':
        renders(out, sys.argv[3], sys.argv[4], sys.argv[5:])
    elif cmd == 'error-time':
        error_time(out, sys.argv[3], sys.argv[4], sys.argv[5])
    elif cmd == 'ratios':
        ratios(out)
    else:
        sys.exit(f'unknown command {cmd!r}')
