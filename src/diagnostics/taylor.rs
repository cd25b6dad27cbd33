//! Taylor-bar measurements: final length on the axis, mushroom (impact-face) diameter,
//! largest plastic strain, against Taylor's formula L_f/L0 = exp(−ρv²/(2σy)) (seed eq 2.10).

use serde::Serialize;

use crate::deck::TaylorSpec;
use crate::layout::{GHOST, S_DMG, S_EPS};
use crate::scene::Scene;
use crate::solver::HostFields;

/// The material surface is where its volume fraction crosses one half.
pub const SURFACE_FRACTION: f32 = 0.5;

#[derive(Clone, Debug, Serialize)]
pub struct Measured {
    pub final_length_m: f64,
    pub lf_over_l0: f64,
    /// Taylor's formula with the deck's σy, and the relative deviation from it.
    pub taylor_formula: f64,
    pub deviation_from_formula: f64,
    pub mushroom_diameter_m: f64,
    pub max_plastic_strain: f64,
    /// Mass-weighted mean plastic strain of the bar (a robust summary of the plastic
    /// field, unlike its maximum in a few foot cells).
    pub mean_plastic_strain: f64,
    /// Mass fraction of the bar that has failed (damage ≥ 1).
    pub failed_mass_fraction: f64,
}

/// Position where `v` falls through SURFACE_FRACTION going outwards along a grid line.
fn surface(values: &[(f64, f32)]) -> f64 {
    let mut last = 0.0;
    for k in 0..values.len() {
        if values[k].1 >= SURFACE_FRACTION {
            last = match values.get(k + 1) {
                Some(&(x1, v1)) if v1 < SURFACE_FRACTION => {
                    let (x0, v0) = values[k];
                    x0 + (SURFACE_FRACTION - v0) as f64 / (v1 - v0) as f64 * (x1 - x0)
                }
                _ => values[k].0,
            };
        }
    }
    last
}

pub fn measure(scene: &Scene, t: &TaylorSpec, f: &HostFields) -> Measured {
    let l = &scene.layout;
    let m = t.material;
    let axis: Vec<(f64, f32)> = (0..l.ny)
        .map(|j| {
            (
                l.y_cell(GHOST + j) as f64,
                f.vf[m * l.n + l.idx(GHOST, GHOST + j)],
            )
        })
        .collect();
    let foot: Vec<(f64, f32)> = (0..l.nx)
        .map(|i| {
            (
                l.x_cell(GHOST + i) as f64,
                f.vf[m * l.n + l.idx(GHOST + i, GHOST)],
            )
        })
        .collect();
    // Surfaces sit half a cell beyond the last cell centre above the fraction when the next
    // cell is already empty; interpolating between centres gives that.
    let z0 = l.y0 as f64;
    let lf = surface(&axis) - z0;
    let rf = surface(&foot);
    let mut eps_max: f64 = 0.0;
    let (mut mass, mut eps_mass, mut failed) = (0.0, 0.0, 0.0);
    if l.solid(m) {
        for j in GHOST..GHOST + l.ny {
            for i in GHOST..GHOST + l.nx {
                let c = l.idx(i, j);
                let k = m * l.n + c;
                let eps = f.sv[l.sidx(S_EPS, m, c)] as f64;
                if f.vf[k] >= SURFACE_FRACTION {
                    eps_max = eps_max.max(eps);
                }
                let dm = f.vf[k] as f64 * f.rho[k] as f64 * l.volume(i).abs() as f64;
                mass += dm;
                eps_mass += dm * eps;
                if f.sv[l.sidx(S_DMG, m, c)] >= 1.0 {
                    failed += dm;
                }
            }
        }
    }
    let rho = scene.deck.materials[m].rho0_kg_m3;
    let formula = (-rho * t.velocity_m_s.powi(2) / (2.0 * t.yield_pa)).exp();
    let ratio = lf / t.length_m;
    Measured {
        final_length_m: lf,
        lf_over_l0: ratio,
        taylor_formula: formula,
        deviation_from_formula: ratio / formula - 1.0,
        mushroom_diameter_m: 2.0 * rf,
        max_plastic_strain: eps_max,
        mean_plastic_strain: if mass > 0.0 { eps_mass / mass } else { 0.0 },
        failed_mass_fraction: if mass > 0.0 { failed / mass } else { 0.0 },
    }
}
