"""NumPy re-implementation of levee's semi-discretisation (the right-hand side only).

This mirrors, operation for operation, the Rust code it copies:

* ``src/physics/rheology.rs`` -- the yield function ``F_d(s) = R(s - mu_s) - R(-s - mu_s)``
  with ``R(a) = (a + sqrt(a^2 + delta)) / 2`` evaluated as ``(delta/2) / (sqrt(a^2+delta) - a)``
  for ``a < 0``; ``F(s) = s`` when ``mu_s == 0``; the mobilities ``M_l`` (clamped at 0),
  ``dM_l/dh_l``, ``M_g`` in its cancellation-free form (0 where ``H^1.5 + h_u^1.5 <= 0``),
  ``dM_g/dh_u`` and ``h_u^3``, all with negative thicknesses counted as 0;
* ``src/model/physics/flux.rs`` -- the Kurganov-Tadmor central-upwind face flux with the minmod
  limiter and the central free-surface slope ``s = (H_{j+1} - H_j)/dx``;
* ``src/model/uniform/mod.rs`` -- the cell-centred grid on [-X, X], one mirror ghost cell at each end
  (the face stencil uses cells j-1 .. j+2), zero flux through the two end faces, the
  interleaved state ``(h_u0, h_l0, h_u1, h_l1, ...)`` and
  ``dh_j/dt = -(Q_{j+1/2} - Q_{j-1/2}) / dx``;
* ``src/model/initial.rs`` / ``src/model/grid.rs`` -- shaped deposit (triangle/parabola/quartic) plus the
  film on a flat bed, cell centres ``x_j = -X + (j + 1/2) dx`` with ``N = round(2X/dx)``.

The Jacobian of this system is banded with 5 sub- and 5 super-diagonals in the interleaved
ordering (block-pentadiagonal with 2x2 blocks): ``jac_sparsity`` returns that pattern.
"""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import scipy.sparse as sp

#: Half-bandwidth of the Jacobian in the interleaved ordering: cells j-2 .. j+2 -> 2*2+1.
HALF_BANDWIDTH = 5


@dataclasses.dataclass(frozen=True)
class Params:
    """The scene values the semi-discretisation depends on (levee's figure-2 defaults)."""

    mu_s: float = 0.25
    alpha: float = 1.0
    bed: float = 1.0
    shape: str = "triangle"
    height: float = 1.0
    half_width: float = 1.0
    centre: float = 0.0
    X: float = 10.0
    dx: float = 0.02  # requested spacing; the grid uses N = round(2X/dx)
    film: float = 1e-5
    delta: float = 1e-9

    @property
    def cells(self) -> int:
        return int(round(2.0 * self.X / self.dx))

    @property
    def grid_dx(self) -> float:
        return 2.0 * self.X / self.cells

    @classmethod
    def from_scene_toml(cls, text: str) -> "Params":
        """Parameters of a levee scene (e.g. the ``scene`` attribute of a levee HDF5 file)."""
        s = tomllib.loads(text)
        dom = s.get("domain", {})
        X = float(dom.get("half_width", 10.0))
        if "cells" in dom:
            dx = 2.0 * X / int(dom["cells"])
        else:
            dx = float(dom.get("dx", 0.008))
        dep = s.get("deposit", {})
        if "profile" in dep:
            raise ValueError("CSV deposit profiles are not supported by the peer scripts")
        return cls(
            mu_s=float(s.get("physics", {}).get("mu_s", 0.25)),
            alpha=float(s.get("physics", {}).get("alpha", 1.0)),
            bed=float(s.get("bed", {}).get("thickness", 1.0)),
            shape=str(dep.get("shape", "triangle")),
            height=float(dep.get("height", 1.0)),
            half_width=float(dep.get("half_width", 1.0)),
            centre=float(dep.get("centre", 0.0)),
            X=X,
            dx=dx,
            film=float(s.get("regularisation", {}).get("film", 1e-5)),
            delta=float(s.get("regularisation", {}).get("delta", 1e-9)),
        )


# ---------------------------------------------------------------------------------------------
# grid and initial state (src/model/grid.rs, src/model/initial.rs)
# ---------------------------------------------------------------------------------------------


def grid_x(p: Params) -> np.ndarray:
    n = p.cells
    dx = p.grid_dx
    return -p.X + (np.arange(n) + 0.5) * dx


def deposit_shape(p: Params, x: np.ndarray) -> np.ndarray:
    r = (x - p.centre) / p.half_width
    if p.shape == "triangle":
        f = 1.0 - np.abs(r)
    elif p.shape == "parabola":
        f = 1.0 - r * r
    elif p.shape == "quartic":
        f = (1.0 - r * r) ** 2
    else:
        raise ValueError(f"unknown deposit shape {p.shape!r}")
    return np.where(np.abs(r) >= 1.0, 0.0, p.height * f)


def pack(h_u: np.ndarray, h_l: np.ndarray) -> np.ndarray:
    y = np.empty(2 * len(h_u))
    y[0::2] = h_u
    y[1::2] = h_l
    return y


def unpack(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return y[0::2], y[1::2]


def initial_state(p: Params) -> np.ndarray:
    x = grid_x(p)
    h_u = deposit_shape(p, x) + p.film
    h_l = np.full_like(x, p.bed)
    return pack(h_u, h_l)


def masses(p: Params, y: np.ndarray) -> tuple[float, float]:
    """Discrete volumes ``sum(h) dx`` of the liquid and the grains."""
    h_u, h_l = unpack(y)
    return float(h_u.sum() * p.grid_dx), float(h_l.sum() * p.grid_dx)


# ---------------------------------------------------------------------------------------------
# rheology (src/physics/rheology.rs)
# ---------------------------------------------------------------------------------------------


def _pos(v: np.ndarray) -> np.ndarray:
    return np.where(v > 0.0, v, 0.0)


def _pow32(v: np.ndarray) -> np.ndarray:
    h = np.maximum(v, 0.0)
    return h * np.sqrt(h)


def _pow52(v: np.ndarray) -> np.ndarray:
    h = np.maximum(v, 0.0)
    return h * h * np.sqrt(h)


def _pow12(v: np.ndarray) -> np.ndarray:
    return np.sqrt(np.maximum(v, 0.0))


def smooth_max0(a: np.ndarray, delta: float) -> np.ndarray:
    """``R(a) = (a + sqrt(a^2 + delta))/2`` without cancellation for ``a < 0``."""
    r = np.sqrt(a * a + delta)
    with np.errstate(divide="ignore"):
        neg = (1.0 / (r - a)) * (0.5 * delta)
    return np.where(a >= 0.0, (a + r) * 0.5, neg)


def yield_fn(s: np.ndarray, mu_s: float, delta: float) -> np.ndarray:
    if mu_s == 0.0:
        return s
    return smooth_max0(s - mu_s, delta) - smooth_max0(-s - mu_s, delta)


def granular_mobility(u, l):
    u, l = _pos(u), _pos(l)
    return _pos((_pow32(u + l) * (l * 3.0 - u * 2.0) + _pow52(u) * 2.0) * 0.4)


def granular_mobility_dl(u, l):
    u, l = _pos(u), _pos(l)
    h = u + l
    return (_pow12(h) * ((l * 3.0 - u * 2.0) * 1.5) + _pow32(h) * 3.0) * 0.4


def dragged_mobility(u, l):
    u, l = _pos(u), _pos(l)
    h = u + l
    den = _pow32(h) + _pow32(u)
    ok = den > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        v = (u * l * (h * h + h * u + u * u) * (1.0 / den)) * 2.0
    return np.where(ok, v, 0.0)


def dragged_mobility_du(u, l):
    u, l = _pos(u), _pos(l)
    h = u + l
    return (_pow12(h) * (u * 1.5) + _pow32(h) - _pow32(u) * 2.5) * 2.0


def viscous_mobility(u):
    u = _pos(u)
    return u * u * u


# ---------------------------------------------------------------------------------------------
# face flux (src/model/physics/flux.rs) and the semi-discrete system (src/model/uniform/mod.rs)
# ---------------------------------------------------------------------------------------------


def _minmod(a, b):
    return np.where(a * b <= 0.0, 0.0, np.where(np.abs(a) < np.abs(b), a, b))


def face_flux(p: Params, w: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``(Q_u, Q_l)`` at faces from stencils ``w = [u_{j-1}, l_{j-1}, ..., u_{j+2}, l_{j+2}]``
    (each entry an array over faces)."""
    um = w[2] + _minmod(w[2] - w[0], w[4] - w[2]) * 0.5
    lm = w[3] + _minmod(w[3] - w[1], w[5] - w[3]) * 0.5
    up = w[4] - _minmod(w[4] - w[2], w[6] - w[4]) * 0.5
    lp = w[5] - _minmod(w[5] - w[3], w[7] - w[5]) * 0.5
    s = ((w[4] + w[5]) - (w[2] + w[3])) * (1.0 / p.grid_dx)
    f = yield_fn(s, p.mu_s, p.delta)
    alpha = p.alpha

    def g_u(u, l):
        return -(dragged_mobility(u, l) * f) - (viscous_mobility(u) * s) * alpha

    def g_l(u, l):
        return -(granular_mobility(u, l) * f)

    def c_u(u, l):
        upos = _pos(u)
        return np.abs(dragged_mobility_du(u, l) * f + (upos * upos * s) * (3.0 * alpha))

    def c_l(u, l):
        return np.abs(granular_mobility_dl(u, l) * f)

    def vmax(a, b):
        return np.where(a >= b, a, b)

    a_u = vmax(c_u(um, lm), c_u(up, lp))
    a_l = vmax(c_l(um, lm), c_l(up, lp))
    q_u = (g_u(um, lm) + g_u(up, lp)) * 0.5 - (a_u * (up - um)) * 0.5
    q_l = (g_l(um, lm) + g_l(up, lp)) * 0.5 - (a_l * (lp - lm)) * 0.5
    return q_u, q_l


def fluxes(p: Params, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fluxes at all N+1 faces (zero at the two end faces)."""
    n = len(y) // 2
    u = y[0::2]
    l = y[1::2]
    # one mirror ghost at each end: ghost(-1) = cell 0, ghost(N) = cell N-1
    U = np.concatenate(([u[0]], u, [u[-1]]))
    L = np.concatenate(([l[0]], l, [l[-1]]))
    # interior face j+1/2 (j = 0 .. N-2) uses cells j-1 .. j+2 = padded j .. j+3
    m = n - 1
    w = []
    for k in range(4):
        w.append(U[k : k + m])
        w.append(L[k : k + m])
    q_u, q_l = face_flux(p, w)
    Qu = np.zeros(n + 1)
    Ql = np.zeros(n + 1)
    Qu[1:n] = q_u
    Ql[1:n] = q_l
    return Qu, Ql


def rhs(p: Params, y: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``dy/dt`` of levee's semi-discretisation, interleaved like ``y``."""
    Qu, Ql = fluxes(p, y)
    inv_dx = 1.0 / p.grid_dx
    if out is None:
        out = np.empty_like(y, dtype=float)
    out[0::2] = -(Qu[1:] - Qu[:-1]) * inv_dx
    out[1::2] = -(Ql[1:] - Ql[:-1]) * inv_dx
    return out


def jac_sparsity(p: Params) -> sp.csc_matrix:
    """Banded pattern, 5 sub- and 5 super-diagonals (2x2 blocks, cells j-2 .. j+2).

    levee's pattern is exactly the block band: rows of cells c-2..c+2 for the columns of
    cell c. In the interleaved ordering that is contained in |i - j| <= 5 (the band also
    holds a few entries outside the block band, which are structurally zero)."""
    n = 2 * p.cells
    rows, cols = [], []
    for dc in range(-2, 3):
        for a in range(2):
            for b in range(2):
                c = np.arange(p.cells)
                ok = (c + dc >= 0) & (c + dc < p.cells)
                rows.append(2 * (c[ok] + dc) + a)
                cols.append(2 * c[ok] + b)
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    return sp.csc_matrix((np.ones(len(r)), (r, c)), shape=(n, n))


# ---------------------------------------------------------------------------------------------
# levee HDF5 files
# ---------------------------------------------------------------------------------------------


def read_levee_file(path: str):
    """``(params, trajectory_t, trajectory_y, final_t, final_y, solver_attrs)`` of a levee file."""
    import h5py

    with h5py.File(path, "r") as f:
        scene = f.attrs["scene"]
        if isinstance(scene, bytes):
            scene = scene.decode()
        p = Params.from_scene_toml(scene)
        tt = f["trajectory/t"][()] if "trajectory" in f else np.array([])
        ty = None
        if "trajectory" in f:
            hu = f["trajectory/h_u"][()]
            hl = f["trajectory/h_l"][()]
            ty = np.empty((hu.shape[0], 2 * hu.shape[1]))
            ty[:, 0::2] = hu
            ty[:, 1::2] = hl
        ft = float(f["final"].attrs["t"])
        fy = pack(f["final/h_u"][()], f["final/h_l"][()])
        solver = {k: (v.item() if hasattr(v, "item") else v) for k, v in f["solver"].attrs.items()}
        status = f.attrs.get("status", "")
    solver["file_status"] = status.decode() if isinstance(status, bytes) else status
    return p, tt, ty, ft, fy, solver


def rel_l1(y: np.ndarray, ref: np.ndarray) -> float:
    """Relative L1 distance of two states (both layers): ``sum|y - ref| / sum|ref|``."""
    return float(np.abs(y - ref).sum() / np.abs(ref).sum())
