#!/usr/bin/python3
"""run_summary.py [--until MS] OUT...: one line per run folder, the columns of the README's hard-case table,
from OUT/diagnostics.h5: its status, the last time, the largest leak count, the largest |area|
and |perimeter| drift over all cells and rows, the largest density deviation (over the run and
per 0.1 ms), and each cell's x and DI in the last row; with --until, over the rows up to that
time [ms] only (a run longer than the table's 0.4 ms). Needs Debian's python3-h5py and
python3-numpy; run it with /usr/bin/python3."""
import sys
import h5py
import numpy as np

args = sys.argv[1:]
until = float('inf')
if args[:1] == ['--until']:
    until, args = float(args[1]) * 1e-3, args[2:]

for out in args:
    f = h5py.File(out + '/diagnostics.h5', 'r')
    n = int(np.searchsorted(f['global/t'][:], until * (1 + 1e-9), side='right'))
    t = f['global/t'][:n]
    dev = f['global/max_density_deviation'][:n]
    cells = sorted(f['cells'].keys(), key=lambda c: int(c.split('_')[1])) if 'cells' in f else []
    drift = lambda name: max((np.abs(f[f'cells/{c}/{name}'][:n]).max() for c in cells), default=0.0)
    # Largest deviation in each 0.1 ms window (rows with t in (a, a + 0.1 ms]).
    windows = []
    for a in np.arange(0.0, t[-1], 1e-4):
        w = dev[(t > a) & (t <= a + 1e-4 + 1e-12)]
        if w.size: windows.append(f'{100 * w.max():.2f}')
    status = f.attrs['status']
    status = status.decode() if isinstance(status, bytes) else status
    last = '; '.join(f"x {1e6 * f[f'cells/{c}/centroid_x'][n - 1]:.1f} um DI {f[f'cells/{c}/di'][n - 1]:.3f}"
                     for c in cells)
    print(f'{out}: {status}, t = {1e3 * t[-1]:.3f} ms, leaks {f["global/leaks"][:n].max()}, '
          f'area drift {100 * drift("area_drift"):.2f} %, perimeter drift '
          f'{100 * drift("perimeter_drift"):.2f} %, max density deviation {100 * dev.max():.2f} % '
          f'(per 0.1 ms: {" / ".join(windows)} %); {last}')
