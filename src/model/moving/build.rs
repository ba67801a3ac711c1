//! The moving mesh of a deposit: where its knots start, how far from a wall they stop, how
//! fast its nodes relax, and its initial state.

use super::layout::MeshLayout;
use super::MovingMeshModel;
use crate::model::grid::Grid;
use crate::model::initial::InitialDeposit;
use crate::model::physics::flux::FluxParams;

/// A knot stops this fraction of the solved domain's width from a wall (less where a front
/// starts closer to a wall than that). Once a knot slows, the liquid crosses the film cells
/// ahead of it one by one, as on a fixed grid; the nearer the wall it stops, the smaller those
/// squeezed film cells and the harder a front that reaches the wall is to follow
/// (ARCHITECTURE.md, "Design notes").
pub const GUARD_FRACTION: f64 = 0.02;

/// How a scene lays out the moving mesh (plain numbers: the model never sees the scene).
#[derive(Debug, Clone, PartialEq)]
pub struct MovingMeshSettings {
    /// Cells of the solved domain.
    pub cells: usize,
    /// Solving `x > 0` with a mirror line at `x = 0`.
    pub mirror: bool,
    /// Fraction of the cells between the fronts.
    pub liquid_fraction: f64,
    /// First film cell over last liquid cell of the initial mesh.
    pub match_ratio: f64,
    /// Relaxation time of the nodes at α ≤ 1.
    pub relax: f64,
    /// The viscosity ratio, which sets how fast a front moves.
    pub alpha: f64,
    /// Power of a relaxing node's stretch that slows it (0: never).
    pub relax_stretch: u32,
}

/// The moving-mesh discretisation: the model, its initial state and the uniform grid its
/// states are remapped onto for output.
#[derive(Debug, Clone)]
pub struct MovingMesh {
    pub model: MovingMeshModel,
    /// Initial state (cell contents and nodes).
    pub y0: Vec<f64>,
    /// The uniform grid of the solved domain that outputs are remapped onto.
    pub grid: Grid,
}

impl MovingMesh {
    /// The mesh of `deposit` on the solved part `grid` of the planar domain (`[0, X]`
    /// mirrored, else `[−X, X]`), its knots at the deposit's edges, cells holding the deposit's averages plus
    /// `film` over a bed of thickness `bed`.
    pub fn of_deposit(
        settings: &MovingMeshSettings,
        grid: Grid,
        deposit: &InitialDeposit,
        flux: FluxParams,
        film: f64,
        bed: f64,
    ) -> Result<MovingMesh, String> {
        let b = grid.half_width;
        let a = if settings.mirror { 0.0 } else { -b };
        let (lo, hi) = deposit.support();
        let fronts: Vec<f64> = if settings.mirror {
            vec![hi]
        } else {
            vec![lo, hi]
        };
        // the guard, unless the fronts would then start inside it (a wide mirrored domain, a
        // deposit near a wall): then half the largest guard that leaves them outside
        let largest = fronts
            .iter()
            .map(|&f| (f - a).min(0.5 * (b - f)))
            .fold(f64::INFINITY, f64::min);
        let guard = if GUARD_FRACTION * (b - a) < largest {
            GUARD_FRACTION * (b - a)
        } else {
            0.5 * largest
        };
        let layout = MeshLayout {
            a,
            b,
            cells: settings.cells,
            fronts,
            mirror_left: settings.mirror,
            liquid_fraction: settings.liquid_fraction,
            match_ratio: settings.match_ratio,
            // the mesh has to keep up with the liquid front, faster at large α: the largest
            // time that still follows it scales as α^(−2/3) (ARCHITECTURE.md, "Design notes")
            relax_time: settings.relax * settings.alpha.max(1.0).powf(-2.0 / 3.0),
            guard,
            relax_stretch: settings.relax_stretch,
        };
        let model = MovingMeshModel::new(&layout, flux)?;
        let x = model.initial_nodes();
        let h_u: Vec<f64> = deposit.cell_averages(x).iter().map(|d| d + film).collect();
        let h_l = vec![bed; h_u.len()];
        let y0 = model.pack(&h_u, &h_l);
        if !y0.iter().all(|v| v.is_finite()) {
            return Err(
                "the initial cell contents overflow (bed.thickness or the deposit too \
                        large for f64 on this mesh)"
                    .into(),
            );
        }
        Ok(MovingMesh { model, y0, grid })
    }
}
