#!/usr/bin/python3
"""closest_pairs.py DX CHECKPOINT...: the closest pairs of fluid particles (plasma and cytoplasm)
in each checkpoint.h5 / last_good.h5, in units of the spacing DX [m]: how many pairs are closer
than DX/2 and the five closest. Particles that collapse onto each other (the pairing instability,
docs/model.md) show up as pairs at a tiny fraction of DX. Needs Debian's python3-h5py and
python3-numpy; run it with /usr/bin/python3."""
import sys
import h5py
import numpy as np

dx = float(sys.argv[1])
for fn in sys.argv[2:]:
    f = h5py.File(fn, 'r')
    fluid = np.where(f['kind'][:] <= 1)[0]
    x = f['position'][:][fluid]
    # Bin into cells of size dx; a pair closer than dx lies in the same or a neighbouring cell.
    cell = np.floor(x / dx).astype(np.int64)
    bins = {}
    for i, c in enumerate(map(tuple, cell)):
        bins.setdefault(c, []).append(i)
    close = []
    for (cx, cy), members in bins.items():
        cand = np.array([j for ox in (-1, 0, 1) for oy in (-1, 0, 1) for j in bins.get((cx + ox, cy + oy), [])])
        for i in members:
            d = np.hypot(*(x[cand] - x[i]).T)
            d[cand <= i] = np.inf  # each pair once
            k = np.argmin(d)
            if d[k] < 0.5 * dx:
                close.append((d[k] / dx, fluid[i], fluid[cand[k]]))
    close.sort()
    print(f"{fn}: {len(fluid)} fluid particles, {len(close)} pairs closer than dx/2; closest: "
          + ", ".join(f"{r:.3g} dx ({a}, {b})" for r, a, b in close[:5]))
