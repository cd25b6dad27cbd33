//! `[grid]`: geometry, cell counts and extent.

use serde::Deserialize;

use super::schema::finite;
use super::{DeckError, Source};

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct GridRaw {
    #[serde(default = "default_geometry")]
    pub geometry: String,
    pub cells: Vec<i64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

fn default_geometry() -> String {
    "planar".into()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    Planar,
    Axisymmetric,
}

#[derive(Clone, Debug)]
pub struct GridSpec {
    pub geometry: Geometry,
    /// Number of space dimensions (1 or 2; 3 is reserved in the layout).
    pub dim: usize,
    /// Cells per axis (1 for unused axes).
    pub cells: [usize; 3],
    pub lower_m: [f64; 3],
    pub upper_m: [f64; 3],
}

/// Check `[grid]`.
pub(super) fn check(g: &GridRaw, src: &Source) -> Result<GridSpec, DeckError> {
    let geometry = match g.geometry.as_str() {
        "planar" => Geometry::Planar,
        "axisymmetric" => Geometry::Axisymmetric,
        g => {
            return Err(src.error(
                "grid.geometry",
                format!("expected \"planar\" or \"axisymmetric\", got \"{g}\""),
            ))
        }
    };
    let dim = g.cells.len();
    if dim == 0 {
        return Err(src.error(
            "grid.cells",
            "expected 1 or 2 cell counts, got an empty list (empty grid)",
        ));
    }
    if dim == 3 {
        return Err(src.error(
            "grid.cells",
            "3D grids are laid out but their kernels are not built yet; expected 1 or 2 cell counts",
        ));
    }
    if dim > 3 {
        return Err(src.error(
            "grid.cells",
            format!("expected 1 or 2 cell counts, got {dim}"),
        ));
    }
    if geometry == Geometry::Axisymmetric && dim != 2 {
        return Err(src.error(
            "grid.cells",
            "axisymmetric grids need 2 cell counts [nr, nz]",
        ));
    }
    let mut cells = [1usize; 3];
    for (i, c) in g.cells.iter().enumerate() {
        if *c < 1 {
            return Err(src.error(
                "grid.cells",
                format!("expected cell counts ≥ 1, got {c} (empty grid)"),
            ));
        }
        cells[i] = *c as usize;
    }
    let total: usize = cells.iter().product();
    if total > 200_000_000 {
        return Err(src.error(
            "grid.cells",
            format!("{total} cells is more than this build supports (2e8)"),
        ));
    }
    if g.lower.len() != dim || g.upper.len() != dim {
        return Err(src.error(
            "grid.lower",
            format!("expected {dim} coordinates in grid.lower and grid.upper"),
        ));
    }
    let mut lower_m = [0.0; 3];
    let mut upper_m = [0.0; 3];
    for d in 0..dim {
        lower_m[d] = finite(src, "grid.lower", g.lower[d])?;
        upper_m[d] = finite(src, "grid.upper", g.upper[d])?;
        if upper_m[d] <= lower_m[d] {
            return Err(src.error("grid.upper", format!("expected upper > lower on axis {d}")));
        }
    }
    for d in dim..3 {
        upper_m[d] = 1.0;
    }
    if geometry == Geometry::Axisymmetric && lower_m[0] < 0.0 {
        return Err(src.error("grid.lower", "axisymmetric grids need r ≥ 0 (lower[0] ≥ 0)"));
    }
    let grid = GridSpec {
        geometry,
        dim,
        cells,
        lower_m,
        upper_m,
    };
    Ok(grid)
}
