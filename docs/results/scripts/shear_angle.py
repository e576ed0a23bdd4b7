#!/usr/bin/python3
"""shear_angle.py RUN... [--from A] [--to B]: the steady inclination of a shear run (scenes like
assets/scenes/shear_s06.toml), as the tables of docs/results/shear_validation.md give it.

For each RUN, from RUN/diagnostics.h5 and RUN/fields.h5 (or their .part files while it runs):
- strain = gamma_dot t with gamma_dot = (u_top - u_bottom) / height (RUN/scene.resolved.toml);
- the mean and standard deviation of /cells/cell_0/inclination over strain A..B (default 20 to
  the end), and the mean over every 10 strains from 0;
- the swing's dominant period from a strain of 10 on: the largest peak of the power spectrum of
  the inclination's fluctuation, in strains, with its share of the power;
- the tank-treading rate: the polar angle of every membrane node about the membrane's centroid,
  unwrapped from frame to frame, its change over the window divided by the time, averaged over
  the nodes, in units of gamma_dot (negative = clockwise, with the flow's vorticity);
- the largest area and perimeter drift, density deviation and leak count of the run.
Needs Debian's python3-h5py and python3-numpy; run it with /usr/bin/python3."""
import argparse, os, tomllib
import h5py
import numpy as np


def h5(run, name):
    path = os.path.join(run, name)
    return path if os.path.exists(path) else path + '.part'


def node_angles(run, cell, length):
    """Times of the frames and the unwrapped polar angle of each node of cell 0 about its centroid."""
    times, angles = [], []
    with h5py.File(h5(run, 'fields.h5'), 'r') as f:
        for name in sorted(f['/frames']):
            g = f['/frames'][name]
            node = (g['kind'][:] == 2) & (g['cell'][:] == cell)  # kind 2: membrane (solver/base/types.hpp)
            x = g['position'][:][node]
            # Continuous across the periodic x boundary: each node relative to node 0.
            x[:, 0] = x[0, 0] + (x[:, 0] - x[0, 0] + 0.5 * length) % length - 0.5 * length
            d = x - x.mean(axis=0)
            times.append(g.attrs['t'])
            angles.append(np.arctan2(d[:, 1], d[:, 0]))
    return np.array(times), np.unwrap(np.array(angles), axis=0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('runs', nargs='+')
    ap.add_argument('--from', dest='a', type=float, default=20.0, help='window start (strain)')
    ap.add_argument('--to', dest='b', type=float, default=np.inf, help='window end (strain)')
    args = ap.parse_args()
    for run in args.runs:
        sc = tomllib.load(open(os.path.join(run, 'scene.resolved.toml'), 'rb'))
        top, bottom = sc['boundary']['top']['velocity'][0], sc['boundary']['bottom']['velocity'][0]
        gamma = (top - bottom) / sc['domain']['height']
        plasma, c0 = sc['fluid']['plasma'], sc['cells'][0]
        re = plasma['density'] * gamma * c0['radius'] ** 2 / plasma['viscosity']
        with h5py.File(h5(run, 'diagnostics.h5'), 'r') as f:
            strain = gamma * f['/global/t'][:]
            inc = f['/cells/cell_0/inclination'][:]
            drift_a = np.abs(f['/cells/cell_0/area_drift'][:]).max()
            drift_p = np.abs(f['/cells/cell_0/perimeter_drift'][:]).max()
            rho_dev = f['/global/max_density_deviation'][:].max()
            leaks = f['/global/leaks'][:].max()
        w = (strain >= args.a - 1e-9) & (strain <= args.b + 1e-9)
        print(f"{run}: s* = {c0['area_ratio']}, walls {bottom:+g} / {top:+g} m/s, "
              f"gamma_dot {gamma:.1f} 1/s, Re {re:.3f}, last strain {strain[-1]:.1f}")
        if w.any():
            print(f"  inclination over strain {strain[w][0]:.1f}-{strain[w][-1]:.1f}: "
                  f"mean {inc[w].mean():.2f} deg, std {inc[w].std():.2f}")
        # The swing's spectrum, once the run is past a strain of 10 by a few samples.
        late = inc[strain >= 10] - inc[strain >= 10].mean() if (strain >= 10).sum() > 4 else []
        power = np.abs(np.fft.rfft(late)) ** 2 if len(late) else []
        if len(power) > 2:
            freq = np.fft.rfftfreq(len(late), d=strain[1] - strain[0])
            k = np.argmax(power[1:]) + 1
            print(f"  swing: dominant period {1 / freq[k]:.1f} strains "
                  f"({power[k] / power[1:].sum():.2f} of the power)")
        windows = [f"{s:.0f}-{s + 10:.0f}: {inc[(strain >= s) & (strain < s + 10)].mean():.2f}"
                   for s in np.arange(0, strain[-1] - 10 + 0.01, 10)]
        print("  by 10 strains: " + ", ".join(windows))
        t, ang = node_angles(run, 0, sc['domain']['length'])
        fw = (gamma * t >= args.a - 1e-9) & (gamma * t <= args.b + 1e-9)
        if fw.sum() > 1:
            i0, i1 = np.flatnonzero(fw)[[0, -1]]
            rate = ((ang[i1] - ang[i0]) / (t[i1] - t[i0])).mean()
            print(f"  tank-treading {rate / gamma:+.3f} gamma_dot over the window")
        print(f"  max |area drift| {drift_a:.1e}, max |perimeter drift| {drift_p:.1e}, "
              f"max density deviation {100 * rho_dev:.2f} %, max leaks {leaks:.0f}")


main()
