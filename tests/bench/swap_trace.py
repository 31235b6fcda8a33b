#!/usr/bin/env python3
"""The swap logs of one `glcave run` (its log folder: swap-master.log, swap-WALL.log, the ten
fields docs/performance.md "Swap barrier" lists): the spread of the release and of the swap
calls' return, per node how long the swap call and the glFinish before the Ready took and what
opened its barrier, and the N worst frames with every node's times relative to the frame's
earliest release.  Usage: swap_trace.py LOG_DIR [N]"""
import sys, glob, os, statistics
d = sys.argv[1]; nworst = int(sys.argv[2]) if len(sys.argv) > 2 else 5
logs = {}
for p in sorted(glob.glob(os.path.join(d, 'swap-*.log'))):
    n = os.path.basename(p)[5:-4]
    rows = {}
    for line in open(p):
        f = line.split()
        if len(f) < 10: continue
        rows[int(f[0])] = dict(rel=int(f[1]), rep=int(f[2]), fin=int(f[3]), rdy=int(f[4]), ret=int(f[5]), by=f[6], byf=int(f[7]), sent=int(f[8]), waits=int(f[9]))
    logs[n] = rows
frames = sorted(set.intersection(*[set(r) for r in logs.values()]))
def pct(v, q): v = sorted(v); return v[min(len(v) - 1, int(len(v) * q))]
def spread(key):
    return {f: (max(logs[n][f][key] for n in logs) - min(logs[n][f][key] for n in logs)) / 1000 for f in frames}
rel = spread('rel'); ret = spread('ret')
for name, s in (('release', rel), ('swap returned', ret)):
    v = list(s.values())
    print(f"{name:14s} frames {len(v)} median {statistics.median(v):.3f} p99 {pct(v, .99):.3f} max {max(v):.3f} ms")
# post-release swap-call duration per node
for n in logs:
    dur = [(logs[n][f]['ret'] - logs[n][f]['rel']) / 1000 for f in frames]
    fin = [(logs[n][f]['fin'] - logs[n][f]['rep']) / 1000 for f in frames]
    print(f"  {n:8s} swap call median {statistics.median(dur):.3f} p99 {pct(dur, .99):.3f} ms; finish median {statistics.median(fin):.3f} p99 {pct(fin,.99):.3f} ms; opened on arrival {sum(1 for f in frames if logs[n][f]['by']=='-')}, by later-frame Ready {sum(1 for f in frames if logs[n][f]['byf']>f)}")
for key, s in (('rel', rel),):
    for f in sorted(frames, key=lambda f: -s[f])[:nworst]:
        t0 = min(logs[n][f]['rel'] for n in logs)
        print(f"frame {f}: release spread {s[f]:.3f} ms, returned spread {ret[f]:.3f}")
        for n in sorted(logs, key=lambda n: logs[n][f]['rel']):
            r = logs[n][f]
            print(f"   {n:7s} replayed {(r['rep']-t0)/1000:8.3f} finished {(r['fin']-t0)/1000:8.3f} ready {(r['rdy']-t0)/1000 if r['rdy'] else float('nan'):8.3f} release {(r['rel']-t0)/1000:8.3f} returned {(r['ret']-t0)/1000:8.3f}  by {r['by']}@{r['byf']} sent {r['sent']} waits {r['waits']}")
