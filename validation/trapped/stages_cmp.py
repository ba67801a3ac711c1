"""Stage-by-stage comparison of alpha = 1 and 10.

usage: python3 stages_cmp.py FILE_ALPHA1.h5 FILE_ALPHA10.h5
Reads the levee run files (diagnostics, /solver stage times, trajectory profiles)."""
import sys, h5py, numpy as np

def load(fn):
    f = h5py.File(fn, "r")
    d = {k: f["diagnostics"][k][:] for k in f["diagnostics"].keys()}
    st = {k: float(f["solver"].attrs[k]) for k in ("stage_t_12", "stage_t_23", "stage_t_34", "steps")}
    tr = f["trajectory"]
    return dict(d=d, st=st, t=tr["t"][:], x=tr["x"][:], hu=tr["h_u"][:], hl=tr["h_l"][:], f=f)

def at(r, key, t):
    k = int(np.argmin(np.abs(np.log(r["d"]["t"][1:] / t)))) + 1
    return r["d"][key][k], r["d"]["t"][k]

def prof(r, t):
    k = int(np.argmin(np.abs(np.log(np.maximum(r["t"], 1e-30) / t))))
    return r["t"][k], r["hu"][k], r["hl"][k]

a, b = load(sys.argv[1]), load(sys.argv[2])
names = ("alpha=1", "alpha=10")
print("stage times  t_12 / t_23 / t_34:")
for n, r in zip(names, (a, b)):
    s = r["st"]
    print(f"  {n:9s} {s['stage_t_12']:.3g} / {s['stage_t_23']:.3g} / {s['stage_t_34']:.3g}  (steps {s['steps']:.0f})")
keys = ("min_h_l", "max_h_l", "x_c", "below_spill", "inside_crests", "outside_crests", "liquid_extent", "yielded_length")
print("at the end of stage 1 (each run's own t_12):")
for n, r in zip(names, (a, b)):
    t12 = r["st"]["stage_t_12"]
    vals = " ".join(f"{k}={at(r, k, t12)[0]:.4f}" for k in keys)
    print(f"  {n:9s} t={at(r, 'min_h_l', t12)[1]:.3g}: erosion 1-min_h_l={1-at(r, 'min_h_l', t12)[0]:.4f} {vals}")
for t in (0.1, 1.0, 16.0, 100.0, 1000.0, 1e4, 1e5):
    print(f"t = {t:g}:")
    for n, r in zip(names, (a, b)):
        print(f"  {n:9s} " + " ".join(f"{k}={at(r, k, t)[0]:.4f}" for k in keys))
print("peak of max_h_l (break-off at t_23):")
for n, r in zip(names, (a, b)):
    m = r["d"]["max_h_l"]; k = int(np.argmax(m))
    print(f"  {n:9s} peak {m[k]:.4f} at t = {r['d']['t'][k]:.3g}; final {m[-1]:.4f}")
print("same alpha*t (stage 2-4 time scale 1/alpha): alpha=10 at t against alpha=1 at 10 t")
for t in (10.0, 100.0, 1000.0, 1e4):
    print(f"  a1 t={10*t:g} / a10 t={t:g}: below_spill {at(a,'below_spill',10*t)[0]:.4f} / {at(b,'below_spill',t)[0]:.4f}, outside {at(a,'outside_crests',10*t)[0]:.4f} / {at(b,'outside_crests',t)[0]:.4f}, max_h_l {at(a,'max_h_l',10*t)[0]:.4f} / {at(b,'max_h_l',t)[0]:.4f}")
print("rigid remnant at t = 1e5 (x > 0):")
rem = []
for n, r in zip(names, (a, b)):
    t, hu, hl = prof(r, 1e5)
    x = r["x"]; dx = x[1] - x[0]; p = x > 0
    xp, hlp, hup = x[p], hl[p], hu[p]
    k = int(np.argmax(hlp)); j = int(np.argmin(hlp))
    cap = np.sum(np.maximum(hlp[k] - hlp[:k+1], 0))*dx*2
    ero = np.sum(np.maximum(1 - hlp, 0))*dx*2
    print(f"  {n:9s} t={t:g}: basin capacity below the crest (both sides) {cap:.4f}, eroded grain volume {ero:.4f}")
    print(f"  {n:9s} t={t:g}: crest h_l={hlp[k]:.4f} at x={xp[k]:.3f}; min h_l={hlp[j]:.4f} at x={xp[j]:.3f}; "
          f"grains moved out (h_l>1) {np.sum(np.maximum(hlp-1,0))*dx:.4f}; pond depth at centre H={hup[0]+hlp[0]:.4f}")
    rem.append(hl)
dx = a["x"][1] - a["x"][0]
print(f"  L1 |h_l(alpha=1) - h_l(alpha=10)| over x>0 at t=1e5: {np.sum(np.abs(rem[0]-rem[1])[a['x']>0])*dx:.4f}")
for t in (0.1, 0.158, 1.0, 16.0):
    for n, r in zip(names, (a, b)):
        tt, hu, hl = prof(r, t); x = r["x"]; dx = x[1]-x[0]
        print(f"  {n:9s} t={tt:.3g}: eroded grain volume {np.sum(np.maximum(1-hl,0))*dx:.4f}, raised {np.sum(np.maximum(hl-1,0))*dx:.4f}")
    _, _, h1 = prof(a, t); _, _, h10 = prof(b, t)
    print(f"  L1 |h_l diff| at t={t:g}: {np.sum(np.abs(h1-h10)[a['x']>0])*dx:.4f}")
