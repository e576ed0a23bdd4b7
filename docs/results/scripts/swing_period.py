#!/usr/bin/python3
"""swing_period.py RUN...: the swing of a shear run's inclination (scenes like shear_s06.toml).

For each RUN, from RUN/diagnostics.h5: the mean and standard deviation of
/cells/cell_0/inclination from a strain of 20 on, and the dominant period of its fluctuation
from a strain of 10 on (the largest peak of the power spectrum, in strains, with its share of
the power). Strain = gamma_dot t with gamma_dot = (u_top - u_bottom) / height. Needs Debian's
python3-h5py and python3-numpy; run it with /usr/bin/python3."""
import os, sys, tomllib
import h5py
import numpy as np

for run in sys.argv[1:]:
    sc = tomllib.load(open(os.path.join(run, 'scene.resolved.toml'), 'rb'))
    gamma = (sc['boundary']['top']['velocity'][0] - sc['boundary']['bottom']['velocity'][0]) / sc['domain']['height']
    with h5py.File(os.path.join(run, 'diagnostics.h5'), 'r') as f:
        strain = gamma * f['/global/t'][:]
        inc = f['/cells/cell_0/inclination'][:]
    late = inc[strain >= 20]
    x = inc[strain >= 10] - inc[strain >= 10].mean()
    power = np.abs(np.fft.rfft(x)) ** 2
    freq = np.fft.rfftfreq(len(x), d=strain[1] - strain[0])
    k = np.argmax(power[1:]) + 1
    print(f"{run}: inclination from strain 20: mean {late.mean():.2f} deg, std {late.std():.2f}; "
          f"dominant period {1 / freq[k]:.1f} strains ({power[k] / power[1:].sum():.2f} of the power)")
