#!/usr/bin/env python3
"""The paper's section 3.1 orderings at every output time from 0.1 ms, replica means against
replica spreads (docs/results/sensitivity/README.md).

  section31_margins.py --two TWO_CELL_REPLICA_DIR... --one ONE_CELL_REPLICA_DIR...

e.g. --two out/sensitivity/capillary_two_cells/{reference,replica_1,replica_2,replica_3}
     --one out/one_cell/replica_{0,1,2,3}
"""
import argparse
import h5py, numpy as np

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--two", nargs="+", required=True, help="run folders of two-cell replicas")
ap.add_argument("--one", nargs="+", required=True, help="run folders of one-cell replicas")
args = ap.parse_args()
two = [d + "/diagnostics.h5" for d in args.two]
one = [d + "/diagnostics.h5" for d in args.one]
def load(files, cell, q):
    out=[]
    for f in files:
        h=h5py.File(f,'r'); out.append(h[f'cells/cell_{cell}/{q}'][:]); t=h['global/t'][:]
    n=min(len(x) for x in out); return t[:n]*1e3, np.array([x[:n] for x in out])
for q, order in [('di',['leading','single','trailing']),('velocity_x',['single','leading','trailing'])]:
    t, tr = load(two,0,q); _, le = load(two,1,q); _, si = load(one,0,q)
    vals={'trailing':tr,'leading':le,'single':si}
    m = t >= 0.1-1e-9
    a,b,c=[vals[o] for o in order]
    mean=lambda x: x.mean(0); spr=lambda x: x.max(0)-x.min(0)
    m1=(mean(a)-mean(b))[m]; m2=(mean(b)-mean(c))[m]
    s1=np.maximum(spr(a),spr(b))[m]; s2=np.maximum(spr(b),spr(c))[m]
    # per-replica-set orderings
    sets_ok=[bool(np.all((a[r]-b[r])[m]>0) and np.all((b[r]-c[r])[m]>0)) for r in range(min(len(two), len(one)))]
    print(q, ' > '.join(order))
    print('  mean margins min: %s-%s %.4g (at %.2f ms), %s-%s %.4g (at %.2f ms)'%(order[0],order[1],m1.min(),t[m][m1.argmin()],order[1],order[2],m2.min(),t[m][m2.argmin()]))
    print('  rows where a margin <= the larger spread of its pair: %d and %d of %d'%((m1<=s1).sum(),(m2<=s2).sum(),m.sum()))
    print('  spread at 0.4 ms: %s'%({o:float(spr(vals[o])[-1]) for o in order}))
    print('  ordering holds in each replica set:', sets_ok)
    for tt in [0.1,0.2,0.3,0.4]:
        k=np.argmin(abs(t-tt))
        print('   t=%.1f: '%tt + ', '.join('%s %.4f±%.4f'%(o, mean(vals[o])[k], spr(vals[o])[k]/2) for o in order))
