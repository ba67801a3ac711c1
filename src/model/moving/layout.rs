//! The initial layout of the moving mesh ([`super`]): how many cells lie between
//! the fronts and over the film, where the nodes start, which node is a knot, and the fixed
//! equidistribution weights of each zone (uniform between the fronts, geometric over the film,
//! matched at the knot at the start).

/// The role of a mesh node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeKind {
    /// A wall (end of the solved domain): never moves.
    Fixed,
    /// Follows the liquid front (no liquid crosses it), at rest within `guard` of `lo`/`hi`.
    Knot { lo: f64, hi: f64 },
    /// Relaxes towards equidistribution of the cell weights within its zone.
    Relax { rate: f64 },
}

/// How to lay out the moving mesh on `[a, b]`.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshLayout {
    /// Ends of the solved domain.
    pub a: f64,
    pub b: f64,
    /// Number of cells.
    pub cells: usize,
    /// Initial front positions (one or two, inside `(a, b)`, increasing).
    pub fronts: Vec<f64>,
    /// Whether `a` is a symmetry line (mirror half-domain): then no film zone on the left.
    pub mirror_left: bool,
    /// Fraction of the cells in the liquid zone(s) between/behind the knots.
    pub liquid_fraction: f64,
    /// First film cell over last liquid cell at the start.
    pub match_ratio: f64,
    /// Relaxation time `τ` of the slowest mode of each zone.
    pub relax_time: f64,
    /// A knot comes to rest this far from a wall or from the deposit centre.
    pub guard: f64,
    /// A relaxing node whose cells have stretched `s` times (their mean width over its
    /// initial value) relaxes `s^relax_stretch` times slower; 0: never slowed.
    pub relax_stretch: u32,
}

/// `n` nodes beyond `from` in `direction` (±1), the first cell `d0` wide, each next `r` times
/// wider.
fn graded(from: f64, d0: f64, r: f64, n: usize, direction: f64) -> Vec<f64> {
    let mut x = from;
    let mut d = d0;
    (0..n)
        .map(|_| {
            x += direction * d;
            d *= r;
            x
        })
        .collect()
}

/// `r` with `d0 (r^n − 1)/(r − 1) = w` (geometric cells from `d0` filling width `w`).
fn grading_ratio(d0: f64, n: usize, w: f64) -> f64 {
    let total = |r: f64| {
        if (r - 1.0).abs() < 1e-12 {
            d0 * n as f64
        } else {
            d0 * (r.powi(n as i32) - 1.0) / (r - 1.0)
        }
    };
    let (mut lo, mut hi) = (0.5f64, 2.0f64);
    while total(hi) < w {
        hi *= 2.0;
    }
    while total(lo) > w {
        lo *= 0.5;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if total(mid) < w {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Node positions, node kinds and cell weights of an initial mesh.
pub(crate) type InitialMesh = (Vec<f64>, Vec<NodeKind>, Vec<f64>);

impl MeshLayout {
    /// Node positions, node kinds and cell weights of the initial mesh.
    pub(crate) fn build(&self) -> Result<InitialMesh, String> {
        let n = self.cells;
        let (a, b) = (self.a, self.b);
        match (self.fronts.len(), self.mirror_left) {
            (1, true) | (2, false) => {}
            _ => {
                return Err(
                    "the moving mesh needs one front on a half-domain, two on the whole domain"
                        .into(),
                )
            }
        }
        for &f in &self.fronts {
            if !(f > a + self.guard && f < b - 2.0 * self.guard) {
                return Err(format!(
                    "the moving mesh (domain.mesh = \"auto\" or \"moving\"): the deposit edge x = {f} must lie inside ({}, {}) (a guard of {} from the walls)",
                    a + self.guard,
                    b - 2.0 * self.guard,
                    self.guard
                ));
            }
        }
        let zone_rate = |cells: usize| {
            (cells * cells) as f64 / (std::f64::consts::PI.powi(2) * self.relax_time)
        };
        let mut x = Vec::with_capacity(n + 1);
        let mut kinds = Vec::with_capacity(n + 1);
        let mut weight = Vec::with_capacity(n);
        if self.mirror_left {
            let na = ((self.liquid_fraction * n as f64).round() as usize).clamp(4, n - 4);
            let nb = n - na;
            let kf = self.fronts[0];
            let da = (kf - a) / na as f64;
            let r = grading_ratio(self.match_ratio * da, nb, b - kf);
            for i in 0..=na {
                x.push(a + da * i as f64);
            }
            x.extend(graded(kf, self.match_ratio * da, r, nb, 1.0));
            x[n] = b;
            kinds.push(NodeKind::Fixed);
            for i in 1..n {
                kinds.push(if i == na {
                    NodeKind::Knot {
                        lo: a + self.guard,
                        hi: b - self.guard,
                    }
                } else {
                    NodeKind::Relax {
                        rate: zone_rate(if i < na { na } else { nb }),
                    }
                });
            }
            kinds.push(NodeKind::Fixed);
            for c in 0..n {
                weight.push(if c < na {
                    1.0
                } else {
                    r.powi(-((c - na) as i32))
                });
            }
        } else {
            let na =
                (((self.liquid_fraction * n as f64) / 2.0).round() as usize * 2).clamp(4, n - 8);
            let nl = (n - na) / 2;
            let nr = n - na - nl;
            let (kl, kr) = (self.fronts[0], self.fronts[1]);
            let da = (kr - kl) / na as f64;
            let rl = grading_ratio(self.match_ratio * da, nl, kl - a);
            let rr = grading_ratio(self.match_ratio * da, nr, b - kr);
            // left film zone, built from the knot outwards
            let mut left = graded(kl, self.match_ratio * da, rl, nl, -1.0);
            left.reverse();
            left[0] = a;
            x.extend_from_slice(&left);
            x.push(kl);
            for i in 1..=na {
                x.push(kl + da * i as f64);
            }
            x.extend(graded(kr, self.match_ratio * da, rr, nr, 1.0));
            x[n] = b;
            let mid = 0.5 * (kl + kr);
            kinds.push(NodeKind::Fixed);
            for i in 1..n {
                kinds.push(if i == nl {
                    NodeKind::Knot {
                        lo: a + self.guard,
                        hi: mid - self.guard,
                    }
                } else if i == nl + na {
                    NodeKind::Knot {
                        lo: mid + self.guard,
                        hi: b - self.guard,
                    }
                } else {
                    let z = if i < nl {
                        nl
                    } else if i < nl + na {
                        na
                    } else {
                        nr
                    };
                    NodeKind::Relax { rate: zone_rate(z) }
                });
            }
            kinds.push(NodeKind::Fixed);
            for c in 0..n {
                weight.push(if c < nl {
                    rl.powi(-((nl - 1 - c) as i32))
                } else if c < nl + na {
                    1.0
                } else {
                    rr.powi(-((c - nl - na) as i32))
                });
            }
        }
        if x.windows(2).any(|w| !(w[1] > w[0])) {
            return Err("the moving mesh (domain.mesh = \"auto\" or \"moving\"): the initial mesh is not increasing (too few cells for the film zones)".into());
        }
        Ok((x, kinds, weight))
    }
}
