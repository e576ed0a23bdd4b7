#!/usr/bin/python3
"""shear_stress.py RUN [FRAMES]: momentum balance of a shear run (scenes like shear_s06.toml).

For the last FRAMES frames of RUN/fields.h5 (default 3), on horizontal planes in the cell-free
plasma below 0.3 W, the x-averaged shear stress tau(y0) = -(1/L) sum_{i above, j below} F_ij,x
carried by the pair forces, split into the viscous (Morris, kappa-corrected) and the pressure part,
and mu times the local velocity slope. In a Newtonian continuum the pressure part is zero and the
total is the same on every plane. Then, for the last frame, the pressure part split into the mean
pressure's share and the fluctuations'. Needs Debian's python3-h5py and python3-numpy; run it
with /usr/bin/python3."""
import os, sys, tomllib
import h5py
import numpy as np

run = sys.argv[1]
nframes = int(sys.argv[2]) if len(sys.argv) > 2 else 3
sc = tomllib.load(open(os.path.join(run, 'scene.resolved.toml'), 'rb'))
U = sc['boundary']['top']['velocity'][0]
W, L, dx = sc['domain']['height'], sc['domain']['length'], sc['domain']['dx']
h = sc['sph']['h_factor'] * dx
mu, rho0 = sc['fluid']['plasma']['viscosity'], sc['fluid']['plasma']['density']
sigma, eta2 = 15 / (7 * np.pi * h * h), 0.01 * h * h


# Cubic spline (paper Eq. 6) and dW/dr; the pressure term's Thomas & Couchman gradient.
def kernel(q):
    return sigma * np.where(q < 1, 2 / 3 - q**2 + 0.5 * q**3, np.where(q < 2, (2 - q)**3 / 6, 0))


def dwdr(q, tc=False):
    d = np.where(q < 1, -2 * q + 1.5 * q**2, np.where(q < 2, -0.5 * (2 - q)**2, 0))
    return sigma / h * (np.where(q < 2 / 3, -2 / 3, d) if tc else d)


# Particle mass on the lattice (docs/model.md, density summation).
ii = np.arange(-4, 5) * dx
X, Y = np.meshgrid(ii, ii)
m = rho0 / kernel(np.hypot(X, Y) / h).sum()

fn = os.path.join(run, 'fields.h5')
frames = h5py.File(fn if os.path.exists(fn) else fn + '.part', 'r')['frames']
names = sorted(frames.keys())[-nframes:]
planes = np.arange(round(3 * h / dx) + 1, round(0.3 * W / dx)) * dx  # clear of the bottom wall
acc = np.zeros((3, len(planes)))


def pairs(fr):
    """Plasma below 0.3 W + 3h: positions, velocities, pressures, densities, pair geometry."""
    p, k = fr['position'][:], fr['kind'][:]
    sel = (k == 0) & (p[:, 1] < 0.3 * W + 3 * h)
    P, V, PR, RH = p[sel], fr['velocity'][:][sel], fr['pressure'][:][sel], fr['density'][:][sel]
    d = P[:, None, :] - P[None, :, :]
    d[..., 0] -= L * np.round(d[..., 0] / L)  # periodic in x
    r2 = (d**2).sum(-1)
    r = np.sqrt(r2)
    inside = (r < 2 * h) & (r2 > 0)
    return P, V, PR, RH, d, r2, r, inside


for name in names:
    P, V, PR, RH, d, r2, r, inside = pairs(frames[name])
    q = r / h
    G = np.where(inside, r * dwdr(q) / (r2 + eta2), 0.0)
    kappa = -2.0 / ((m / RH) * (G * r2).sum(1))
    Fp = -m * m * (PR[:, None] / RH[:, None]**2 + PR[None, :] / RH[None, :]**2) \
        * np.where(inside, dwdr(q, tc=True) / np.maximum(r, 1e-30), 0) * d[..., 0]
    Fv = m * m * 2 * mu / (RH[:, None] * RH[None, :]) * G * 0.5 * (kappa[:, None] + kappa[None, :]) \
        * (V[:, None, 0] - V[None, :, 0])
    for a, y0 in enumerate(planes):
        across = (P[:, 1] > y0)[:, None] & (P[:, 1] <= y0)[None, :]
        acc[0, a] -= (Fv * across).sum() / L
        acc[1, a] -= (Fp * across).sum() / L
        near = np.abs(P[:, 1] - y0) < 1.5 * dx
        acc[2, a] += mu * np.polyfit(P[near, 1], V[near, 0], 1)[0]
acc /= len(names)
print(f"{run}: frames {names[0]}..{names[-1]}; mu 2U/W = {mu * 2 * U / W:.3f} Pa")
print("  y/W   viscous  pressure    total  mu*slope  [Pa]")
for y0, (tv, tp, ts) in zip(planes, acc.T):
    print(f"  {y0 / W:5.3f} {tv:8.3f} {tp:8.3f} {tv + tp:8.3f} {ts:8.3f}")

# The pressure part on the plane y = 0.2 W: mean pressure against fluctuations.
P, V, PR, RH, d, r2, r, inside = pairs(frames[names[-1]])
fx = np.where(inside, dwdr(r / h, tc=True) / np.maximum(r, 1e-30), 0) * d[..., 0]
across = (P[:, 1] > 0.2 * W)[:, None] & (P[:, 1] <= 0.2 * W)[None, :]
bulk = (P[:, 1] > 4 * h) & (P[:, 1] < 0.3 * W)
pbar = PR[bulk].mean()


def tau(pp):
    return ((m * m * (pp[:, None] / RH[:, None]**2 + pp[None, :] / RH[None, :]**2) * fx) * across).sum() / L


print(f"last frame, plasma 4h..0.3W: mean p {pbar:.1f} Pa (std {PR[bulk].std():.1f}), "
      f"mean rho/rho0 - 1 = {RH[bulk].mean() / rho0 - 1:+.5f}; pressure part at 0.2 W: {tau(PR):.3f} Pa "
      f"= mean p {tau(np.full_like(PR, pbar)):.3f} + fluctuations {tau(PR - pbar):.3f}")
