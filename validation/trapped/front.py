"""Liquid front of run files: liquid_extent over time and, on the final profile, the largest |x|
where h_u exceeds the film by 1e-4 / 1e-6 / 1e-7 (is the domain wide enough?).

usage: python3 front.py "DIR/*.h5" ..."""
import h5py, numpy as np, sys, glob
# Liquid front: largest |x| where h_u exceeds the film by thr (diagnostic uses 1e-3)
for fn in sorted(sum([glob.glob(a) for a in sys.argv[1:]], [])):
    f = h5py.File(fn, "r")
    d = f["diagnostics"]; t = d["t"][:]; le = d["liquid_extent"][:]; xc = d["x_c"][:]
    x = f["final/x"][:]; hu = f["final/h_u"][:]; hl = f["final/h_l"][:]
    film = 1e-5
    def ext(mask):
        return np.abs(x[mask]).max() if mask.any() else float('nan')
    row = " ".join(f"{ti:.0e}:{li:.2f}" for ti, li in zip(t, le))
    X = np.abs(x).max()
    print(f"{fn.split('/')[-1]:45s} X={X:.1f} liquid_extent(t) {row} | final: hu-film>1e-4 {ext(hu-film>1e-4):.2f} >1e-6 {ext(hu-film>1e-6):.2f} >1e-7 {ext(hu-film>1e-7):.2f} | x_c {xc[-1]:.2f} h_l-1>1e-6 {ext(np.abs(hl-1)>1e-6):.2f}  hu(wall)-film {hu[np.argmax(np.abs(x))]-film:.1e}")
