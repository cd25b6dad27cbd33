//! Rankine-Hugoniot jump for any EOS of the library, and the measurement of a simulated
//! steady shock against it (seed eqs 3.6–3.8).

use serde::Serialize;

use super::Profile;
use crate::deck::HugoniotSpec;
use crate::materials::eos::eos_pressure;
use crate::materials::MaterialParams;
use crate::scene::Scene;

/// The shocked state for a particle-velocity jump `up` into material at (ρ0, e0).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Jump {
    pub rho1_kg_m3: f64,
    pub p1_pa: f64,
    pub e1_j_kg: f64,
    pub us_m_s: f64,
}

/// Solve the jump conditions ρ0 Us = ρ1 (Us − up), p1 − p0 = ρ0 Us up,
/// e1 − e0 = ½ (p1 + p0)(1/ρ0 − 1/ρ1) together with the EOS p1 = p(ρ1, e1), by bisection
/// on the compression η = 1 − ρ0/ρ1 (Us = up/η).
pub fn jump(mat: &MaterialParams, rho0: f64, e0: f64, up: f64) -> Jump {
    let p0 = eos_pressure::<f64>(mat, rho0, e0);
    let state = |eta: f64| {
        let rho1 = rho0 / (1.0 - eta);
        let p1 = p0 + rho0 * up * up / eta;
        let e1 = e0 + 0.5 * (p1 + p0) * eta / rho0;
        (rho1, p1, e1, eos_pressure::<f64>(mat, rho1, e1) - p1)
    };
    let eta_hi = if (mat.rho_max as f64) < 1e30 {
        1.0 - rho0 / mat.rho_max as f64
    } else {
        0.999
    };
    let (mut lo, mut hi) = (1e-12, eta_hi);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if state(mid).3 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let eta = 0.5 * (lo + hi);
    let (rho1, p1, e1, _) = state(eta);
    Jump {
        rho1_kg_m3: rho1,
        p1_pa: p1,
        e1_j_kg: e1,
        us_m_s: up / eta,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Measured {
    /// "ok", or why nothing could be measured (then every error is null).
    pub status: String,
    pub exact: Jump,
    pub plateau_p_pa: f64,
    pub plateau_rho_kg_m3: f64,
    pub plateau_u_m_s: f64,
    pub shock_position_m: f64,
    pub shock_position_exact_m: f64,
    /// Relative errors of the plateau against the jump, and of the shock travel.
    pub err_p: f64,
    pub err_rho: f64,
    /// |u − u_exact| / up.
    pub err_u: f64,
    pub err_position: f64,
    /// max p behind the front / p1 − 1.
    pub overshoot: f64,
    /// Cells behind the end of the shock rise until |p − p1| stays within 5 % of p1.
    pub settle_cells: f64,
    /// Width of the shock rise (cells from p1/2 to within 5 % of p1).
    pub rise_cells: f64,
    /// max |p − p1| / p1 between 10 and 40 cells behind the end of the rise.
    pub oscillation_after_10_cells: f64,
}

/// Tolerance band for "settled" in `settle_cells`.
pub const SETTLE_BAND: f64 = 0.05;

pub fn measure(scene: &Scene, h: &HugoniotSpec, pr: &Profile, t_s: f64) -> Measured {
    let mat = &scene.mats[h.material];
    let rho0 = scene.deck.materials[h.material].rho0_kg_m3;
    let ex = jump(mat, rho0, 0.0, h.particle_velocity_m_s);
    let u_behind = h.upstream_velocity_m_s + h.particle_velocity_m_s;
    let x_exact = h.origin_m + (h.upstream_velocity_m_s + ex.us_m_s) * (t_s - h.t_origin_s);
    // Front: scanning from the unshocked (high-x) side, the first crossing of p1/2.
    let half = 0.5 * ex.p1_pa;
    let n = pr.x_m.len();
    let mut front = None;
    for k in (1..n).rev() {
        if pr.p[k - 1] >= half && pr.p[k] < half {
            let s = (half - pr.p[k - 1]) / (pr.p[k] - pr.p[k - 1]);
            front = Some((k - 1, pr.x_m[k - 1] + s * (pr.x_m[k] - pr.x_m[k - 1])));
            break;
        }
    }
    let Some((kf, xf)) = front else {
        return Measured {
            status: format!(
                "no shock front: no cell along the x profile falls from above to below half the jump pressure p1/2 = {half:.4e} Pa (is a piston or a velocity side driving material {} at {} m/s?)",
                scene.deck.materials[h.material].name, h.particle_velocity_m_s
            ),
            exact: ex,
            plateau_p_pa: f64::NAN,
            plateau_rho_kg_m3: f64::NAN,
            plateau_u_m_s: f64::NAN,
            shock_position_m: f64::NAN,
            shock_position_exact_m: x_exact,
            err_p: f64::NAN,
            err_rho: f64::NAN,
            err_u: f64::NAN,
            err_position: f64::NAN,
            overshoot: f64::NAN,
            settle_cells: f64::NAN,
            rise_cells: f64::NAN,
            oscillation_after_10_cells: f64::NAN,
        };
    };
    let dx = if n > 1 { pr.x_m[1] - pr.x_m[0] } else { 1.0 };
    let (a, b) = (
        h.origin_m + 0.25 * (xf - h.origin_m),
        h.origin_m + 0.75 * (xf - h.origin_m),
    );
    let (mut sp, mut sr, mut su, mut cnt) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..n {
        if pr.x_m[k] >= a && pr.x_m[k] <= b {
            sp += pr.p[k];
            sr += pr.rho[k];
            su += pr.u[k];
            cnt += 1.0;
        }
    }
    let cnt = f64::max(cnt, 1.0);
    let (pp, pr_, pu) = (sp / cnt, sr / cnt, su / cnt);
    // The post-shock region starts where the pressure, coming from the front, first
    // reaches within SETTLE_BAND of p1; oscillations are measured behind that point.
    let mut pmax: f64 = 0.0;
    let mut k_rise = None;
    for k in (0..=kf).rev() {
        if pr.x_m[k] < a {
            break;
        }
        pmax = pmax.max(pr.p[k]);
        if k_rise.is_none() && pr.p[k] >= (1.0 - SETTLE_BAND) * ex.p1_pa {
            k_rise = Some(k);
        }
    }
    let mut settle = 0.0;
    let mut osc: f64 = 0.0;
    if let Some(k0) = k_rise {
        for k in (0..=k0).rev() {
            if pr.x_m[k] < a {
                break;
            }
            let behind = (pr.x_m[k0] - pr.x_m[k]) / dx;
            let dev = (pr.p[k] - ex.p1_pa).abs() / ex.p1_pa;
            if dev > SETTLE_BAND {
                settle = behind;
            }
            if (10.0..=40.0).contains(&behind) {
                osc = osc.max(dev);
            }
        }
    }
    Measured {
        status: "ok".into(),
        exact: ex,
        plateau_p_pa: pp,
        plateau_rho_kg_m3: pr_,
        plateau_u_m_s: pu,
        shock_position_m: xf,
        shock_position_exact_m: x_exact,
        err_p: (pp - ex.p1_pa) / ex.p1_pa,
        err_rho: (pr_ - ex.rho1_kg_m3) / ex.rho1_kg_m3,
        err_u: (pu - u_behind) / h.particle_velocity_m_s,
        err_position: (xf - x_exact) / (x_exact - h.origin_m),
        overshoot: pmax / ex.p1_pa - 1.0,
        settle_cells: settle,
        rise_cells: k_rise.map(|k| (xf - pr.x_m[k]) / dx).unwrap_or(f64::NAN),
        oscillation_after_10_cells: osc,
    }
}
