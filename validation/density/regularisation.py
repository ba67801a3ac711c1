#!/usr/bin/env python3
"""An optional regularisation for r > 1: interfacial tension (docs/theory/density-ratio.md,
section 7). Not a default.

With tensions γ_t on the free surface and γ_i on the liquid-bed interface, the driving
gradients of the fluxes become

    X = r H_x - B_t H_xxx,     Y = (1 - r) h_l,x - B_i h_l,xxx,
    B_t = γ_t / (Δρ_l g L²),   B_i = γ_i / (Δρ_l g L²),

and N(s) = h_u X + s (X + Y), Q_u = h_u u_i - α h_u³ X. Linearised about a state, a Fourier
mode exp(ikx + σt) has σ = -k² × eigenvalue of

    M(k) = [a K_X | a K_X + b K_Y],   a = r + B_t k²,  b = 1 - r + B_i k²,

with K_X = -∂Q/∂X, K_Y = -∂Q/∂Y, and det M = a b det[K_X, K_Y], det[K_X, K_Y] > 0 where the
bed yields. So waves with k² > (r - 1)/B_i are damped: the growth rate is bounded and the
problem is well posed; longer waves still grow (the instability is physical).

Run:  python3 validation/density/regularisation.py
"""
import math
import os
import sys

import numpy as np
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from wellposedness import weights_mu0  # noqa: E402


def K_vectors(J, h_u, alpha):
    J0, J1, J2 = J
    KX = np.array([3 * h_u * (h_u * J0 + J1) + alpha * h_u**3, 3 * (h_u * J1 + J2)])
    KY = np.array([3 * h_u * J1, 3 * J2])
    return KX, KY


def flux_XY(h_u, h_l, X, Y, r):
    """(Q_u, Q_l) at μ_s = 0 (F(μ) = μ) with the driving gradients X, Y, α = 1, by quad."""
    c = r * h_u
    N = lambda s: h_u * X + s * (X + Y)
    g = lambda s: N(s) / math.sqrt(c + s)  # √P F(N/P) with F(μ) = μ
    ui = -3 * quad(g, 0, h_l, epsabs=0, epsrel=1e-13)[0]
    ql = -3 * quad(lambda s: s * g(s), 0, h_l, epsabs=0, epsrel=1e-13)[0]
    return np.array([h_u * ui - h_u**3 * X, ql])


def M_of_k(k, KX, KY, r, Bt, Bi):
    a, b = r + Bt * k * k, 1 - r + Bi * k * k
    return np.column_stack([a * KX, a * KX + b * KY])


def growth(k, KX, KY, r, Bt, Bi):
    ev = np.linalg.eigvals(M_of_k(k, KX, KY, r, Bt, Bi)).real
    return -k * k * ev.min()


def main():
    h_u, h_l, r, alpha = 0.5, 1.0, 2.0, 1.0
    J = weights_mu0(r * h_u, h_l)
    KX, KY = K_vectors(J, h_u, alpha)
    # check K against finite differences of the flux in X and Y
    X0, Y0, e = 0.3, -0.1, 1e-6
    KXn = -(flux_XY(h_u, h_l, X0 + e, Y0, r) - flux_XY(h_u, h_l, X0 - e, Y0, r)) / (2 * e)
    KYn = -(flux_XY(h_u, h_l, X0, Y0 + e, r) - flux_XY(h_u, h_l, X0, Y0 - e, r)) / (2 * e)
    print(f"1. K_X, K_Y at h_u = {h_u}, h_l = {h_l}, r = {r}, μ_s = 0, α = 1: "
          f"K_X = {KX.round(6)}, K_Y = {KY.round(6)}; against finite differences of the "
          f"flux: {max(abs(KX - KXn).max(), abs(KY - KYn).max()):.1e}; "
          f"det[K_X, K_Y] = {np.linalg.det(np.column_stack([KX, KY])):.5f}")
    D = M_of_k(0.0, KX, KY, r, 0, 0)
    print(f"   M(0) = D: eigenvalues {np.sort(np.linalg.eigvals(D).real).round(5)} "
          f"(wellposedness.py: -0.095461, 4.6910)")

    print("2. dispersion relation σ(k) of the unstable branch, B_t = B_i = B:")
    print("   B        k_c = √((r-1)/B)  k_* (max growth)  √((r-1)/(2B))  σ_max       "
          "λ_* = 2π/k_*   Δx for 8 cells per λ_*")
    for B in (1e-4, 1e-3, 1e-2):
        kc = math.sqrt((r - 1) / B)
        res = minimize_scalar(lambda k: -growth(k, KX, KY, r, B, B), bounds=(1e-3, kc),
                              method="bounded", options={"xatol": 1e-10})
        ks, smax = res.x, -res.fun
        # stability just above k_c
        above = growth(1.01 * kc, KX, KY, r, B, B)
        est = (r - 1) ** 2 / (4 * B) * np.linalg.det(np.column_stack([KX, KY])) / (KX[0] + KX[1])
        print(f"   {B:<8g} {kc:<17.4g} {ks:<17.4g} {math.sqrt((r - 1) / (2 * B)):<14.4g} "
              f"{smax:<11.4g} {2 * math.pi / ks:<14.4g} {2 * math.pi / ks / 8:.4g}"
              f"   (σ(1.01 k_c) = {above:.2e}; small-b estimate of σ_max {est:.4g})")
    # B_t alone does not help: with B_i = 0 the growth is unbounded
    s1 = growth(1e2, KX, KY, r, 1e-2, 0.0)
    s2 = growth(1e3, KX, KY, r, 1e-2, 0.0)
    print(f"   B_t = 1e-2, B_i = 0: σ(k = 100) = {s1:.4g}, σ(k = 1000) = {s2:.4g} "
          f"(still ∝ k²: free-surface tension alone does not regularise)")

    print("3. the sulphide of §4: γ = 0.3 N/m, contact angle 150°, L = 1 m, g = 9.81")
    gamma, theta, g, L = 0.3, math.radians(150.0), 9.81, 1.0
    for phiA in (0.5, 0.64):
        gi = gamma * ((1 - phiA) - phiA * math.cos(theta))
        print(f"   interface tension of a non-wetting liquid on a mush with solid area "
              f"fraction {phiA}: γ_i = γ[(1 - φ) - φ cos θ] = {gi:.3f} N/m")
    gi = gamma * ((1 - 0.6) - 0.6 * math.cos(theta))
    for drl in (200.0, 300.0, 400.0):
        B = gi / (drl * g * L**2)
        rr = 1000.0 / drl
        Tg = 3 * 1.0 * math.sqrt(4e-4) / math.sqrt(drl * g * L)
        print(f"   Δρ_l = {drl:.0f} kg/m³ (assumed): r = {rr:.2f}, B_i = {B:.2e}, "
              f"k_c = {math.sqrt((rr - 1) / B):.0f}/L, cut-off wavelength 2π/k_c = "
              f"{2 * math.pi / math.sqrt((rr - 1) / B) * 100:.1f} cm, fastest-growing "
              f"≈ {2 * math.pi * math.sqrt(2 * B / (rr - 1)) * 100:.1f} cm (Δx for 8 cells: "
              f"{2 * math.pi * math.sqrt(2 * B / (rr - 1)) / 8:.4f} L); T_g = {Tg * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
