//! Face fluxes of the two-layer model: central free-surface gradient, Kurganov–Tadmor
//! central-upwind face states with a minmod limiter.
//!
//! For the face `j+½` between cells `j` and `j+1`, with cell values `w = (h_u, h_l)`:
//!
//! ```text
//! s      = (H_{j+1} − H_j) / Δx                                  (central free-surface slope)
//! σ_k    = minmod(w_k − w_{k−1}, w_{k+1} − w_k)                  (per layer, undivided)
//! w⁻     = w_j + σ_j / 2,     w⁺ = w_{j+1} − σ_{j+1} / 2         (limited face states)
//! G(w,s) = ( −M_g(w) F(s) − α h_u³ s ,  −M_l(w) F(s) )           (fluxes 2.12, 2.11 at slope s)
//! a_i    = max(|∂G_i/∂w_i|(w⁻, s), |∂G_i/∂w_i|(w⁺, s))           (per-layer local speed)
//!   or a = max(ρ(∂G/∂w)(w⁻, s), ρ(∂G/∂w)(w⁺, s)) for both layers     (spectral, KT's own)
//! Q_i    = ½[G_i(w⁻, s) + G_i(w⁺, s)] − ½ a_i (w⁺_i − w⁻_i)      (Kurganov & Tadmor 2000, 3.5)
//! ```
//!
//! **Density ratio.** With `r = Δρ_u/Δρ_l ≠ 1` (docs/theory/density-ratio.md) the bed's
//! friction varies with depth and the fluxes depend on two gradients: each side's `G` is
//! [`side_terms`] of its state and the face's central gradients `X = r s`, `Y = (1 − r) s_l`,
//! with `s_l = (h_l,{j+1} − h_l,j)/Δx` the bed slope across the face, and the local speeds come
//! from the same quadrature (the derivatives at fixed gradients). At `r = 1` exactly the
//! closed form above is kept, so the paper's model runs the same operations as before.
//!
//! At fixed slope the fluxes are kinematic waves in the layer thicknesses (the steep liquid
//! front of stage 2 is a shock of `Q_u ≈ ∓α μ_s h_u³`); the `a_i` term is KT's numerical
//! viscosity for them, of second order where the solution is smooth (`w⁺ − w⁻ = O(Δx²)`) and
//! zero on a rigid bed (`∂G_l/∂h_l ∝ F ≈ 0`). Kurganov & Tadmor define the local speed of a
//! system as the spectral radius `ρ` of its flux Jacobian; the two layers are coupled through
//! `H`, so `ρ ≥ max_i |∂G_i/∂w_i|` and the spectral choice adds more viscosity, to both layers
//! ([`LocalSpeed`]). The minmod states lie between neighbouring cell
//! values, so the mobilities never see a thickness outside the local range. The ends are
//! zero-flux faces, with mirror ghost cells (∂h/∂x = 0) for the reconstruction.

use super::density::{side_terms, SideParams};
use super::real::{Kernel, Real};
use super::rheology::{Powers, YieldFunction};
use serde::{Deserialize, Serialize};

/// Slope limiter of the face reconstruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limiter {
    /// Kurganov & Tadmor's (2000) generalised minmod, `minmod(θa, (a + b)/2, θb)` with
    /// `1 ≤ θ ≤ 2` (`regularisation.limiter_theta`): θ = 1 is the classic minmod, larger θ
    /// clips smooth extrema (the levee crests) less.
    Minmod { theta: f64 },
    /// van Albada: `ab(a + b)/(a² + b² + ε²)` where `ab > 0`, else 0 — continuous slope
    /// selection (no switch between `a` and `b`), so fewer kinks in time for the integrator.
    VanAlbada,
    /// No reconstruction: first-order face states `w⁻ = w_j`, `w⁺ = w_{j+1}`.
    None,
}

/// Local speed `a` of the Kurganov–Tadmor numerical viscosity `½ a (w⁺ − w⁻)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LocalSpeed {
    /// `"per-layer"`: `a_i = |∂G_i/∂w_i|`, the diagonal of the flux Jacobian at fixed slope,
    /// one speed per layer. Default.
    #[default]
    PerLayer,
    /// `"spectral"`: the spectral radius of the 2×2 flux Jacobian `∂G/∂w` at fixed slope,
    /// one speed for both layers (Kurganov & Tadmor 2000, eq. 3.2).
    Spectral,
}

/// Parameters of the face flux.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluxParams {
    pub yield_fn: YieldFunction,
    pub alpha: f64,
    pub dx: f64,
    pub limiter: Limiter,
    pub local_speed: LocalSpeed,
    /// `r = Δρ_u / Δρ_l`; 1 takes the paper's closed form.
    pub density_ratio: f64,
}

impl FluxParams {
    /// Whether the density-ratio form is needed (`r ≠ 1`): the face then depends on the bed
    /// slope too.
    #[inline(always)]
    pub fn two_densities(&self) -> bool {
        self.density_ratio != 1.0
    }

    /// What one side's density-ratio fluxes need.
    pub fn side_params(&self) -> SideParams {
        SideParams {
            yield_fn: self.yield_fn,
            alpha: self.alpha,
            density_ratio: self.density_ratio,
        }
    }
}

/// Spectral radius `max |λ|` of the real 2×2 matrix `[[a, b], [c, d]]`, exactly and with the
/// derivatives of the branch taken.
///
/// `λ = m ± √D` with `m = (a + d)/2`, `D = ((a − d)/2)² + bc`. For `D > 0` the radius is
/// `|m| + √D`; for `D ≤ 0` the eigenvalues are complex (or double) with `|λ|² = det`, so it is
/// `√det` (`det = m² − D ≥ 0`; both forms agree at `D = 0`, where `√D` has no derivative).
/// The flux Jacobian has `bc ≥ 0` for non-negative thicknesses, so its `D ≥ ((a − d)/2)²`
/// and only exact ties `a = d, bc = 0` reach `D = 0`.
#[inline]
pub fn spectral_radius<R: Real>(a: R, b: R, c: R, d: R) -> R {
    let m = (a + d).scale(0.5);
    let h = (a - d).scale(0.5);
    let disc = h * h + b * c;
    if disc.re() > 0.0 {
        return m.abs() + disc.sqrt();
    }
    let det = a * d - b * c;
    if det.re() > 0.0 {
        det.sqrt()
    } else {
        // D = 0 and det = 0: m = 0 too, a nilpotent (or zero) matrix
        R::cst(0.0)
    }
}

/// Number of local unknowns a face flux depends on: `(h_u, h_l)` of cells `j−1 … j+2`.
pub const STENCIL: usize = 8;

/// minmod(a, b): the smaller slope when both agree in sign, else zero.
#[inline]
fn minmod<R: Real>(a: R, b: R) -> R {
    if a.re() * b.re() <= 0.0 {
        R::cst(0.0)
    } else if a.re().abs() < b.re().abs() {
        a
    } else {
        b
    }
}

/// Limited undivided slope from the backward and forward differences `a`, `b`.
#[inline]
pub(crate) fn limit<R: Real>(kind: Limiter, a: R, b: R) -> R {
    match kind {
        // θ = 1: minmod(a, (a + b)/2, b) = minmod(a, b), exactly
        Limiter::Minmod { theta: 1.0 } => minmod(a, b),
        Limiter::Minmod { theta } => {
            minmod(minmod(a.scale(theta), (a + b).scale(0.5)), b.scale(theta))
        }
        Limiter::VanAlbada => {
            if a.re() * b.re() <= 0.0 {
                R::cst(0.0)
            } else {
                // ε² keeps the ratio finite for vanishing slopes (film regions)
                a * b * (a + b) * (a * a + b * b + R::cst(1e-24)).recip()
            }
        }
        Limiter::None => R::cst(0.0),
    }
}

/// The face state `state` reconstructed from the cell value `own`, cut back to `other`, the
/// value across the face, if it passes it. The limited slope has the sign of
/// `other − own` (or is zero), so the state can pass only `other`, never `own`.
#[inline]
pub(crate) fn within<R: Real>(state: R, own: R, other: R) -> R {
    if (state.re() - other.re()) * (other.re() - own.re()) > 0.0 {
        other
    } else {
        state
    }
}

/// The limited states either side of a face and the free-surface slope across it.
#[derive(Debug, Clone, Copy)]
pub struct FaceStates<R> {
    /// `(h_u, h_l)` of the left state `w⁻`.
    pub um: R,
    pub lm: R,
    /// `(h_u, h_l)` of the right state `w⁺`.
    pub up: R,
    pub lp: R,
    /// Free-surface slope `s` across the face.
    pub s: R,
    /// Bed slope `s_l` across the face (used only when `r ≠ 1`).
    pub sl: R,
}

impl<R: Real> FaceStates<R> {
    /// States on the uniform grid from the stencil
    /// `w = [u_{j−1}, l_{j−1}, u_j, l_j, u_{j+1}, l_{j+1}, u_{j+2}, l_{j+2}]`
    /// (undivided minmod differences, slope over `Δx`).
    #[inline]
    pub fn uniform(p: &FluxParams, w: &[R; STENCIL]) -> Self {
        let half = |x: R| x.scale(0.5);
        let lim = |a: R, b: R| limit(p.limiter, a, b);
        FaceStates {
            um: w[2] + half(lim(w[2] - w[0], w[4] - w[2])),
            lm: w[3] + half(lim(w[3] - w[1], w[5] - w[3])),
            up: w[4] - half(lim(w[4] - w[2], w[6] - w[4])),
            lp: w[5] - half(lim(w[5] - w[3], w[7] - w[5])),
            s: ((w[4] + w[5]) - (w[2] + w[3])).scale(1.0 / p.dx),
            sl: (w[5] - w[3]).scale(1.0 / p.dx),
        }
    }

    /// States on a non-uniform mesh: the same stencil `w`, cell centres `xc` and widths `dx`
    /// of cells `j−1 … j+2`. Divided differences are limited and extrapolated by half a cell;
    /// a state that would pass the cell value across the face is cut back to it
    /// ([`within`]), so each state lies between the neighbouring cell values for every θ and
    /// every ratio of neighbouring widths (θ > 1 + `dx_{j±1}/dx_j` would otherwise pass them).
    #[inline]
    pub fn nonuniform(limiter: Limiter, w: &[R; STENCIL], xc: &[R; 4], dx: &[R; 4]) -> Self {
        let inv = [
            (xc[1] - xc[0]).recip(),
            (xc[2] - xc[1]).recip(),
            (xc[3] - xc[2]).recip(),
        ];
        let slope = |c: usize, comp: usize| {
            let a = (w[2 * c + comp] - w[2 * c - 2 + comp]) * inv[c - 1];
            let b = (w[2 * c + 2 + comp] - w[2 * c + comp]) * inv[c];
            limit(limiter, a, b)
        };
        let (h1, h2) = (dx[1].scale(0.5), dx[2].scale(0.5));
        FaceStates {
            um: within(w[2] + slope(1, 0) * h1, w[2], w[4]),
            lm: within(w[3] + slope(1, 1) * h1, w[3], w[5]),
            up: within(w[4] - slope(2, 0) * h2, w[4], w[2]),
            lp: within(w[5] - slope(2, 1) * h2, w[5], w[3]),
            s: ((w[4] + w[5]) - (w[2] + w[3])) * inv[1],
            sl: (w[5] - w[3]) * inv[1],
        }
    }
}

/// `(Q_u, Q_l)` at face `j+½` from the stencil
/// `w = [u_{j−1}, l_{j−1}, u_j, l_j, u_{j+1}, l_{j+1}, u_{j+2}, l_{j+2}]` on the uniform grid.
///
/// The flux is differentiated on the stencil's own 8-wide duals: narrowing them to the five
/// face quantities ([`kt_flux`]) costs more in the chain rule than it saves here.
#[inline]
pub fn face_flux<R: Real>(p: &FluxParams, w: &[R; STENCIL]) -> (R, R) {
    kt_flux_of_states(p, &FaceStates::uniform(p, w))
}

/// The Kurganov–Tadmor flux `(Q_u, Q_l)` from the face states (the formula at the top).
///
/// The flux is a function of the five face quantities only, so a Jacobian differentiates it
/// on five-wide duals and chains them to the stencil's unknowns ([`Real::apply`]), and each
/// side's terms — the mobilities, most of the work — on four-wide ones (`SideKernel`).
#[inline]
pub fn kt_flux<R: Real>(p: &FluxParams, st: &FaceStates<R>) -> (R, R) {
    let [q_u, q_l] = if p.two_densities() {
        R::apply(&KtKernel::<6>(p), [st.um, st.lm, st.up, st.lp, st.s, st.sl])
    } else {
        R::apply(&KtKernel::<5>(p), [st.um, st.lm, st.up, st.lp, st.s])
    };
    (q_u, q_l)
}

/// [`kt_flux_of_states`] as a [`Kernel`] of `(w⁻_u, w⁻_l, w⁺_u, w⁺_l, s)` (`N = 5`, r = 1:
/// the bed slope is not an input, so the duals stay five wide) or of those and `s_l`
/// (`N = 6`, r ≠ 1).
struct KtKernel<'a, const N: usize>(&'a FluxParams);

impl<const N: usize> Kernel<N, 2> for KtKernel<'_, N> {
    #[inline(always)]
    fn eval<R: Real>(&self, x: [R; N]) -> [R; 2] {
        let st = FaceStates {
            um: x[0],
            lm: x[1],
            up: x[2],
            lp: x[3],
            s: x[4],
            // unused at r = 1
            sl: x.get(5).copied().unwrap_or(R::cst(0.0)),
        };
        let (q_u, q_l) = kt_flux_of_states(self.0, &st);
        [q_u, q_l]
    }
}

/// The Kurganov–Tadmor flux from the two sides' terms ([`SideKernel`]).
#[inline(always)]
fn kt_flux_of_states<R: Real>(p: &FluxParams, st: &FaceStates<R>) -> (R, R) {
    let half = |x: R| x.scale(0.5);
    let FaceStates {
        um,
        lm,
        up,
        lp,
        s,
        sl,
    } = *st;
    let ([gu_m, gl_m, au_m, al_m], [gu_p, gl_p, au_p, al_p]) = if p.two_densities() {
        let side = DensitySideKernel(p.side_params(), p.local_speed);
        let r = p.density_ratio;
        let (x, y) = (s.scale(r), sl.scale(1.0 - r));
        (
            R::apply(&side, [um, lm, x, y]),
            R::apply(&side, [up, lp, x, y]),
        )
    } else {
        let side = SideKernel(p);
        let f = p.yield_fn.eval(s);
        (
            R::apply(&side, [um, lm, s, f]),
            R::apply(&side, [up, lp, s, f]),
        )
    };
    let max = |a: R, b: R| if a.re() >= b.re() { a } else { b };
    let (a_u, a_l) = (max(au_m, au_p), max(al_m, al_p));
    let q_u = half(gu_m + gu_p) - half(a_u * (up - um));
    let q_l = half(gl_m + gl_p) - half(a_l * (lp - lm));
    (q_u, q_l)
}

/// One side's terms of the flux at a face, functions of its state `(h_u, h_l)`, the slope `s`
/// and `F(s)` only: the fluxes `G_u, G_l` and the local speeds `(a_u, a_l)` (per layer, or the
/// spectral radius twice). Four inputs, so a Jacobian evaluates the mobilities — most of the
/// flux's work — on `Dual<4>` ([`Real::apply`]).
struct SideKernel<'a>(&'a FluxParams);

impl Kernel<4, 4> for SideKernel<'_> {
    #[inline(always)]
    fn eval<R: Real>(&self, [u, l, s, f]: [R; 4]) -> [R; 4] {
        let p = self.0;
        let alpha = p.alpha;
        let m = Powers::new(u, l);
        let g_u = -(m.dragged() * f) - (m.viscous() * s).scale(alpha);
        let g_l = -(m.granular() * f);
        // −∂G/∂w at fixed slope (the sign does not change |λ|)
        let j_uu = m.dragged_du() * f + (m.u() * m.u() * s).scale(3.0 * alpha);
        let j_ll = m.granular_dl() * f;
        match p.local_speed {
            LocalSpeed::PerLayer => [g_u, g_l, j_uu.abs(), j_ll.abs()],
            LocalSpeed::Spectral => {
                let j_ul = m.dragged_dl() * f;
                let j_lu = m.granular_du() * f;
                let rho = spectral_radius(j_uu, j_ul, j_lu, j_ll);
                [g_u, g_l, rho, rho]
            }
        }
    }
}

/// One side's terms when `r ≠ 1`, as [`SideKernel`]'s: `G_u, G_l` and the local speeds, from
/// the state and the two driving gradients `(X, Y)` ([`side_terms`]).
struct DensitySideKernel(SideParams, LocalSpeed);

impl Kernel<4, 4> for DensitySideKernel {
    #[inline(always)]
    fn eval<R: Real>(&self, [u, l, x, y]: [R; 4]) -> [R; 4] {
        let [g_u, g_l, j_uu, j_ll, j_ul, j_lu] = side_terms(&self.0, u, l, x, y);
        match self.1 {
            LocalSpeed::PerLayer => [g_u, g_l, j_uu.abs(), j_ll.abs()],
            LocalSpeed::Spectral => {
                let rho = spectral_radius(j_uu, j_ul, j_lu, j_ll);
                [g_u, g_l, rho, rho]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::physics::real::Dual;

    fn params(mu_s: f64) -> FluxParams {
        FluxParams {
            yield_fn: YieldFunction { mu_s, delta: 1e-9 },
            alpha: 1.0,
            dx: 0.01,
            limiter: Limiter::Minmod { theta: 1.0 },
            local_speed: LocalSpeed::PerLayer,
            density_ratio: 1.0,
        }
    }

    #[test]
    fn spectral_radius_of_known_matrices() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-14 * (1.0 + b.abs());
        // real eigenvalues 3 and −1
        assert!(close(spectral_radius(1.0, 2.0, 2.0, 1.0), 3.0));
        // diagonal: the larger |entry|, either sign
        assert!(close(spectral_radius(-4.0, 0.0, 0.0, 1.0), 4.0));
        // rotation-like: eigenvalues 1 ± 2i, |λ| = √5 = √det
        assert!(close(spectral_radius(1.0, -2.0, 2.0, 1.0), 5f64.sqrt()));
        // double eigenvalue (D = 0) and a nilpotent matrix
        assert!(close(spectral_radius(2.0, 1.0, 0.0, 2.0), 2.0));
        assert_eq!(spectral_radius(0.0, 1.0, 0.0, 0.0), 0.0);
        assert_eq!(
            spectral_radius(
                Dual::<1>::var(0.0, 0),
                Dual::cst(1.0),
                Dual::cst(0.0),
                Dual::cst(0.0)
            )
            .d[0],
            0.0
        );
    }

    #[test]
    fn spectral_radius_derivatives_match_finite_differences() {
        // one matrix with real, one with complex eigenvalues
        for m in [[0.7, 0.3, 0.2, -0.4], [0.5, -1.1, 0.9, 0.2]] {
            let md: [Dual<4>; 4] = std::array::from_fn(|i| Dual::var(m[i], i));
            let r = spectral_radius(md[0], md[1], md[2], md[3]);
            assert_eq!(r.v, spectral_radius(m[0], m[1], m[2], m[3]));
            for i in 0..4 {
                let h = 1e-7;
                let (mut a, mut b) = (m, m);
                a[i] += h;
                b[i] -= h;
                let fd = (spectral_radius(a[0], a[1], a[2], a[3])
                    - spectral_radius(b[0], b[1], b[2], b[3]))
                    / (2.0 * h);
                assert!(
                    (r.d[i] - fd).abs() < 1e-7,
                    "{m:?} slot {i}: {} vs {fd}",
                    r.d[i]
                );
            }
        }
    }

    #[test]
    fn spectral_speed_is_at_least_the_per_layer_speeds() {
        // a yielded face with liquid on top: the coupling adds viscosity to both layers, so
        // each spectral flux lies further from the central average than the per-layer one
        // (the KT terms are −½a(w⁺ − w⁻), and w⁺ < w⁻ in both layers here)
        let w = [0.5, 1.2, 0.45, 1.15, 0.3, 1.0, 0.2, 0.9];
        let p = params(0.25);
        let q = face_flux(&p, &w);
        let spectral = FluxParams {
            local_speed: LocalSpeed::Spectral,
            ..p
        };
        let qs = face_flux(&spectral, &w);
        let ((qu, ql), (qsu, qsl)) = (q, qs);
        assert!(qsu > qu && qsl > ql, "per-layer {q:?}, spectral {qs:?}");
    }

    #[test]
    fn flat_surface_gives_zero_flux() {
        // liquid over a dip in the bed with a flat free surface: no motion
        let w = [0.2, 1.0, 0.3, 0.9, 0.4, 0.8, 0.5, 0.7];
        let (qu, ql) = face_flux(&params(0.25), &w);
        assert!(qu.abs() < 1e-14 && ql.abs() < 1e-14, "{qu} {ql}");
    }

    #[test]
    fn flux_runs_down_the_free_surface() {
        // surface falls to the right: both layers flow right (positive flux) once yielded
        let w = [1.0, 1.0, 1.0, 1.0, 0.99, 0.99, 0.98, 0.98];
        let (qu, ql) = face_flux(&params(0.25), &w);
        assert!(qu > 0.0 && ql > 0.0);
        // below yield the grains are (numerically) rigid
        let w = [1.0, 1.0, 1.0, 1.0, 0.9995, 1.0, 0.999, 1.0];
        let (_, ql) = face_flux(&params(0.25), &w);
        assert!(ql.abs() < 1e-8);
    }

    #[test]
    fn uniform_states_reduce_to_the_paper_fluxes() {
        // with linear data the limiter reconstructs exactly and KT's term vanishes
        let (u, l, s) = (0.5, 1.0, -0.5);
        let dx = 0.01;
        let h = |k: f64| (u + l) + s * dx * k;
        // split the linear surface so that each layer is linear too
        let w = [u, h(-1.0) - u, u, h(0.0) - u, u, h(1.0) - u, u, h(2.0) - u];
        let p = params(0.25);
        let (qu, ql) = face_flux(&p, &w);
        let lf = 0.5 * ((h(0.0) - u) + (h(1.0) - u));
        let f = p.yield_fn.eval(s);
        let hh = u + lf;
        let ql_exact = -0.4 * (hh.powf(1.5) * (3.0 * lf - 2.0 * u) + 2.0 * u.powf(2.5)) * f;
        let qu_exact = -2.0 * (hh.powf(1.5) * u - u.powf(2.5)) * f - u.powi(3) * s;
        assert!((ql - ql_exact).abs() < 1e-12, "{ql} {ql_exact}");
        assert!((qu - qu_exact).abs() < 1e-12, "{qu} {qu_exact}");
    }
}

#[cfg(test)]
mod derivative_tests {
    use super::*;
    use crate::model::physics::real::Dual;

    #[test]
    fn face_flux_gradient_matches_finite_differences() {
        for local_speed in [LocalSpeed::PerLayer, LocalSpeed::Spectral] {
            for density_ratio in [1.0, 0.5, 2.0] {
                check_gradient(&FluxParams {
                    yield_fn: YieldFunction {
                        mu_s: 0.25,
                        delta: 1e-9,
                    },
                    alpha: 1.0,
                    dx: 1.0 / 6.0,
                    limiter: Limiter::Minmod { theta: 1.0 },
                    local_speed,
                    density_ratio,
                });
            }
        }
    }

    #[test]
    fn two_densities_at_one_agree_with_the_closed_form() {
        // the r ≠ 1 path evaluated at r = 1 (forced through the kernel) is the paper's flux to
        // round-off of (2.11)'s own cancellation, and a flat free surface still gives zero
        // liquid flux although the bed slopes (Y = 0 at r = 1)
        let w = [0.31, 1.21, 0.42, 1.25, 0.47, 1.22, 0.49, 1.12];
        let p = FluxParams {
            yield_fn: YieldFunction {
                mu_s: 0.25,
                delta: 1e-9,
            },
            alpha: 1.0,
            dx: 1.0 / 6.0,
            limiter: Limiter::Minmod { theta: 1.0 },
            local_speed: LocalSpeed::PerLayer,
            density_ratio: 1.0,
        };
        let (qu, ql) = face_flux(&p, &w);
        let st = FaceStates::uniform(&p, &w);
        let side = DensitySideKernel(p.side_params(), p.local_speed);
        let [gm_u, gm_l, am_u, am_l] = side.eval([st.um, st.lm, st.s, 0.0]);
        let [gp_u, gp_l, ap_u, ap_l] = side.eval([st.up, st.lp, st.s, 0.0]);
        let q2u = 0.5 * (gm_u + gp_u) - 0.5 * am_u.max(ap_u) * (st.up - st.um);
        let q2l = 0.5 * (gm_l + gp_l) - 0.5 * am_l.max(ap_l) * (st.lp - st.lm);
        assert!((q2u - qu).abs() <= 1e-12 * qu.abs(), "{q2u} {qu}");
        assert!((q2l - ql).abs() <= 1e-9 * ql.abs(), "{q2l} {ql}");
    }

    fn check_gradient(p: &FluxParams) {
        let p = *p;
        let w = [0.31, 1.21, 0.42, 1.25, 0.47, 1.22, 0.49, 1.12];
        let wd: [Dual<8>; 8] = std::array::from_fn(|i| Dual::var(w[i], i));
        let (qu, ql) = face_flux(&p, &wd);
        for i in 0..8 {
            let h = 1e-7;
            let (mut a, mut b) = (w, w);
            a[i] += h;
            b[i] -= h;
            let (qa, la) = face_flux(&p, &a);
            let (qb, lb) = face_flux(&p, &b);
            let (fu, fl) = ((qa - qb) / (2.0 * h), (la - lb) / (2.0 * h));
            assert!(
                (qu.d[i] - fu).abs() < 1e-5 * (1.0 + fu.abs()),
                "Q_u slot {i}: {} vs {fu}",
                qu.d[i]
            );
            assert!(
                (ql.d[i] - fl).abs() < 1e-5 * (1.0 + fl.abs()),
                "Q_l slot {i}: {} vs {fl}",
                ql.d[i]
            );
        }
    }
}
