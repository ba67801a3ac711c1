"""below_spill recomputed from the final profile, and after averaging it over 2 and 4 cells
(sensitivity of the diagnostic to the output grid, which for a moving mesh is the uniform
grid of the same N).

usage: python3 coarsen.py "DIR/*.h5" ..."""
import h5py, numpy as np, sys, glob
# below_spill as levee computes it (src/analysis/diagnostics.rs), on the stored final profile
# and on it averaged over k cells: sensitivity of the diagnostic to the output grid.
def below_spill(x, hu, hl, film=1e-5, V=1.0):
    dx = x[1]-x[0]
    split = np.searchsorted(x, 0.0)
    L = np.argmax(hl[:split]); R = split + np.argmax(hl[split:])
    spill = min(hl[L], hl[R])
    liq = np.maximum(hu - film, 0)
    b = np.clip(spill - hl[L:R+1], 0, liq[L:R+1])
    return b.sum()*dx/V
for fn in sorted(sum([glob.glob(a) for a in sys.argv[1:]], [])):
    f = h5py.File(fn, "r")
    x = f["final/x"][:]; hu = f["final/h_u"][:]; hl = f["final/h_l"][:]
    V = 1.0
    out = [f"{below_spill(x,hu,hl):.5f} (file {f['diagnostics/below_spill'][-1]:.5f})"]
    for k in (2, 4):
        n = len(x)//k*k
        c = lambda v: v[:n].reshape(-1, k).mean(1)
        # keep symmetry: coarsen each half separately
        h = len(x)//2
        cx = np.concatenate([c(x[:h][::-1])[::-1], c(x[h:])]) if h % k == 0 else None
        if cx is None: continue
        ch = lambda v: np.concatenate([c(v[:h][::-1])[::-1], c(v[h:])])
        out.append(f"x{k}: {below_spill(cx, ch(hu), ch(hl)):.5f}")
    print(fn.split('/')[-1], f"dx={x[1]-x[0]:.4f}", " ".join(out))
