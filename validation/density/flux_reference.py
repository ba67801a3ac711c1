#!/usr/bin/env python3
"""Reference fluxes of the two-layer model with a density ratio r = Δρ_u/Δρ_l
(docs/theory/density-ratio.md, sections 3 and 5).

Dimensionless, lengths by the bed's initial thickness L, time by T_g of (2.10) with Δρ_l.
At one face state (h_u, h_l) with the gradients H_x and h_l,x:

    s    = depth below the liquid-bed interface, 0 <= s <= h_l
    P(s) = r h_u + s                              granular pressure / (Δρ_l g L)
    N(s) = r h_u H_x + s (r H_x + (1 - r) h_l,x)  minus the shear stress / (Δρ_l g L)
    u_i  = -3 ∫_0^{h_l} √P F(N/P) ds              interface velocity
    Q_l  = -3 ∫_0^{h_l} s √P F(N/P) ds            granular flux
    Q_u  = h_u u_i - r α h_u³ H_x                  liquid flux

F is levee's odd smooth yield function (src/model/physics/rheology.rs),
    F_δ(μ) = R(μ - μ_s) - R(-μ - μ_s),  R(a) = ½[a + √(a² + δ)],
and F(μ) = μ exactly when μ_s = 0. δ = 0 gives the unregularised (2.7),
F(μ) = sgn(μ) max(0, |μ| - μ_s).

Methods in this file:
  flux_quad        the reference: scipy.integrate.quad in s, with break points at the yield
                   points |μ(s)| = μ_s and at |μ(s)| = μ_s ± k√δ (k = 1, 10, 100), so that
                   the adaptive rule never has to find the regularised kink by itself.
  flux_mp          the same integrals by mpmath tanh-sinh at 30 digits (slow; a check on
                   flux_quad).
  flux_closed      the exact closed form for δ = 0 (section 5 of the theory note).
  flux_gl_soft     the form recommended for levee (section 5.3): F_δ integrated term by
                   term, each term's column split once at a smooth ("soft") yield point,
                   3-point Gauss-Legendre in q = √P on each piece.
  side_speeds      the KT local-speed terms of that form (section 5.3).
  flux_gl_split    Gauss-Legendre in q on the pieces between the exact yield points (a hard
                   split: accurate, but its Jacobian jumps when a yield point crosses an end).
  flux_gl_single   Gauss-Legendre in q = √P on the whole column (no split), for comparison.

Run:
    python3 validation/density/flux_reference.py            # writes flux_reference.csv
    python3 validation/density/flux_reference.py --check    # + mpmath check and accuracy of
                                                            #   the Gauss-Legendre forms
    python3 validation/density/flux_reference.py --state h_u h_l H_x h_l_x r mu_s alpha delta

flux_reference.csv: one row per random state, made by `write_csv` below (seed 20230727);
columns are listed in CSV_COLUMNS.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np
from scipy.integrate import quad

HERE = os.path.dirname(os.path.abspath(__file__))


# --------------------------------------------------------------------------------------
# yield function


def smooth_max0(a, delta):
    """R(a) = ½[a + √(a² + δ)], cancellation-free for a < 0 (as rheology.rs)."""
    if delta == 0.0:
        return max(a, 0.0)
    r = math.sqrt(a * a + delta)
    if a >= 0.0:
        return 0.5 * (a + r)
    return 0.5 * delta / (r - a)


def yield_fn(mu, mu_s, delta):
    """levee's F_δ(μ) = R(μ - μ_s) - R(-μ - μ_s); F(μ) = μ for μ_s = 0."""
    if mu_s == 0.0:
        return mu
    return smooth_max0(mu - mu_s, delta) - smooth_max0(-mu - mu_s, delta)


def yield_fn_prime(mu, mu_s, delta):
    """F_δ'(μ) (for the diffusion matrix); δ = 0 gives the indicator of |μ| > μ_s."""
    if mu_s == 0.0:
        return 1.0
    if delta == 0.0:
        return 1.0 if abs(mu) > mu_s else 0.0

    def dr(a):
        return 0.5 * (1.0 + a / math.sqrt(a * a + delta))

    return dr(mu - mu_s) + dr(-mu - mu_s)


# --------------------------------------------------------------------------------------
# the column


class Column:
    """μ(s) = N(s)/P(s) in the bed under one face state."""

    def __init__(self, h_u, h_l, H_x, h_l_x, r):
        self.h_u, self.h_l, self.H_x, self.h_l_x, self.r = h_u, h_l, H_x, h_l_x, r
        self.c = r * h_u  # P(0): the liquid's weight on the bed
        self.G = r * H_x + (1.0 - r) * h_l_x  # dN/ds
        self.A = self.c * H_x  # N(0)

    def N(self, s):
        return self.A + self.G * s

    def P(self, s):
        return self.c + s

    def mu(self, s):
        if self.c == 0.0:
            return self.G
        return (self.A + self.G * s) / (self.c + s)

    def mu_top(self):
        """μ at the interface (s = 0): H_x when h_u > 0, else G."""
        return self.H_x if self.c > 0.0 else self.G

    def mu_base(self):
        return self.mu(self.h_l)

    def s_of_mu(self, m):
        """Depths s in (0, h_l) where μ(s) = m (at most one: μ is a Möbius function of s)."""
        if self.c == 0.0 or self.h_l <= 0.0:
            return []
        f0, f1 = self.mu_top() - m, self.mu_base() - m
        if f0 * f1 >= 0.0:
            return []
        s = self.c * (self.H_x - m) / (m - self.G)
        return [s] if 0.0 < s < self.h_l else []

    def yield_points(self, mu_s):
        pts = []
        if mu_s > 0.0:
            for m in (mu_s, -mu_s):
                pts += self.s_of_mu(m)
        return sorted(pts)

    def sign_change(self):
        """Depth where N changes sign inside the layer, or None."""
        if self.G == 0.0:
            return None
        s = -self.A / self.G
        return s if 0.0 < s < self.h_l else None

    def yielded_fraction(self, mu_s, n=4001):
        s = np.linspace(0.0, self.h_l, n)
        if self.c == 0.0:
            return float(abs(self.G) > mu_s)
        mu = (self.A + self.G * s) / (self.c + s)
        return float(np.mean(np.abs(mu) > mu_s))


def liquid_flux(h_u, u_i, H_x, r, alpha):
    return h_u * u_i - r * alpha * h_u**3 * H_x


# --------------------------------------------------------------------------------------
# reference: adaptive quadrature in s


def break_points(col, mu_s, delta):
    pts = set(col.yield_points(mu_s))
    sc = col.sign_change()
    if sc is not None:
        pts.add(sc)
    if mu_s > 0.0 and delta > 0.0:
        w = math.sqrt(delta)
        for k in (1.0, 10.0, 100.0):
            for m in (mu_s + k * w, mu_s - k * w, -mu_s + k * w, -mu_s - k * w):
                pts.update(col.s_of_mu(m))
    return sorted(p for p in pts if 0.0 < p < col.h_l)


def flux_quad(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, tol=1e-13):
    """(u_i, Q_l, Q_u, error estimate of u_i, error estimate of Q_l)."""
    col = Column(h_u, h_l, H_x, h_l_x, r)
    if h_l <= 0.0:
        return 0.0, 0.0, liquid_flux(h_u, 0.0, H_x, r, alpha), 0.0, 0.0
    pts = break_points(col, mu_s, delta)
    edges = [0.0] + pts + [h_l]

    def g(s):
        return math.sqrt(col.P(s)) * yield_fn(col.mu(s), mu_s, delta)

    ui = ql = eu = el = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        v, e = quad(g, a, b, epsabs=0.0, epsrel=tol, limit=400)
        ui += v
        eu += e
        v, e = quad(lambda s: s * g(s), a, b, epsabs=0.0, epsrel=tol, limit=400)
        ql += v
        el += e
    ui, ql = -3.0 * ui, -3.0 * ql
    return ui, ql, liquid_flux(h_u, ui, H_x, r, alpha), 3.0 * eu, 3.0 * el


def flux_mp(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, dps=30):
    """The same integrals by mpmath tanh-sinh, at `dps` digits (inputs taken as exact)."""
    import mpmath as mp

    mp.mp.dps = dps
    col = Column(h_u, h_l, H_x, h_l_x, r)
    c = mp.mpf(r) * mp.mpf(h_u)
    A = c * mp.mpf(H_x)
    G = mp.mpf(r) * mp.mpf(H_x) + (1 - mp.mpf(r)) * mp.mpf(h_l_x)
    ms, dl = mp.mpf(mu_s), mp.mpf(delta)

    def R(a):
        return (a + mp.sqrt(a * a + dl)) / 2

    def F(mu):
        if mu_s == 0.0:
            return mu
        if delta == 0.0:
            return mp.sign(mu) * max(abs(mu) - ms, 0)
        return R(mu - ms) - R(-mu - ms)

    def g(s):
        P = c + s
        mu = G if c == 0 else (A + G * s) / P
        return mp.sqrt(P) * F(mu)

    edges = [mp.mpf(0)] + [mp.mpf(p) for p in break_points(col, mu_s, delta)] + [mp.mpf(h_l)]
    ui = -3 * mp.quad(g, edges)
    ql = -3 * mp.quad(lambda s: s * g(s), edges)
    qu = mp.mpf(h_u) * ui - mp.mpf(r) * mp.mpf(alpha) * mp.mpf(h_u) ** 3 * mp.mpf(H_x)
    return float(ui), float(ql), float(qu)


# --------------------------------------------------------------------------------------
# exact closed form for δ = 0 (theory note, section 5.2)


def q_pieces(col, mu_s):
    """The column split at its yield points, as [(q_a, q_b, s_a, s_b)] with q = √(c + s)."""
    edges = [0.0] + col.yield_points(mu_s) + [col.h_l]
    out = []
    for sa, sb in zip(edges[:-1], edges[1:]):
        out.append((math.sqrt(col.c + sa), math.sqrt(col.c + sb), sa, sb))
    return out


def flux_closed(h_u, h_l, H_x, h_l_x, r, mu_s, alpha):
    """Unregularised F (δ = 0): on a yielded piece with σ = sgn μ and β = G - σ μ_s,
    √P F(N/P) ds = 2(β q² + κ) dq, κ = c (H_x - G), so the integrals are polynomials in q."""
    col = Column(h_u, h_l, H_x, h_l_x, r)
    if h_l <= 0.0:
        return 0.0, 0.0, liquid_flux(h_u, 0.0, H_x, r, alpha)
    c, G = col.c, col.G
    kappa = c * (H_x - G)
    ui = ql = 0.0
    for qa, qb, sa, sb in q_pieces(col, mu_s):
        mid = col.mu(0.5 * (sa + sb))
        if abs(mid) <= mu_s:
            continue  # rigid piece
        beta = G - math.copysign(mu_s, mid)
        d1 = qb - qa
        d3 = (qb**3 - qa**3) / 3.0
        d5 = (qb**5 - qa**5) / 5.0
        ui += beta * d3 + kappa * d1
        ql += beta * d5 + (kappa - c * beta) * d3 - c * kappa * d1
    ui, ql = -6.0 * ui, -6.0 * ql
    return ui, ql, liquid_flux(h_u, ui, H_x, r, alpha)


# --------------------------------------------------------------------------------------
# Gauss-Legendre in q = √P (the form for the Rust flux)


def _gl_piece(col, mu_s, delta, qa, qb, sa, sb, x, w):
    """∫ 2q² F(μ) (1, s) dq over [q_a, q_b], nodes placed without cancellation:
    q_b - q_a = (s_b - s_a)/(q_a + q_b),  s_i = s_a + (q_i - q_a)(q_i + q_a)."""
    if sb <= sa:
        return 0.0, 0.0
    dq = (sb - sa) / (qa + qb)
    ui = ql = 0.0
    for xi, wi in zip(x, w):
        t = 0.5 * dq * (1.0 + xi)  # q_i - q_a
        q = qa + t
        s = sa + t * (q + qa)
        mu = col.G if col.c == 0.0 else (col.A + col.G * s) / (q * q)
        f = 2.0 * q * q * yield_fn(mu, mu_s, delta) * 0.5 * dq * wi
        ui += f
        ql += s * f
    return ui, ql


def flux_gl_split(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, n=3):
    col = Column(h_u, h_l, H_x, h_l_x, r)
    if h_l <= 0.0:
        return 0.0, 0.0, liquid_flux(h_u, 0.0, H_x, r, alpha)
    x, w = np.polynomial.legendre.leggauss(n)
    ui = ql = 0.0
    for qa, qb, sa, sb in q_pieces(col, mu_s):
        a, b = _gl_piece(col, mu_s, delta, qa, qb, sa, sb, x, w)
        ui += a
        ql += b
    ui, ql = -3.0 * ui, -3.0 * ql
    return ui, ql, liquid_flux(h_u, ui, H_x, r, alpha)


def flux_gl_soft(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, n=3, k=1.0):
    """The recommended form (theory note, section 5.3). F_δ = R(μ - μ_s) - R(-μ - μ_s) is
    integrated term by term: the term σ = ±1 has its only kink where σμ = μ_s, at the root of
    the linear function λ_σ(s) = σN(s) - μ_s P(s). Its column is split once, at the fraction

        S_σ = P_0 ρ_0 / (P_0 ρ_0 + P_1 ρ_1),   ρ_i = √((σμ_i - μ_s)² + k²δ),

    (i = 0 interface, 1 base), which is the root λ_σ = 0 when it lies inside the column and
    its kink is clear of the ends, and a smooth function of the state everywhere (no clipping,
    no branches), and each of the two pieces gets n-point Gauss-Legendre in q = √P."""
    col = Column(h_u, h_l, H_x, h_l_x, r)
    if h_l <= 0.0:
        return 0.0, 0.0, liquid_flux(h_u, 0.0, H_x, r, alpha)
    x, w = np.polynomial.legendre.leggauss(n)
    c = col.c
    if c == 0.0:  # no liquid: μ = G through the column
        f = yield_fn(col.G, mu_s, delta)
        ui, ql = -2.0 * h_l**1.5 * f, -1.2 * h_l**2.5 * f
        return ui, ql, liquid_flux(h_u, ui, H_x, r, alpha)
    q0, qh = math.sqrt(c), math.sqrt(c + h_l)
    mu0, mu1 = col.mu_top(), col.mu_base()
    P0, P1 = c, c + h_l
    if mu_s == 0.0:
        terms = [(1.0, None)]
    else:
        terms = [(1.0, mu_s), (-1.0, mu_s)]
    ui = ql = 0.0
    for sig, ms in terms:
        if ms is None:
            g = lambda mu: mu
            edges = [(q0, qh, 0.0, h_l)]
        else:
            g = lambda mu, sig=sig: smooth_max0(sig * mu - mu_s, delta)
            rho0 = math.sqrt((sig * mu0 - mu_s) ** 2 + k * k * delta)
            rho1 = math.sqrt((sig * mu1 - mu_s) ** 2 + k * k * delta)
            S = P0 * rho0 / (P0 * rho0 + P1 * rho1)
            ss = S * h_l
            qs = math.sqrt(c + ss)
            edges = [(q0, qs, 0.0, ss), (qs, qh, ss, h_l)]
        for qa, qb, sa, sb in edges:
            if sb <= sa:
                continue
            dq = (sb - sa) / (qa + qb)
            for xi, wi in zip(x, w):
                t = 0.5 * dq * (1.0 + xi)
                q = qa + t
                s = sa + t * (q + qa)
                mu = (col.A + col.G * s) / (q * q)
                f = 2.0 * sig * q * q * g(mu) * 0.5 * dq * wi
                ui += f
                ql += s * f
    ui, ql = -3.0 * ui, -3.0 * ql
    return ui, ql, liquid_flux(h_u, ui, H_x, r, alpha)


def flux_gl_single(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, n=8):
    col = Column(h_u, h_l, H_x, h_l_x, r)
    if h_l <= 0.0:
        return 0.0, 0.0, liquid_flux(h_u, 0.0, H_x, r, alpha)
    x, w = np.polynomial.legendre.leggauss(n)
    qa, qb = math.sqrt(col.c), math.sqrt(col.c + h_l)
    ui, ql = _gl_piece(col, mu_s, delta, qa, qb, 0.0, h_l, x, w)
    ui, ql = -3.0 * ui, -3.0 * ql
    return ui, ql, liquid_flux(h_u, ui, H_x, r, alpha)


def flux_paper(h_u, h_l, H_x, mu_s, alpha, delta):
    """(2.11)-(2.12) of the paper, r = 1, with levee's F_δ(H_x)."""
    H = h_u + h_l
    f = yield_fn(H_x, mu_s, delta)
    ql = -0.4 * (H**1.5 * (3 * h_l - 2 * h_u) + 2 * h_u**2.5) * f
    qu = -2.0 * (H**1.5 * h_u - h_u**2.5) * f - alpha * h_u**3 * H_x
    ui = -2.0 * (H**1.5 - h_u**1.5) * f
    return ui, ql, qu


# --------------------------------------------------------------------------------------
# random reference states


CSV_COLUMNS = [
    ("case", "row number"),
    ("kind", "how the state was drawn: full (whole column yields), top (only the top part "
     "yields), base (only the bottom part), plug (N changes sign inside the layer: top and bottom "
     "yield in opposite directions with a rigid plug between), signone (N changes sign, only "
     "one end yields), signflip (N changes sign, mu_s = 0), rigid, r1 (r = 1), film (h_u = 1e-5), nolyield (mu_s = 0), thin (thin bed)"),
    ("h_u", "liquid thickness"),
    ("h_l", "bed thickness"),
    ("H_x", "free-surface gradient"),
    ("h_l_x", "interface gradient"),
    ("r", "density ratio Δρ_u/Δρ_l"),
    ("mu_s", "yield friction"),
    ("alpha", "α of (2.13) with Δρ_l"),
    ("delta", "regularisation constant δ of F_δ"),
    ("mu_top", "signed μ at the interface (s = 0)"),
    ("mu_base", "signed μ at the base (s = h_l)"),
    ("yielded_fraction", "fraction of the column with |μ| > mu_s"),
    ("u_i", "interface velocity -3∫√P F ds (reference, flux_quad)"),
    ("Q_l", "granular flux -3∫ s√P F ds (reference)"),
    ("Q_u", "liquid flux h_u u_i - r α h_u³ H_x (reference)"),
    ("err_u_i", "quad's own error estimate of u_i"),
    ("err_Q_l", "quad's own error estimate of Q_l"),
    ("u_i_delta0", "u_i of the exact closed form with δ = 0 (flux_closed)"),
    ("Q_l_delta0", "Q_l with δ = 0"),
    ("Q_u_delta0", "Q_u with δ = 0"),
]


def draw_state(rng, kind):
    """One state of the given kind; rejection-sampled until the kind's condition holds."""
    for _ in range(100000):
        r = math.exp(rng.uniform(math.log(0.25), math.log(4.0)))
        h_u = math.exp(rng.uniform(math.log(0.02), math.log(2.0)))
        h_l = rng.uniform(0.3, 1.5)
        mu_s = rng.choice([0.125, 0.25, 0.35])
        alpha = rng.choice([0.1, 1.0, 10.0])
        H_x = rng.uniform(-1.0, 1.0)
        h_l_x = rng.uniform(-1.5, 1.5)
        if kind == "r1":
            r = 1.0
        if kind == "film":
            h_u = 1e-5
        if kind in ("nolyield", "signflip"):
            mu_s = 0.0
        if kind == "thin":
            h_l = math.exp(rng.uniform(math.log(1e-3), math.log(0.05)))
        col = Column(h_u, h_l, H_x, h_l_x, r)
        mt, mb = col.mu_top(), col.mu_base()
        sc = col.sign_change() is not None
        yt, yb = abs(mt) > mu_s, abs(mb) > mu_s
        # keep clear of the regularised kink at the column's ends (the kinds stay what they
        # say), except in the 'r1' and 'film' kinds, which take what comes
        margin = min(abs(abs(mt) - mu_s), abs(abs(mb) - mu_s)) > 1e-3 or mu_s == 0.0
        ok = {
            "full": yt and yb and not sc and margin,
            "top": yt and not yb and not sc and margin,
            "base": yb and not yt and not sc and margin,
            "plug": yt and yb and sc and margin,
            "signone": sc and (yt != yb) and margin,
            "signflip": sc,
            "rigid": not yt and not yb and margin,
            "r1": True,
            "film": True,
            "nolyield": True,
            "thin": (yt or yb) and margin,
        }[kind]
        if ok:
            return dict(h_u=h_u, h_l=h_l, H_x=H_x, h_l_x=h_l_x, r=r, mu_s=mu_s, alpha=alpha)
    raise RuntimeError(kind)


KINDS = ["full"] * 6 + ["top"] * 7 + ["base"] * 7 + ["plug"] * 6 + ["signone"] * 5 + \
    ["signflip"] * 3 + ["rigid"] * 4 + ["r1"] * 4 + ["film"] * 3 + ["nolyield"] * 2 + ["thin"] * 3


def reference_rows(seed=20230727, delta=1e-9):
    rng = np.random.default_rng(seed)
    rows = []
    for i, kind in enumerate(KINDS):
        st = draw_state(rng, kind)
        col = Column(st["h_u"], st["h_l"], st["H_x"], st["h_l_x"], st["r"])
        args = (st["h_u"], st["h_l"], st["H_x"], st["h_l_x"], st["r"], st["mu_s"], st["alpha"])
        ui, ql, qu, eu, el = flux_quad(*args, delta)
        u0, l0, q0 = flux_closed(*args)
        rows.append(dict(case=i, kind=kind, **st, delta=delta, mu_top=col.mu_top(),
                         mu_base=col.mu_base(), yielded_fraction=col.yielded_fraction(st["mu_s"]),
                         u_i=ui, Q_l=ql, Q_u=qu, err_u_i=eu, err_Q_l=el,
                         u_i_delta0=u0, Q_l_delta0=l0, Q_u_delta0=q0))
    return rows


def write_csv(path=os.path.join(HERE, "flux_reference.csv")):
    rows = reference_rows()
    with open(path, "w", newline="") as f:
        wr = csv.writer(f)
        f.write("# made by: python3 validation/density/flux_reference.py (seed 20230727)\n")
        for name, meaning in CSV_COLUMNS:
            f.write(f"# {name}: {meaning}\n")
        wr.writerow([n for n, _ in CSV_COLUMNS])
        for row in rows:
            wr.writerow([row[n] if isinstance(row[n], str) else repr(float(row[n]))
                         if n not in ("case",) else row[n] for n, _ in CSV_COLUMNS])
    return rows


def read_csv(path=os.path.join(HERE, "flux_reference.csv")):
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    rd = csv.DictReader(lines)
    out = []
    for row in rd:
        out.append({k: (v if k == "kind" else float(v)) for k, v in row.items()})
    return out


# --------------------------------------------------------------------------------------
# checks


def _scale(ref):
    return max(abs(ref[0]), abs(ref[1]), 1e-300)


def check(rows):
    args = lambda rw: (rw["h_u"], rw["h_l"], rw["H_x"], rw["h_l_x"], rw["r"], rw["mu_s"],
                       rw["alpha"])
    print("1. quad reference against mpmath (30 digits), relative to max(|u_i|, |Q_l|):")
    worst = 0.0
    for rw in rows:
        m = flux_mp(*args(rw), rw["delta"])
        e = max(abs(m[0] - rw["u_i"]), abs(m[1] - rw["Q_l"])) / _scale((rw["u_i"], rw["Q_l"]))
        worst = max(worst, e)
    print(f"   worst over {len(rows)} states: {worst:.2e}")

    print("2. quad at δ = 0 against the closed form (δ = 0):")
    worst = 0.0
    for rw in rows:
        q = flux_quad(*args(rw), 0.0)
        e = max(abs(q[0] - rw["u_i_delta0"]), abs(q[1] - rw["Q_l_delta0"])) / _scale(q)
        worst = max(worst, e)
    print(f"   worst relative difference: {worst:.2e}")

    print("3. r = 1: reference against the paper's (2.11)-(2.12) with F_δ(H_x):")
    worst = 0.0
    for rw in rows:
        if rw["r"] != 1.0:
            continue
        p = flux_paper(rw["h_u"], rw["h_l"], rw["H_x"], rw["mu_s"], rw["alpha"], rw["delta"])
        e = max(abs(p[1] - rw["Q_l"]), abs(p[2] - rw["Q_u"])) / max(abs(p[1]), abs(p[2]))
        worst = max(worst, e)
    print(f"   worst relative difference: {worst:.2e}")

    print("4. Gauss-Legendre forms against the reference (δ = 1e-9): error / max(|u_i|, |Q_l|)"
          " over the yielding states (worst, median), absolute error over the rigid ones:")
    forms = [("soft split, n = 2", lambda a, d: flux_gl_soft(*a, d, n=2)),
             ("soft split, n = 3", lambda a, d: flux_gl_soft(*a, d, n=3)),
             ("soft split, n = 4", lambda a, d: flux_gl_soft(*a, d, n=4)),
             ("hard split, n = 3", lambda a, d: flux_gl_split(*a, d, n=3)),
             ("single, n = 8", lambda a, d: flux_gl_single(*a, d, n=8)),
             ("single, n = 16", lambda a, d: flux_gl_single(*a, d, n=16)),
             ("single, n = 32", lambda a, d: flux_gl_single(*a, d, n=32))]
    for label, fn in forms:
        errs, rig = [], []
        for rw in rows:
            g = fn(args(rw), rw["delta"])
            e = max(abs(g[0] - rw["u_i"]), abs(g[1] - rw["Q_l"]))
            if rw["yielded_fraction"] > 0:
                errs.append(e / _scale((rw["u_i"], rw["Q_l"])))
            else:
                rig.append(e)
        print(f"   {label:18s} worst {max(errs):.2e}  median {np.median(errs):.2e}   "
              f"rigid: worst {max(rig):.1e}")

    print("5. the regularisation's own size, |reference(δ = 1e-9) - closed form(δ = 0)| "
          "/ max(|u_i|, |Q_l|), over the yielding states:")
    e = [max(abs(rw["u_i"] - rw["u_i_delta0"]), abs(rw["Q_l"] - rw["Q_l_delta0"]))
         / _scale((rw["u_i"], rw["Q_l"])) for rw in rows if rw["yielded_fraction"] > 0]
    print(f"   worst {max(e):.2e}  median {np.median(e):.2e}")


def check_near_kink(n_states=400, seed=7):
    """Where the kink is hardest: a yield point within 5√δ of the column's base, or r within
    1e-4 of 1 with H_x within 3e-4 of μ_s (the yield point sweeps through the column)."""
    rng = np.random.default_rng(seed)
    delta = 1e-9
    worst = {"soft": [0.0, 0.0], "hard": [0.0, 0.0]}
    for k in range(n_states):
        h_u = rng.uniform(0.05, 1.5)
        h_l = rng.uniform(0.3, 1.5)
        mu_s, alpha = 0.25, 1.0
        if k % 2 == 0:
            r = 1.0 + rng.uniform(-1e-4, 1e-4)
            H_x = mu_s + rng.uniform(-3e-4, 3e-4)
            h_l_x = rng.uniform(-1, 1)
        else:
            r = math.exp(rng.uniform(math.log(0.25), math.log(4)))
            if abs(r - 1.0) < 1e-3:
                continue
            H_x = rng.uniform(-1, 1)
            target = math.copysign(mu_s, rng.uniform(-1, 1)) + rng.uniform(-5, 5) * math.sqrt(delta)
            c = r * h_u
            G = (target * (c + h_l) - c * H_x) / h_l  # μ_base = target
            h_l_x = (G - r * H_x) / (1 - r)
        ref = flux_quad(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta)
        M = h_l**1.5 * (h_u + h_l)  # size of the fully yielded flux at |μ| ~ 1
        for name, fn in (("soft", flux_gl_soft), ("hard", flux_gl_split)):
            g = fn(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, n=3)
            e = max(abs(g[0] - ref[0]), abs(g[1] - ref[1]))
            worst[name][0] = max(worst[name][0], e / M)
            if _scale(ref) > 1e-4 * M:
                worst[name][1] = max(worst[name][1], e / _scale(ref))
    print(f"6. near the kink ({n_states} states: a yield point within 5√δ of the base, or "
          f"|r - 1| < 1e-4 with |H_x - μ_s| < 3e-4), n = 3:")
    for name in ("soft", "hard"):
        print(f"   {name} split: worst |error| / (h_l^1.5 H) {worst[name][0]:.2e}; worst "
              f"relative error where |flux| > 1e-4 h_l^1.5 H: {worst[name][1]:.2e}")


def check_smoothness():
    """d u_i / d h_l,x across a yield point entering the column at its base."""
    r, h_u, h_l, H_x, mu_s, delta = 2.0, 0.5, 1.0, 0.3, 0.25, 1e-9
    print("7. smoothness: d u_i / d h_l,x while the yield point crosses the base (r = 2, "
          "h_u = 0.5, h_l = 1, H_x = 0.3, μ_s = 0.25, δ = 1e-9), offsets of μ_base - μ_s in "
          "[-1e-3, 1e-3]:")
    c = r * h_u
    G0 = (mu_s * (c + h_l) - c * H_x) / h_l
    x0 = (G0 - r * H_x) / (1 - r)
    dmu = h_l * (1 - r) / (c + h_l)  # d μ_base / d h_l,x
    h = 1e-7

    def deriv(fn, x):
        return (fn(h_u, h_l, H_x, x + h, r, mu_s, 1.0, delta)[0]
                - fn(h_u, h_l, H_x, x - h, r, mu_s, 1.0, delta)[0]) / (2 * h)

    offs = np.concatenate([-np.logspace(-3, -7, 9), [0.0], np.logspace(-7, -3, 9)])
    ref = np.array([deriv(flux_quad, x0 + o / dmu) for o in offs])
    def across(fn):
        # one-sided stencils (step 1e-9 in h_l,x) at μ_base - μ_s = ±1e-7
        hh = 1e-9
        a, b = x0 + 1e-7 / dmu, x0 - 1e-7 / dmu
        da = (fn(h_u, h_l, H_x, a + hh, r, mu_s, 1.0, delta)[0]
              - fn(h_u, h_l, H_x, a - hh, r, mu_s, 1.0, delta)[0]) / (2 * hh)
        db = (fn(h_u, h_l, H_x, b + hh, r, mu_s, 1.0, delta)[0]
              - fn(h_u, h_l, H_x, b - hh, r, mu_s, 1.0, delta)[0]) / (2 * hh)
        return abs(da - db) / abs(ref[9])

    for name, fn in (("soft", flux_gl_soft), ("hard", flux_gl_split)):
        d = np.array([deriv(lambda *a: fn(*a, n=3), x0 + o / dmu) for o in offs])
        print(f"   {name} split: worst |d - d_ref| / |d_ref| {np.max(abs(d - ref) / abs(ref)):.1e}; "
              f"change of the derivative between μ_base - μ_s = ±1e-7: "
              f"{across(lambda *a: fn(*a, n=3)):.1e}")
    print(f"   reference: change between ±1e-7 {across(flux_quad):.1e}; change of d_ref over "
          f"the whole window {abs(ref[-1] - ref[0]) / abs(ref[9]):.1e}")


def check_r1(n_states=200, seed=11):
    """At r = 1 the soft split reduces to F_δ(H_x) times the paper's mobilities."""
    rng = np.random.default_rng(seed)
    worst = worst_near = 0.0
    for _ in range(n_states):
        h_u = math.exp(rng.uniform(math.log(1e-5), math.log(2)))
        h_l = math.exp(rng.uniform(math.log(1e-3), math.log(1.5)))
        H_x, h_l_x = rng.uniform(-1, 1), rng.uniform(-1.5, 1.5)
        mu_s = rng.choice([0.0, 0.125, 0.25, 0.35])
        p = flux_paper(h_u, h_l, H_x, mu_s, 1.0, 1e-9)
        g = flux_gl_soft(h_u, h_l, H_x, h_l_x, 1.0, mu_s, 1.0, 1e-9)
        worst = max(worst, max(abs(g[1] - p[1]), abs(g[2] - p[2])) / max(abs(p[1]), abs(p[2])))
        g = flux_gl_soft(h_u, h_l, H_x, h_l_x, 1.0 + 1e-12, mu_s, 1.0, 1e-9)
        q = flux_quad(h_u, h_l, H_x, h_l_x, 1.0 + 1e-12, mu_s, 1.0, 1e-9)
        worst_near = max(worst_near, max(abs(g[1] - q[1]), abs(g[2] - q[2]))
                         / max(abs(q[1]), abs(q[2])))
    print(f"8. r = 1: soft split (n = 3) against (2.11)-(2.12) with F_δ(H_x), {n_states} random "
          f"states: worst relative difference {worst:.1e}; at r = 1 + 1e-12 against the "
          f"reference: {worst_near:.1e}")


def side_speeds(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, n=3, k=1.0):
    """The local-speed terms of the theory note (section 5.3), at fixed gradients, from the
    soft-split nodes: (∂G_u/∂h_u, ∂G_l/∂h_l, ∂G_u/∂h_l, ∂G_l/∂h_u)."""
    col = Column(h_u, h_l, H_x, h_l_x, r)
    c, G = col.c, col.G
    X = r * H_x
    ui = flux_gl_soft(h_u, h_l, H_x, h_l_x, r, mu_s, alpha, delta, n, k)[0]
    x, w = np.polynomial.legendre.leggauss(n)
    q0, qh = math.sqrt(c), math.sqrt(c + h_l)
    mu0, mu1 = col.mu_top(), col.mu_base()
    K0 = K1 = 0.0
    terms = [(1.0, None)] if mu_s == 0.0 else [(1.0, mu_s), (-1.0, mu_s)]
    for sig, ms in terms:
        if ms is None:
            edges = [(q0, qh, 0.0, h_l)]
        else:
            rho0 = math.sqrt((sig * mu0 - mu_s) ** 2 + k * k * delta)
            rho1 = math.sqrt((sig * mu1 - mu_s) ** 2 + k * k * delta)
            ss = h_l * c * rho0 / (c * rho0 + (c + h_l) * rho1)
            qs = math.sqrt(c + ss)
            edges = [(q0, qs, 0.0, ss), (qs, qh, ss, h_l)]
        for qa, qb, sa, sb in edges:
            if sb <= sa:
                continue
            dq = (sb - sa) / (qa + qb)
            for xi, wi in zip(x, w):
                t = 0.5 * dq * (1.0 + xi)
                q = qa + t
                s = sa + t * (q + qa)
                mu = (col.A + G * s) / (q * q)
                if ms is None:
                    f, fp = mu, 1.0
                else:
                    f = sig * smooth_max0(sig * mu - mu_s, delta)
                    a = sig * mu - mu_s
                    fp = 0.5 * (1.0 + a / math.sqrt(a * a + delta))
                W = dq * wi
                h = W * (0.5 * r * f + fp * (X - r * mu))
                K0 += h
                K1 += s * h
    fb = yield_fn(mu1, mu_s, delta)
    sqb = math.sqrt(c + h_l)
    dGu_du = ui - 3.0 * h_u * K0 - 3.0 * alpha * h_u**2 * X
    dGl_dl = -3.0 * h_l * sqb * fb
    dGu_dl = -3.0 * h_u * sqb * fb
    dGl_du = -3.0 * K1
    return dGu_du, dGl_dl, dGu_dl, dGl_du


def check_speeds_and_thin_bed(n_states=200, seed=13):
    rng = np.random.default_rng(seed)
    worst = worst_r1 = 0.0
    for _ in range(n_states):
        r = math.exp(rng.uniform(math.log(0.25), math.log(4)))
        if rng.uniform() < 0.25:
            r = 1.0
        h_u = math.exp(rng.uniform(math.log(1e-3), math.log(2)))
        h_l = rng.uniform(0.05, 1.5)
        mu_s = rng.choice([0.0, 0.25])
        H_x, h_l_x = rng.uniform(-1, 1), rng.uniform(-1.5, 1.5)
        col = Column(h_u, h_l, H_x, h_l_x, r)
        if mu_s > 0 and min(abs(abs(col.mu_top()) - mu_s), abs(abs(col.mu_base()) - mu_s)) < 1e-3:
            continue
        d = side_speeds(h_u, h_l, H_x, h_l_x, r, mu_s, 1.0, 1e-9)
        e = 1e-6
        f = lambda a, b: flux_gl_soft(a, b, H_x, h_l_x, r, mu_s, 1.0, 1e-9)
        du = [(f(h_u + e, h_l)[j] - f(h_u - e, h_l)[j]) / (2 * e) for j in (2, 1)]
        dl = [(f(h_u, h_l + e)[j] - f(h_u, h_l - e)[j]) / (2 * e) for j in (2, 1)]
        fd = (du[0], dl[1], dl[0], du[1])  # (∂G_u/∂h_u, ∂G_l/∂h_l, ∂G_u/∂h_l, ∂G_l/∂h_u)
        sc = max(abs(v) for v in fd) + 1e-300
        worst = max(worst, max(abs(a - b) for a, b in zip(d, fd)) / sc)
        if r == 1.0:
            # levee's r = 1 mobilities: -(M_g' F + 3 α h_u² H_x) and -M_l' F
            H = h_u + h_l
            F = yield_fn(H_x, mu_s, 1e-9)
            mg_du = 2 * (1.5 * H**0.5 * h_u + H**1.5 - 2.5 * h_u**1.5)
            ml_dl = 0.4 * (1.5 * H**0.5 * (3 * h_l - 2 * h_u) + 3 * H**1.5)
            ref = (-(mg_du * F + 3 * h_u**2 * H_x), -ml_dl * F)
            worst_r1 = max(worst_r1, max(abs(d[0] - ref[0]), abs(d[1] - ref[1]))
                           / max(abs(ref[0]), abs(ref[1])))
    print(f"9. local-speed terms of section 5.3 against finite differences of the soft-split "
          f"flux ({n_states} random states, off the yield boundary by 1e-3): worst "
          f"{worst:.1e} of the largest; at r = 1 against levee's mobility derivatives: "
          f"{worst_r1:.1e}")
    # (2.11) on a thin bed under a thick liquid
    import mpmath as mp

    mp.mp.dps = 40
    h_u, h_l, H_x, mu_s = 2.0, 1e-3, -0.9, 0.35
    f = yield_fn(H_x, mu_s, 1e-9)
    exact = float(-3 * mp.mpf(f) * mp.quad(lambda s: s * mp.sqrt(mp.mpf(h_u) + s), [0, mp.mpf(h_l)]))
    paper = flux_paper(h_u, h_l, H_x, mu_s, 1.0, 1e-9)[1]
    soft = flux_gl_soft(h_u, h_l, H_x, 0.0, 1.0, mu_s, 1.0, 1e-9)[1]
    print(f"10. r = 1, h_u = 2, h_l = 1e-3, H_x = -0.9, μ_s = 0.35: Q_l of (2.11) is "
          f"{abs(paper - exact) / abs(exact):.1e} off a 40-digit value; the soft split "
          f"{abs(soft - exact) / abs(exact):.1e}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--state", nargs=8, type=float,
                    metavar=("h_u", "h_l", "H_x", "h_l_x", "r", "mu_s", "alpha", "delta"))
    a = ap.parse_args()
    if a.state:
        ui, ql, qu, eu, el = flux_quad(*a.state)
        print(f"u_i = {ui!r}\nQ_l = {ql!r}\nQ_u = {qu!r}\n(quad error estimates {eu:.1e} {el:.1e})")
        return
    rows = write_csv()
    print(f"wrote {os.path.relpath(os.path.join(HERE, 'flux_reference.csv'))}: {len(rows)} states")
    if a.check:
        rows = read_csv()
        check(rows)
        check_near_kink()
        check_smoothness()
        check_r1()
        check_speeds_and_thin_bed()


if __name__ == "__main__":
    sys.exit(main())
