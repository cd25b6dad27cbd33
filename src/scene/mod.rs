//! Scene: the grid, materials and initial state built from a validated deck. Regions are
//! applied in order (later override earlier); a cut cell gets its volume fractions by
//! sub-cell sampling (true-volume weighted in axisymmetry).

use crate::deck::{Deck, DeckError, Region, Shape, Source};
use crate::layout::{Layout, Params, GHOST};
use crate::materials::eos::eos_ab;
use crate::materials::MaterialParams;

/// Sub-cell samples per axis in a cut cell (one whose corners and centre do not all lie in
/// the same region): a surface is then placed to 1/64 of a cell width on average.
pub const SAMPLES_PER_AXIS: usize = 32;

pub struct Scene {
    pub deck: Deck,
    pub layout: Layout,
    pub params: Params,
    pub mats: Vec<MaterialParams>,
    /// Initial per-material fields (index m·N + c) and node velocities.
    pub vf: Vec<f32>,
    pub rho: Vec<f32>,
    pub e: Vec<f32>,
    pub ux: Vec<f32>,
    pub uy: Vec<f32>,
    /// Some cell holds void at the start (ghosts always carry material, so no boundary
    /// brings void in).
    pub has_void: bool,
    /// Input that runs but is probably not what was meant (printed before the run and
    /// kept in summary.json).
    pub warnings: Vec<String>,
    /// The deck text the scene was built from (`--set`s applied), and the deck's directory
    /// (materials.toml): what a checkpoint records to rebuild the scene.
    pub deck_text: String,
    pub deck_dir: Option<std::path::PathBuf>,
}

/// Extent of a shape per grid axis (None: the whole grid).
fn shape_bounds(shape: &Shape) -> Option<([f64; 2], [f64; 2])> {
    match shape {
        Shape::All => None,
        Shape::Box { lower, upper } => Some((*lower, *upper)),
        Shape::Cylinder {
            radius,
            center,
            z_range,
        } => Some(if z_range[1] > z_range[0] {
            ([0.0, z_range[0]], [*radius, z_range[1]])
        } else {
            (
                [center[0] - radius, center[1] - radius],
                [center[0] + radius, center[1] + radius],
            )
        }),
        Shape::Polygon { points } => {
            let mut lo = [f64::MAX; 2];
            let mut hi = [f64::MIN; 2];
            for p in points {
                for d in 0..2 {
                    lo[d] = lo[d].min(p[d]);
                    hi[d] = hi[d].max(p[d]);
                }
            }
            Some((lo, hi))
        }
    }
}

/// The largest `time.cfl` at which a ballistic outcome with strength was found to hold
/// (docs/ballistic_scenes.md, "Time step"): SS109 on 5.0 mm at 0.2 mm cells stops with
/// the same depth at 0.3 and 0.5, one cell deeper at 0.7, and perforates at 0.9.
pub const CFL_STRENGTH_TESTED: f64 = 0.7;

/// Warnings about input that is accepted but probably unintended.
fn input_warnings(deck: &Deck) -> Vec<String> {
    let mut w = Vec::new();
    let g = &deck.grid;
    let dim = g.cells.len();
    let axes = ["x", "y"];
    for (k, r) in deck.regions.iter().enumerate() {
        let Some((lo, hi)) = shape_bounds(&r.shape) else {
            continue;
        };
        for d in 0..dim.min(2) {
            let tol = 1e-9 * (g.upper_m[d] - g.lower_m[d]);
            let below = g.lower_m[d] - lo[d];
            let above = hi[d] - g.upper_m[d];
            for (amount, side) in [(below, "low"), (above, "high")] {
                if amount > tol {
                    w.push(format!(
                        "region.{k} extends {amount:.4e} m beyond the grid's {}_{side} side: the part outside is not simulated",
                        axes[d]
                    ));
                }
            }
        }
    }
    if deck.materials.iter().any(|m| m.solid.is_some()) && deck.time.cfl > CFL_STRENGTH_TESTED {
        w.push(format!(
            "time.cfl = {} with strength: above {CFL_STRENGTH_TESTED}, where the SS109 deck at 0.2 mm turned from stopped to perforated (at 0.9; docs/ballistic_scenes.md, \"Time step\"); check the outcome at 0.5",
            deck.time.cfl
        ));
    }
    if deck.diagnostics.hugoniot.is_some() {
        let moving = deck
            .regions
            .iter()
            .any(|r| r.velocity_m_s.iter().any(|v| *v != 0.0));
        let driven = deck
            .boundaries
            .iter()
            .any(|b| matches!(b, crate::deck::Bc::Velocity { .. }));
        if !moving && !driven {
            w.push(
                "diagnostics.hugoniot: no region moves and no side is a velocity boundary, so nothing drives the shock it measures"
                    .into(),
            );
        }
    }
    w
}

fn inside(shape: &Shape, x: f64, y: f64, dim: usize) -> bool {
    match shape {
        Shape::All => true,
        Shape::Box { lower, upper } => {
            x >= lower[0] && x <= upper[0] && (dim < 2 || (y >= lower[1] && y <= upper[1]))
        }
        Shape::Cylinder {
            radius,
            center,
            z_range,
        } => {
            if z_range[1] > z_range[0] {
                x.abs() <= *radius && y >= z_range[0] && y <= z_range[1]
            } else {
                let (dx, dy) = (x - center[0], y - center[1]);
                dx * dx + dy * dy <= radius * radius
            }
        }
        Shape::Polygon { points } => {
            // Even-odd rule.
            let mut c = false;
            let n = points.len();
            for k in 0..n {
                let (a, b) = (points[k], points[(k + 1) % n]);
                if (a[1] > y) != (b[1] > y) {
                    let xi = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                    if x < xi {
                        c = !c;
                    }
                }
            }
            c
        }
    }
}

/// Specific internal energy of a region's material from its energy or pressure key.
fn region_energy(
    src: &Source,
    k: usize,
    r: &Region,
    mat: &MaterialParams,
    rho: f64,
) -> Result<f64, DeckError> {
    if let Some(e) = r.energy_j_kg {
        return Ok(e);
    }
    if let Some(p) = r.pressure_pa {
        let (a, b) = eos_ab::<f64>(mat, rho);
        if b.abs() < 1e-30 {
            return Err(src.error(
                &format!("region.{k}.pressure"),
                "this EOS has no energy term (B = 0), so pressure cannot set the state; give density instead",
            ));
        }
        let e = (p - a) / b;
        if e < 0.0 {
            return Err(src.error(
                &format!("region.{k}.pressure"),
                format!("pressure {p} Pa at density {rho} kg/m³ needs a negative energy ({e:.4e} J/kg); expected a state on or above the cold curve"),
            ));
        }
        return Ok(e);
    }
    Ok(0.0)
}

impl Scene {
    /// Do the passes skip quiet tiles (docs/performance.md, "Quiet tiles")? Only a scene
    /// with void has any, and the deck can turn it off (`hydro.skip_quiet_tiles`).
    pub fn skips_quiet_tiles(&self) -> bool {
        self.has_void && self.deck.hydro.skip_quiet_tiles
    }

    pub fn build(deck: Deck, src: &Source) -> Result<Scene, DeckError> {
        let layout = Layout::new(&deck);
        let params = Params::new(&deck, &layout);
        let mats: Vec<MaterialParams> = deck.materials.iter().map(|m| m.params()).collect();
        let l = &layout;
        let nm = l.nmat;
        let mut vf = vec![0f32; nm * l.n];
        let mut rho = vec![0f32; nm * l.n];
        let mut e = vec![0f32; nm * l.n];
        let mut cell_mass = vec![0f64; l.n];
        let mut cell_mom = vec![[0f64; 2]; l.n];
        // Per-region state.
        let mut reg_rho = Vec::new();
        let mut reg_e = Vec::new();
        for (k, r) in deck.regions.iter().enumerate() {
            match r.material {
                Some(m) => {
                    let d = r.density_kg_m3.unwrap_or(deck.materials[m].rho0_kg_m3);
                    reg_rho.push(d);
                    reg_e.push(region_energy(src, k, r, &mats[m], d)?);
                }
                None => {
                    reg_rho.push(0.0);
                    reg_e.push(0.0);
                }
            }
        }
        let s_y = if l.dim > 1 { SAMPLES_PER_AXIS } else { 1 };
        let s_x = SAMPLES_PER_AXIS;
        let nreg = deck.regions.len();
        // Rows are filled independently on the pool (each cell's arithmetic as before, so
        // the state does not depend on the thread count); per row: every material's
        // fraction, density and energy, each cell's mass and momentum, and the sample
        // weight each region got.
        struct RowFill {
            vf: Vec<f32>,
            rho: Vec<f32>,
            e: Vec<f32>,
            mass: Vec<f64>,
            mom: Vec<[f64; 2]>,
            filled: Vec<f64>,
        }
        use rayon::prelude::*;
        let fill_row = |j: usize| -> RowFill {
            let mut row = RowFill {
                vf: vec![0f32; nm * l.nx],
                rho: vec![0f32; nm * l.nx],
                e: vec![0f32; nm * l.nx],
                mass: vec![0f64; l.nx],
                mom: vec![[0f64; 2]; l.nx],
                filled: vec![0f64; nreg],
            };
            let mut w = vec![0f64; nreg];
            let mut mmass = vec![0f64; nm];
            let mut menergy = vec![0f64; nm];
            for i in GHOST..GHOST + l.nx {
                w.iter_mut().for_each(|x| *x = 0.0);
                let mut wsum = 0.0;
                // Corners and centre in one region: the whole cell is that region (features
                // smaller than a cell that touch none of these 5 points are not resolved).
                let owner = |x: f64, y: f64| {
                    (0..nreg)
                        .rev()
                        .find(|&k| inside(&deck.regions[k].shape, x, y, l.dim))
                };
                let (xa, xb) = (l.x_node(i) as f64, l.x_node(i + 1) as f64);
                let (ya, yb) = if l.dim > 1 {
                    let y0 = l.y0 as f64 + (j - GHOST) as f64 * l.dy as f64;
                    (y0, y0 + l.dy as f64)
                } else {
                    (0.0, 0.0)
                };
                let probe = [
                    owner(xa, ya),
                    owner(xb, ya),
                    owner(xa, yb),
                    owner(xb, yb),
                    owner(0.5 * (xa + xb), 0.5 * (ya + yb)),
                ];
                let uniform = probe.iter().all(|p| *p == probe[0]);
                let (s_x, s_y) = if uniform { (1, 1) } else { (s_x, s_y) };
                for sy in 0..s_y {
                    for sx in 0..s_x {
                        let x = l.x_node(i) as f64 + (sx as f64 + 0.5) / s_x as f64 * l.dx as f64;
                        let y = if l.dim > 1 {
                            l.y0 as f64
                                + ((j - GHOST) as f64 + (sy as f64 + 0.5) / s_y as f64)
                                    * l.dy as f64
                        } else {
                            0.0
                        };
                        let weight = if l.axisymmetric { x.abs() } else { 1.0 };
                        wsum += weight;
                        if let Some(k) = (0..nreg)
                            .rev()
                            .find(|&k| inside(&deck.regions[k].shape, x, y, l.dim))
                        {
                            w[k] += weight;
                        }
                    }
                }
                for (k, x) in row.filled.iter_mut().enumerate() {
                    *x += w[k];
                }
                let c = i - GHOST;
                let vol = l.volume(i).abs() as f64;
                mmass.iter_mut().for_each(|x| *x = 0.0);
                menergy.iter_mut().for_each(|x| *x = 0.0);
                for (k, r) in deck.regions.iter().enumerate() {
                    if w[k] == 0.0 {
                        continue;
                    }
                    let frac = w[k] / wsum;
                    if let Some(m) = r.material {
                        row.vf[m * l.nx + c] += frac as f32;
                        let mass = frac * vol * reg_rho[k];
                        mmass[m] += mass;
                        menergy[m] += mass * reg_e[k];
                        row.mass[c] += mass;
                        row.mom[c][0] += mass * r.velocity_m_s[0];
                        row.mom[c][1] += mass * r.velocity_m_s[1];
                    }
                }
                for m in 0..nm {
                    let k = m * l.nx + c;
                    if row.vf[k] > 0.0 && mmass[m] > 0.0 {
                        row.rho[k] = (mmass[m] / (row.vf[k] as f64 * vol)) as f32;
                        row.e[k] = (menergy[m] / mmass[m]) as f32;
                    } else {
                        row.vf[k] = 0.0;
                    }
                }
            }
            row
        };
        let rows: Vec<RowFill> = (GHOST..GHOST + l.ny)
            .into_par_iter()
            .map(fill_row)
            .collect();
        let mut filled = vec![0f64; nreg];
        for (r, row) in rows.iter().enumerate() {
            let c0 = l.idx(GHOST, GHOST + r);
            for m in 0..nm {
                let (dst, src) = (m * l.n + c0..m * l.n + c0 + l.nx, m * l.nx..(m + 1) * l.nx);
                vf[dst.clone()].copy_from_slice(&row.vf[src.clone()]);
                rho[dst.clone()].copy_from_slice(&row.rho[src.clone()]);
                e[dst].copy_from_slice(&row.e[src]);
            }
            cell_mass[c0..c0 + l.nx].copy_from_slice(&row.mass);
            cell_mom[c0..c0 + l.nx].copy_from_slice(&row.mom);
            for (f, x) in filled.iter_mut().zip(&row.filled) {
                *f += x;
            }
        }
        if let Some(k) = (0..nreg).find(|&k| filled[k] == 0.0) {
            return Err(src.error(
                &format!("region.{k}"),
                "this region fills no cell: it lies outside the grid or under the regions after it",
            ));
        }
        let mut ux = vec![0f32; l.n];
        let mut uy = vec![0f32; l.n];
        for j in GHOST..=GHOST + l.ny {
            for i in GHOST..=GHOST + l.nx {
                let (mut m, mut px, mut py) = (0.0, 0.0, 0.0);
                for (ci, cj) in [(i - 1, j - 1), (i, j - 1), (i - 1, j), (i, j)] {
                    if l.interior_cell(ci, cj) {
                        let c = l.idx(ci, cj);
                        m += cell_mass[c];
                        px += cell_mom[c][0];
                        py += cell_mom[c][1];
                    }
                }
                if m > 0.0 {
                    ux[l.idx(i, j)] = (px / m) as f32;
                    uy[l.idx(i, j)] = (py / m) as f32;
                }
            }
        }
        // The initial velocity obeys the boundary conditions: no node on a wall or the axis
        // starts with a normal velocity (a bar touching a wall is already stopped there).
        for j in GHOST..=GHOST + l.ny {
            for i in GHOST..=GHOST + l.nx {
                let n = l.idx(i, j);
                let (mut vx, mut vy) = (ux[n], uy[n]);
                crate::model::boundary::apply_node_bc(l, &params, 0.0, i, j, &mut vx, &mut vy);
                ux[n] = vx;
                uy[n] = vy;
            }
        }
        let vf_min = deck.hydro.volume_fraction_min as f32;
        let mut has_void = false;
        for j in GHOST..GHOST + l.ny {
            for i in GHOST..GHOST + l.nx {
                let c = l.idx(i, j);
                let s: f32 = (0..nm).map(|m| vf[m * l.n + c]).sum();
                if s < 1.0 - vf_min {
                    has_void = true;
                }
            }
        }
        let mut layout = layout;
        layout.pure1 = nm == 1 && !has_void;
        if layout.pure1 {
            // One material without void: fraction 1 in every cell, ghosts included, which
            // no pass then writes (passes::Row::constant). A cell two regions share may sum
            // to within round-off of 1; its density takes the difference, so its mass stays.
            for (f, r) in vf.iter_mut().zip(rho.iter_mut()) {
                if *f > 0.0 {
                    *r = (*r as f64 * *f as f64) as f32;
                }
                *f = 1.0;
            }
        }
        let warnings = input_warnings(&deck);
        Ok(Scene {
            deck,
            layout,
            params,
            mats,
            vf,
            rho,
            e,
            ux,
            uy,
            has_void,
            warnings,
            deck_text: src.text.clone(),
            deck_dir: None,
        })
    }
}
