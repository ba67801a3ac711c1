#!/usr/bin/env python3
"""The limits of the density-ratio model (docs/theory/density-ratio.md, section 4).

1. r = 1 reduces to (2.11)-(2.12): symbolic check of the integrals, and numbers.
2. h_u -> 0: μ through the bed -> G = r H_x + (1 - r) h_l,x; continuity of the granular flux
   across the edge of the liquid fixes the jumps [h_l,x] = r h_u,x and [H_x] = (r - 1) h_u,x.
3. Rigid bed (F = 0): Q_u = -r α h_u³ H_x; Huppert's similarity solution with α -> r α,
   and the constant η_f.

Run:  python3 validation/density/limits.py
"""
import math
import os
import sys

import numpy as np
from scipy.special import beta as Beta

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from flux_reference import Column, flux_closed, flux_paper, flux_quad  # noqa: E402


def r_equals_one():
    print("1. r = 1: the integrals of the theory note against (2.11)-(2.12)")
    try:
        import sympy as sp
    except ImportError:
        sp = None
    if sp is not None:
        s, hu, hl = sp.symbols("s h_u h_l", positive=True)
        ui = -3 * sp.integrate(sp.sqrt(hu + s), (s, 0, hl))
        ql = -3 * sp.integrate(s * sp.sqrt(hu + s), (s, 0, hl))
        H = hu + hl
        ql_paper = -sp.Rational(2, 5) * (H ** sp.Rational(3, 2) * (3 * hl - 2 * hu)
                                         + 2 * hu ** sp.Rational(5, 2))
        qu_paper = -2 * (H ** sp.Rational(3, 2) * hu - hu ** sp.Rational(5, 2))
        print("   sympy: Q_l/F - (2.11)/F =", sp.simplify(ql - ql_paper),
              ";  h_u u_i/F - (2.12 granular part)/F =", sp.simplify(hu * ui - qu_paper))
    else:
        print("   (sympy not installed: symbolic step skipped; pip install sympy)")
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(100):
        h_u, h_l = rng.uniform(1e-4, 2), rng.uniform(1e-3, 1.5)
        H_x, h_l_x = rng.uniform(-1, 1), rng.uniform(-1.5, 1.5)
        mu_s = rng.choice([0.0, 0.25])
        c = flux_closed(h_u, h_l, H_x, h_l_x, 1.0, mu_s, 1.0)
        p = flux_paper(h_u, h_l, H_x, mu_s, 1.0, 0.0)
        worst = max(worst, max(abs(c[1] - p[1]), abs(c[2] - p[2])) / max(abs(p[1]), abs(p[2]), 1e-300))
    print(f"   closed form (δ = 0) at r = 1 against (2.11)-(2.12), 100 random states, any "
          f"h_l,x: worst relative difference {worst:.1e}")


def thin_liquid():
    print("2. h_u -> 0: μ(s) = G + (H_x - G) c/(c + s) -> G outside a layer of depth ~ c = r h_u")
    r, H_x, h_l_x, h_l = 2.0, -0.4, -0.1, 1.0
    G = r * H_x + (1 - r) * h_l_x
    for h_u in (1e-2, 1e-4, 1e-6):
        col = Column(h_u, h_l, H_x, h_l_x, r)
        print(f"   r = {r}, H_x = {H_x}, h_l,x = {h_l_x}, h_u = {h_u:g}: μ(0) = {col.mu(0.0):+.4f}, "
              f"μ(10 c) = {col.mu(10 * col.c):+.4f}, μ(h_l) = {col.mu(h_l):+.6f}; G = {G:+.4f}")
    # the edge: liquid on the left with h_u,x = -θ; continuity of Q_l fixes h_l,x on the right
    print("   edge of the liquid (liquid at x < x_e with slope h_u,x < 0, bed yields on both sides):")
    mu_s, h_l = 0.25, 1.0
    for r in (0.5, 1.0, 2.0):
        h_ux = -0.5
        h_lx_in = -0.1
        H_x_in = h_ux + h_lx_in
        h_lx_out = h_lx_in + r * h_ux  # [h_l,x] = r h_u,x
        H_x_out = h_lx_out
        ql_in = flux_quad(1e-10, h_l, H_x_in, h_lx_in, r, mu_s, 1.0, 0.0)[1]
        ql_out = flux_quad(0.0, h_l, H_x_out, h_lx_out, r, mu_s, 1.0, 0.0)[1]
        print(f"   r = {r}: h_u,x = {h_ux}, h_l,x(in) = {h_lx_in}: H_x(in) = {H_x_in:+.3f}, "
              f"H_x(out) = {H_x_out:+.3f}, [H_x] = {H_x_out - H_x_in:+.3f} = (r - 1) h_u,x; "
              f"Q_l(in) = {ql_in:+.6e}, Q_l(out) = {ql_out:+.6e}")
    # stage 2 at the right edge: H_x(out) = -μ_s; upstream slope |H_x(in)| = |-μ_s - (r-1) h_u,x|
    print("   right edge with the levee just yielding (H_x(out) = -μ_s = -0.25) and h_u,x = -0.2:")
    for r in (0.25, 0.5, 1.0, 2.0, 4.0):
        H_in = -mu_s - (r - 1) * (-0.2)
        print(f"     r = {r}: H_x just upstream = {H_in:+.3f} (|H_x| {'>' if abs(H_in) > mu_s else '<' if abs(H_in) < mu_s else '='} μ_s)")


def huppert():
    print("3. rigid bed: ∂_t h_u = ∂_x(r α h_u³ ∂_x h_u) on a flat bed; Huppert (1982) with κ = r α:")
    I = Beta(0.5, 4.0 / 3.0)  # ∫_{-1}^{1} (1 - y²)^{1/3} dy
    eta_f = ((10.0 / 3.0) ** (1.0 / 3.0) / I) ** 0.6
    print(f"   η_f = [(10/3)^(1/3) / B(1/2, 4/3)]^(3/5) = {eta_f:.7f}")
    print("   x_f(t) = η_f (κ V³ t)^(1/5),  h_u = (V²/(κ t))^(1/5) (3/10)^(1/3) (η_f² - η²)^(1/3),"
          "  η = x/(κ V³ t)^(1/5)")
    for r in (0.25, 0.5, 1.0, 2.0, 4.0):
        print(f"   r = {r}: front at t = 1 (V = 1, α = 1): x_f = {eta_f * r ** 0.2:.6f}; "
              f"the r = 1 profile is reached at t = {1 / r:g} (time scales with 1/r, length "
              f"with r^(1/5))")
    # mass check of the profile
    V, kappa, t = 1.0, 2.0, 1.0
    xf = eta_f * (kappa * V**3 * t) ** 0.2
    x = np.linspace(-xf, xf, 200001)
    eta = x / (kappa * V**3 * t) ** 0.2
    h = (V**2 / (kappa * t)) ** 0.2 * (0.3) ** (1 / 3) * np.clip(eta_f**2 - eta**2, 0, None) ** (1 / 3)
    print(f"   volume of the κ = 2 profile (trapezoid, 2e5 cells): {np.trapezoid(h, x):.6f}")


if __name__ == "__main__":
    r_equals_one()
    thin_liquid()
    huppert()
