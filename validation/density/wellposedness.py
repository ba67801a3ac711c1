#!/usr/bin/env python3
"""Well-posedness of the two-layer model with a density ratio r = Δρ_u/Δρ_l
(docs/theory/density-ratio.md, section 6).

Frozen-coefficient linearisation: at a state (h_u, h_l) with gradients (H_x, h_l,x), the flux
Q = (Q_u, Q_l) responds to a change of the gradients as δQ = -D δ(h_u,x, h_l,x), with

    D_ij = -∂Q_i/∂(∂_x h_j),   so that   ∂_t δh = D ∂_xx δh + (lower order).

The system is (Petrovskii) well posed where both eigenvalues of D are >= 0 and ill posed
(short waves grow like exp(|λ_min| k² t)) where one is negative.

Result (section 6 of the note): with the weights J_k = ∫_0^{h_l} F'(μ(s)) s^k / √P(s) ds,

    D_uu = 3 r h_u (h_u J0 + J1) + r α h_u³
    D_ul = 3 r h_u² J0 + 3 h_u J1 + r α h_u³
    D_lu = 3 r (h_u J1 + J2)
    D_ll = 3 r h_u J1 + 3 J2
    det D = 3 r h_u² (1 - r) [3 (J0 J2 - J1²) + α h_u J2],

D_ul, D_lu >= 0 so the eigenvalues are real, tr D > 0, and J0 J2 >= J1² (Cauchy-Schwarz), so
sign(λ_min) = sign(1 - r) wherever any part of the bed under the liquid yields.

This script checks that against finite differences of the reference fluxes
(flux_reference.py), recomputes the eigenvalue table at μ_s = 0, maps λ_min over states, and
draws docs/figures/density-ratio-illposed.png.

Run:  python3 validation/density/wellposedness.py            (table, checks, figure)
      python3 validation/density/wellposedness.py --no-figure
"""
import argparse
import math
import os
import sys

import numpy as np
from scipy.integrate import quad

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from flux_reference import Column, flux_closed, flux_quad, yield_fn_prime  # noqa: E402

FIG = os.path.normpath(os.path.join(HERE, "..", "..", "docs", "figures",
                                    "density-ratio-illposed.png"))


# --------------------------------------------------------------------------------------
# the weights J_k and D


def weights_closed(h_u, h_l, H_x, h_l_x, r, mu_s):
    """J_0, J_1, J_2 for the unregularised F (F' = 1 where |μ| > μ_s, else 0): sums over the
    yielded pieces of 2∫(q² - c)^k dq, q = √(c + s)."""
    col = Column(h_u, h_l, H_x, h_l_x, r)
    c = col.c
    edges = [0.0] + col.yield_points(mu_s) + [h_l]
    J = np.zeros(3)
    for sa, sb in zip(edges[:-1], edges[1:]):
        if abs(col.mu(0.5 * (sa + sb))) <= mu_s:
            continue
        qa, qb = math.sqrt(c + sa), math.sqrt(c + sb)
        d1, d3, d5 = qb - qa, (qb**3 - qa**3) / 3, (qb**5 - qa**5) / 5
        J += 2 * np.array([d1, d3 - c * d1, d5 - 2 * c * d3 + c * c * d1])
    return J


def weights_mu0(c, h_l):
    """μ_s = 0 (F' = 1): J_k in closed form in c = r h_u and h_l."""
    q0, q1 = math.sqrt(c), math.sqrt(c + h_l)
    J0 = 2 * (q1 - q0)
    J1 = (2 / 3) * ((h_l - 2 * c) * q1 + 2 * c * q0)
    J2 = (2 / 15) * ((3 * h_l**2 - 4 * c * h_l + 8 * c * c) * q1 - 8 * c * c * q0)
    return np.array([J0, J1, J2])


def weights_quad(h_u, h_l, H_x, h_l_x, r, mu_s, delta):
    """J_k with the regularised F_δ' (adaptive quadrature; for the δ > 0 checks)."""
    import warnings
    from scipy.integrate import IntegrationWarning
    warnings.simplefilter("ignore", IntegrationWarning)  # F_δ' is a 1/√δ-wide spike
    col = Column(h_u, h_l, H_x, h_l_x, r)
    pts = [p for p in col.yield_points(mu_s)]
    if mu_s > 0 and delta > 0:
        w = math.sqrt(delta)
        for k in (1, 10, 100):
            for m in (mu_s + k * w, mu_s - k * w, -mu_s + k * w, -mu_s - k * w):
                pts += col.s_of_mu(m)
    edges = [0.0] + sorted(set(pts)) + [h_l]
    J = np.zeros(3)
    for kk in range(3):
        for a, b in zip(edges[:-1], edges[1:]):
            J[kk] += quad(lambda s: yield_fn_prime(col.mu(s), mu_s, delta) * s**kk
                          / math.sqrt(col.P(s)), a, b, epsabs=0, epsrel=1e-12, limit=400)[0]
    return J


def diffusion_from_weights(J, h_u, r, alpha):
    J0, J1, J2 = J
    uu = 3 * r * h_u * (h_u * J0 + J1) + r * alpha * h_u**3
    ul = 3 * r * h_u**2 * J0 + 3 * h_u * J1 + r * alpha * h_u**3
    lu = 3 * r * (h_u * J1 + J2)
    ll = 3 * r * h_u * J1 + 3 * J2
    return np.array([[uu, ul], [lu, ll]])


def det_from_weights(J, h_u, r, alpha):
    J0, J1, J2 = J
    return 3 * r * h_u**2 * (1 - r) * (3 * (J0 * J2 - J1 * J1) + alpha * h_u * J2)


def eig_pair(D, det=None):
    """(λ_min, λ_max) of the real 2×2 D with D_ul D_lu >= 0, without cancellation:
    λ_max = (tr + √disc)/2, λ_min = det/λ_max."""
    (uu, ul), (lu, ll) = D
    tr = uu + ll
    disc = (uu - ll) ** 2 + 4 * ul * lu
    lmax = 0.5 * (tr + math.sqrt(max(disc, 0.0)))
    if det is None:
        det = uu * ll - ul * lu
    lmin = det / lmax if lmax > 0 else 0.0
    return lmin, lmax


def diffusion_fd(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta=0.0, eps=1e-6):
    """D by central differences of the reference fluxes in the two gradients.
    δ = 0: the exact closed form; δ > 0: the adaptive-quadrature reference."""
    if delta == 0.0:
        f = lambda a, b: np.array(flux_closed(h_u, h_l, a, b, r, mu_s, alpha))
    else:
        f = lambda a, b: np.array(flux_quad(h_u, h_l, a, b, r, mu_s, alpha, delta)[:3])
    # h_u,x -> H_x = h_u,x + h_l,x moves, h_l,x fixed; h_l,x -> both H_x and h_l,x move
    dQ_du = (f(H_x + eps, h_l_x) - f(H_x - eps, h_l_x)) / (2 * eps)
    dQ_dl = (f(H_x + eps, h_l_x + eps) - f(H_x - eps, h_l_x - eps)) / (2 * eps)
    # rows u, l from (u_i, Q_l, Q_u): index 2 is Q_u, 1 is Q_l
    return -np.array([[dQ_du[2], dQ_dl[2]], [dQ_du[1], dQ_dl[1]]])


def face_test(h_u, h_l, H_x, h_l_x, r, mu_s, alpha):
    """The per-face test of the note (section 6.4), unregularised weights.
    Returns (yielded, det D, λ_min, λ_max)."""
    col = Column(h_u, h_l, H_x, h_l_x, r)
    yielded = h_l > 0 and max(abs(col.mu_top()), abs(col.mu_base())) > mu_s
    if not yielded:
        J = np.zeros(3)
    elif mu_s == 0.0:
        J = weights_mu0(col.c, h_l)
    else:
        J = weights_closed(h_u, h_l, H_x, h_l_x, r, mu_s)
    D = diffusion_from_weights(J, h_u, r, alpha)
    det = det_from_weights(J, h_u, r, alpha)
    lmin, lmax = eig_pair(D, det)
    return yielded, det, lmin, lmax


# --------------------------------------------------------------------------------------
# the μ_s = 0 table


def table_mu0(rs=(0.25, 0.5, 0.9, 1.0, 1.1, 2.0, 3.0, 4.0), aa=(0.05, 0.5, 1.0), alpha=1.0):
    print("A. μ_s = 0 (whole bed yields), h_l = 1, α = 1: eigenvalues (λ_min, λ_max) of D "
          "at h_u = a, from the closed-form weights")
    print("   r      " + "".join(f"a = {a:<22}" for a in aa))
    out = {}
    for r in rs:
        cells = []
        for a in aa:
            J = weights_mu0(r * a, 1.0)
            D = diffusion_from_weights(J, a, r, alpha)
            lmin, lmax = eig_pair(D, det_from_weights(J, a, r, alpha))
            out[(r, a)] = (lmin, lmax)
            cells.append(f"{lmin:+.4e} {lmax:.4e}   ")
        print(f"   {r:<6} " + "".join(cells))
    # the same from the numerical eigenvalues of finite-difference D (independent path)
    worst = 0.0
    for r in rs:
        for a in aa:
            D = diffusion_fd(a, 1.0, 0.3, -0.2, r, 0.0, alpha)  # μ_s = 0: D is slope-free
            ev = np.sort(np.linalg.eigvals(D).real)
            lmin, lmax = out[(r, a)]
            worst = max(worst, abs(ev[0] - lmin) / lmax, abs(ev[1] - lmax) / lmax)
    print(f"   finite-difference D (flux_closed, arbitrary slopes) agrees: worst |Δλ|/λ_max "
          f"{worst:.1e}")
    print("   the three rows r = 0.5, 1, 2 rounded to 3 significant figures:")
    for r in (0.5, 1.0, 2.0):
        print(f"   r = {r:<4} " + "   ".join(
            f"{_sig(out[(r, a)][0])}, {_sig(out[(r, a)][1])}" for a in aa))
    return out


def _sig(x, n=3):
    if x == 0 or abs(x) < 1e-14:
        return "0"
    return f"{x:#.{n}g}"


def det_formula_mu0(r, a, alpha=1.0):
    """det D / (1 - r) at μ_s = 0, h_l = 1: positive for all r > 0, a > 0."""
    J = weights_mu0(r * a, 1.0)
    return 3 * r * a * a * (3 * (J[0] * J[2] - J[1] ** 2) + alpha * a * J[2])


# --------------------------------------------------------------------------------------
# checks over a map of states


def check_weights_against_fd(n=300, seed=3):
    rng = np.random.default_rng(seed)
    worst = 0.0
    worst_det = 0.0
    for _ in range(n):
        r = math.exp(rng.uniform(math.log(0.25), math.log(4)))
        h_u = math.exp(rng.uniform(math.log(1e-3), math.log(2)))
        h_l = rng.uniform(0.2, 1.5)
        mu_s = rng.choice([0.0, 0.125, 0.25, 0.35])
        alpha = rng.choice([0.1, 1.0, 10.0])
        H_x, h_l_x = rng.uniform(-1, 1), rng.uniform(-1.5, 1.5)
        col = Column(h_u, h_l, H_x, h_l_x, r)
        # keep the finite differences off the yield boundary
        if mu_s > 0 and min(abs(abs(col.mu_top()) - mu_s), abs(abs(col.mu_base()) - mu_s)) < 1e-3:
            continue
        J = weights_closed(h_u, h_l, H_x, h_l_x, r, mu_s)
        D = diffusion_from_weights(J, h_u, r, alpha)
        Dn = diffusion_fd(h_u, h_l, H_x, h_l_x, r, mu_s, alpha)
        sc = np.abs(D).max() + 1e-300
        worst = max(worst, np.abs(D - Dn).max() / sc)
        det = det_from_weights(J, h_u, r, alpha)
        worst_det = max(worst_det, abs(det - np.linalg.det(D)) / sc**2)
    print(f"B. D from the weights J_k against finite differences of the exact δ = 0 flux, {n} "
          f"random states (partial yield, sign changes of N): worst |ΔD|/max|D| {worst:.1e}; "
          f"det formula against det(D): {worst_det:.1e} (relative to max|D|²)")


def check_regularised(seed=5, n=60):
    """δ = 1e-9: D from the regularised weights against finite differences of the quad
    reference, and the size of λ_min on rigid columns (the creep of F_δ)."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    rigid_min = 0.0
    for _ in range(n):
        r = math.exp(rng.uniform(math.log(0.25), math.log(4)))
        h_u = math.exp(rng.uniform(math.log(1e-2), math.log(2)))
        h_l = rng.uniform(0.3, 1.5)
        mu_s, alpha, delta = 0.25, 1.0, 1e-9
        H_x, h_l_x = rng.uniform(-0.6, 0.6), rng.uniform(-0.8, 0.8)
        col = Column(h_u, h_l, H_x, h_l_x, r)
        if min(abs(abs(col.mu_top()) - mu_s), abs(abs(col.mu_base()) - mu_s)) < 1e-3:
            continue
        J = weights_quad(h_u, h_l, H_x, h_l_x, r, mu_s, delta)
        D = diffusion_from_weights(J, h_u, r, alpha)
        Dn = diffusion_fd(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta=delta, eps=1e-5)
        worst = max(worst, np.abs(D - Dn).max() / np.abs(D).max())
        if max(abs(col.mu_top()), abs(col.mu_base())) < mu_s and r > 1:
            lmin, _ = eig_pair(D, det_from_weights(J, h_u, r, alpha))
            rigid_min = min(rigid_min, lmin)
    print(f"C. δ = 1e-9: D from the regularised weights against finite differences of the quad "
          f"reference: worst |ΔD|/max|D| {worst:.1e}; most negative λ_min on a rigid column "
          f"(r > 1, |μ| < μ_s - 1e-3 at both ends): {rigid_min:.1e}")


def map_states():
    """Sign of λ_min (from finite differences of the exact δ = 0 flux, the independent path)
    over a grid of states, against the criterion  r > 1 and yielded  (section 6.3)."""
    rs = [0.25, 0.5, 0.8, 0.95, 1.0, 1.05, 1.25, 2.0, 4.0]
    mus = [0.0, 0.125, 0.25, 0.35]
    aa = [1e-3, 0.05, 0.2, 0.5, 1.0, 2.0]
    sl = np.linspace(-3, 3, 13)  # slopes in units of μ_s (of 0.25 when μ_s = 0)
    n = bad = n_ill = n_yield = 0
    tol_zero = 1e-9
    for r in rs:
        for mu_s in mus:
            unit = mu_s if mu_s > 0 else 0.25
            for a in aa:
                for sH in sl:
                    for sL in sl:
                        H_x, h_l_x = sH * unit, sL * unit + 0.0123 * unit  # off grid lines
                        col = Column(a, 1.0, H_x, h_l_x, r)
                        if mu_s > 0 and min(abs(abs(col.mu_top()) - mu_s),
                                            abs(abs(col.mu_base()) - mu_s)) < 1e-4:
                            continue
                        D = diffusion_fd(a, 1.0, H_x, h_l_x, r, mu_s, 1.0)
                        ev = np.linalg.eigvals(D)
                        lmin = ev.real.min()
                        scale = np.abs(ev).max()
                        yielded = max(abs(col.mu_top()), abs(col.mu_base())) > mu_s
                        n += 1
                        n_yield += yielded
                        predicted_ill = r > 1 and yielded
                        n_ill += predicted_ill
                        observed_ill = lmin < -tol_zero * scale
                        if predicted_ill != observed_ill:
                            bad += 1
                        if abs(ev.imag).max() > 1e-12 * scale:
                            bad += 1
    print(f"D. map: {n} states (r in {rs}, μ_s in {mus}, h_u/h_l in {aa}, both slopes in "
          f"[-3, 3] μ_s): {n_yield} yield somewhere, {n_ill} predicted ill-posed (r > 1 and "
          f"yielded); states where the sign of λ_min (finite differences) or the reality of "
          f"the eigenvalues disagrees with the criterion: {bad}")


def neutral_r1(seed=9, n=200):
    rng = np.random.default_rng(seed)
    worst = 0.0
    worst_vec = 0.0
    for _ in range(n):
        h_u = math.exp(rng.uniform(math.log(1e-3), math.log(2)))
        h_l = rng.uniform(0.2, 1.5)
        mu_s = rng.choice([0.0, 0.25])
        H_x, h_l_x = rng.uniform(-1, 1), rng.uniform(-1.5, 1.5)
        D = diffusion_fd(h_u, h_l, H_x, h_l_x, 1.0, mu_s, 1.0)
        sc = np.abs(D).max()
        worst = max(worst, abs(np.linalg.det(D)) / sc**2)
        worst_vec = max(worst_vec, np.abs(D @ np.array([1.0, -1.0])).max() / sc)
    print(f"E. r = 1, {n} random states: |det D|/max|D|² ≤ {worst:.1e}; "
          f"|D (1, -1)|/max|D| ≤ {worst_vec:.1e} (the interface mode is neutral)")


def grid_growth(lmin, dx):
    """Growth rate and e-folding time of the grid-scale mode k = π/Δx."""
    sigma = abs(lmin) * (math.pi / dx) ** 2
    return sigma, 1.0 / sigma


# --------------------------------------------------------------------------------------
# figure


def figure(path=FIG):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 2, figsize=(11, 9))

    # (a) μ_s = 0: λ_min against r
    ax = axs[0, 0]
    rs = np.linspace(0.25, 4, 200)
    for a, col in ((0.05, "C0"), (0.5, "C1"), (1.0, "C2")):
        lm = []
        for r in rs:
            J = weights_mu0(r * a, 1.0)
            D = diffusion_from_weights(J, a, r, 1.0)
            lm.append(eig_pair(D, det_from_weights(J, a, r, 1.0))[0])
        ax.plot(rs, lm, color=col, label=f"h_u = {a}")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvspan(1, 4, color="r", alpha=0.08)
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_xlabel("r = Δρ_u / Δρ_l")
    ax.set_ylabel("λ_min of D")
    ax.set_title("(a) μ_s = 0, h_l = 1, α = 1: λ_min ∝ (1 − r)")
    ax.legend(loc="lower left")
    ax.text(2.3, 2e-3, "ill-posed (r > 1)", color="r")

    # (b), (c): slope plane at r = 2 and r = 0.5
    mu_s, a = 0.25, 0.5
    sH = np.linspace(-3, 3, 241)
    sL = np.linspace(-3, 3, 241)
    for ax, r, tag in ((axs[0, 1], 2.0, "(b)"), (axs[1, 0], 0.5, "(c)")):
        Z = np.zeros((len(sL), len(sH)))
        for i, y in enumerate(sL):
            for j, x in enumerate(sH):
                Z[i, j] = face_test(a, 1.0, x * mu_s, y * mu_s, r, mu_s, 1.0)[2]
        lim = np.abs(Z).max()
        pc = ax.pcolormesh(sH, sL, Z, cmap="RdBu", shading="auto",
                           norm=matplotlib.colors.SymLogNorm(linthresh=1e-4, vmin=-lim, vmax=lim))
        fig.colorbar(pc, ax=ax, label="λ_min of D (symlog)")
        # rigid parallelogram: |H_x| < μ_s and |μ_base| < μ_s
        c = r * a
        for m in (mu_s, -mu_s):
            ax.axvline(m / mu_s, color="k", lw=0.8)
            # μ_base = (c H_x + h_l G)/(c + h_l) = m, G = r H_x + (1 - r) h_l,x, h_l = 1
            xx = sH * mu_s
            yy = (m * (c + 1) - c * xx - r * xx) / (1 - r)
            ax.plot(sH, yy / mu_s, "k--", lw=0.8)
        ax.set_xlim(-3, 3)
        ax.set_ylim(-3, 3)
        ax.set_xlabel("H_x / μ_s")
        ax.set_ylabel("h_l,x / μ_s")
        word = "ill-posed outside the rigid parallelogram" if r > 1 else "well posed (λ_min ≥ 0)"
        ax.set_title(f"{tag} r = {r}, μ_s = {mu_s}, h_u = {a}, h_l = 1: {word}", fontsize=9)

    # (d) λ_min over (r, h_u) for a just-yielded stage-2-like column
    ax = axs[1, 1]
    rr = np.exp(np.linspace(np.log(0.25), np.log(4), 121))
    au = np.exp(np.linspace(np.log(1e-3), np.log(2), 121))
    Z = np.zeros((len(au), len(rr)))
    for i, a_ in enumerate(au):
        for j, r in enumerate(rr):
            Z[i, j] = face_test(a_, 1.0, -1.4 * mu_s, 0.0, r, mu_s, 1.0)[2]
    pc = ax.pcolormesh(rr, au, Z, cmap="RdBu", norm=matplotlib.colors.SymLogNorm(
        linthresh=1e-6, vmin=-np.abs(Z).max(), vmax=np.abs(Z).max()), shading="auto")
    fig.colorbar(pc, ax=ax, label="λ_min of D (symlog)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks([0.25, 0.5, 1, 2, 4])
    ax.set_xticklabels(["0.25", "0.5", "1", "2", "4"])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.axvline(1, color="k", lw=0.8)
    ax.set_xlabel("r")
    ax.set_ylabel("h_u (h_l = 1)")
    ax.set_title("(d) H_x = −1.4 μ_s, h_l,x = 0, μ_s = 0.25: λ_min ∝ (1 − r) h_u² (thin)",
                 fontsize=9)
    fig.suptitle("Linearised diffusion matrix D of the two-layer model with density ratio r: "
                 "negative λ_min = ill-posed", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {os.path.relpath(path)}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-figure", action="store_true")
    a = ap.parse_args()
    out = table_mu0()
    print("   det D/(1 - r) at μ_s = 0 (positive for every r, a):",
          ", ".join(f"r={r}, a={aa}: {det_formula_mu0(r, aa):.3e}"
                    for r in (0.5, 2.0) for aa in (0.05, 1.0)))
    for dx in (0.02, 0.01):
        s, te = grid_growth(out[(2.0, 0.5)][0], dx)
        print(f"   r = 2, h_u = 0.5, μ_s = 0: grid-scale mode k = π/Δx at Δx = {dx}: growth rate "
              f"{s:.3g}, e-folding time {te:.2e}")
    check_weights_against_fd()
    check_regularised()
    map_states()
    neutral_r1()
    # small-h_u scaling of λ_min (film): λ_min ≈ det/λ_max ∝ h_u²
    for hu in (1e-5, 1e-3, 1e-1):
        print(f"F. μ_s = 0, r = 2, h_l = 1, h_u = {hu:g}: λ_min = "
              f"{face_test(hu, 1.0, 0.3, 0.0, 2.0, 0.0, 1.0)[2]:.3e}")
    if not a.no_figure:
        figure()


if __name__ == "__main__":
    main()
