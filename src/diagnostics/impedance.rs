//! Material interfaces in 1D (method notes §12.3, seed 4.3.1 / 4.3.3):
//! - `impedance`: an acoustic pulse crossing from material 1 into material 2. Reflected and
//!   transmitted amplitudes against R = (Z2 − Z1)/(Z1 + Z2), T = 2Z2/(Z1 + Z2), Z = ρ0 c0
//!   (seed eq 4.17), and the reflected energy share R² (seed eq 4.18: 1 − 4Z1Z2/(Z1+Z2)²).
//! - `impact`: a flyer at v onto a target at rest. Interface particle velocity and pressure
//!   against the crossing of the two Hugoniots, ρ_A(c_A + s_A(v−u))(v−u) = ρ_B(c_B + s_B u)u.

use serde::Serialize;

use super::hugoniot::jump;
use super::Profile;
use crate::deck::{ImpactSpec, ImpedanceSpec};
use crate::derived::Derived;
use crate::layout::GHOST;
use crate::materials::eos::eos_sound_speed2;
use crate::materials::models::{MG_K0, MG_S};
use crate::materials::{MaterialParams, EOS_MIE_GRUNEISEN};
use crate::scene::Scene;
use crate::solver::HostFields;

/// Cells whose fraction of a material exceeds this count as that material's bulk.
pub const BULK_FRACTION: f64 = 0.99;
/// Cells kept clear of the interface on either side when measuring a plateau (the mixed
/// cell and the one-cell smearing of the viscosity on each side).
pub const INTERFACE_CLEARANCE_CELLS: f64 = 3.0;

/// Acoustic impedance ρ0 c0 of a material at its reference state.
pub fn impedance(mat: &MaterialParams) -> f64 {
    let rho0 = mat.rho0 as f64;
    let p0 = crate::materials::eos::eos_pressure::<f64>(mat, rho0, 0.0);
    rho0 * eos_sound_speed2::<f64>(mat, rho0, 0.0, p0).sqrt()
}

/// The central half of the index span from the first to the last selected index (a
/// plateau without its rise and fall); None when nothing is selected.
fn central_half(sel: &[usize]) -> Option<std::ops::RangeInclusive<usize>> {
    let (a, b) = (*sel.first()?, *sel.last()?);
    Some(a + (b - a) / 4..=b - (b - a) / 4)
}

/// Mean of `v` over an index range.
fn mean(range: std::ops::RangeInclusive<usize>, v: impl Fn(usize) -> f64) -> f64 {
    let n = range.clone().count() as f64;
    range.map(v).sum::<f64>() / n
}

/// Plateau of a pulse: the mean over the central half of the cells (in order) where |p|
/// exceeds half of the largest |p| of the selection; signed.
fn plateau(xs: &[(f64, f64)]) -> f64 {
    let peak = xs.iter().fold(0.0f64, |a, &(_, p)| a.max(p.abs()));
    let idx: Vec<usize> = (0..xs.len())
        .filter(|&k| xs[k].1.abs() >= 0.5 * peak)
        .collect();
    central_half(&idx).map_or(0.0, |r| mean(r, |k| xs[k].1))
}

/// (x, p) of the first-row cells that are bulk material m and at least the clearance from
/// the current interface (where m's fraction crosses ½ nearest to `x_if`).
fn bulk_cells(d: &Derived, m: usize, x_if: f64) -> Vec<(f64, f64)> {
    let (scene, f) = (d.scene, d.raw);
    let l = &scene.layout;
    let clear = INTERFACE_CLEARANCE_CELLS * l.dx as f64;
    let j = GHOST;
    let mut out = Vec::new();
    for i in GHOST..GHOST + l.nx {
        let c = l.idx(i, j);
        let x = l.x_cell(i) as f64;
        if f.vf[m * l.n + c] as f64 > BULK_FRACTION && (x - x_if).abs() >= clear {
            out.push((x, d.pressure[d.at(i, j)]));
        }
    }
    out
}

/// Position of the interface: the ½ crossing of material m's fraction nearest to x0.
fn interface_position(scene: &Scene, f: &HostFields, m: usize, x0: f64) -> f64 {
    let l = &scene.layout;
    let j = GHOST;
    let mut best = x0;
    let mut dist = f64::INFINITY;
    for i in GHOST..GHOST + l.nx - 1 {
        let (a, b) = (
            f.vf[m * l.n + l.idx(i, j)] as f64,
            f.vf[m * l.n + l.idx(i + 1, j)] as f64,
        );
        if (a - 0.5) * (b - 0.5) <= 0.0 && a != b {
            let x = l.x_cell(i) as f64 + (0.5 - a) / (b - a) * l.dx as f64;
            if (x - x0).abs() < dist {
                dist = (x - x0).abs();
                best = x;
            }
        }
    }
    best
}

/// The incident plateau pressure at `incident_time` (recorded by the run loop).
pub fn incident_plateau(d: &Derived, s: &ImpedanceSpec) -> f64 {
    let x_if = interface_position(d.scene, d.raw, s.incident, s.interface_m);
    plateau(&bulk_cells(d, s.incident, x_if))
}

#[derive(Clone, Debug, Serialize)]
pub struct ImpedanceResult {
    pub z_incident: f64,
    pub z_transmitted: f64,
    pub incident_pa: f64,
    pub reflected_pa: f64,
    pub transmitted_pa: f64,
    pub reflected_ratio: f64,
    pub transmitted_ratio: f64,
    pub reflected_ratio_exact: f64,
    pub transmitted_ratio_exact: f64,
    /// Errors in units of the incident amplitude.
    pub err_reflected: f64,
    pub err_transmitted: f64,
    /// Reflected energy share R² measured and exact (seed eq 4.18).
    pub energy_reflected: f64,
    pub energy_reflected_exact: f64,
}

pub fn measure_impedance(d: &Derived, s: &ImpedanceSpec, incident_pa: f64) -> ImpedanceResult {
    let (scene, f) = (d.scene, d.raw);
    let z1 = impedance(&scene.mats[s.incident]);
    let z2 = impedance(&scene.mats[s.transmitted]);
    let r_exact = (z2 - z1) / (z1 + z2);
    let t_exact = 2.0 * z2 / (z1 + z2);
    let x_if = interface_position(scene, f, s.incident, s.interface_m);
    let refl = plateau(&bulk_cells(d, s.incident, x_if));
    let trans = plateau(&bulk_cells(d, s.transmitted, x_if));
    let (rr, tr) = if incident_pa != 0.0 {
        (refl / incident_pa, trans / incident_pa)
    } else {
        (f64::NAN, f64::NAN)
    };
    ImpedanceResult {
        z_incident: z1,
        z_transmitted: z2,
        incident_pa,
        reflected_pa: refl,
        transmitted_pa: trans,
        reflected_ratio: rr,
        transmitted_ratio: tr,
        reflected_ratio_exact: r_exact,
        transmitted_ratio_exact: t_exact,
        err_reflected: rr - r_exact,
        err_transmitted: tr - t_exact,
        energy_reflected: rr * rr,
        energy_reflected_exact: r_exact * r_exact,
    }
}

/// Linear Us–Up reference of a material: (ρ0, c0, s); s = 0 for EOS without one.
pub fn us_up(mat: &MaterialParams) -> (f64, f64, f64) {
    let rho0 = mat.rho0 as f64;
    if mat.eos_kind == EOS_MIE_GRUNEISEN {
        let k0 = mat.k[MG_K0] as f64;
        ((rho0), (k0 / rho0).sqrt(), mat.k[MG_S] as f64)
    } else {
        (rho0, impedance(mat) / rho0, 0.0)
    }
}

/// Crossing of the flyer's and the target's Hugoniots: returns (u, p) by bisection on u.
/// `hugoniot(mat, up)` is the pressure behind a shock of particle-velocity jump up.
pub fn impact_solution(
    flyer: &MaterialParams,
    target: &MaterialParams,
    v: f64,
    hugoniot: impl Fn(&MaterialParams, f64) -> f64,
) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0, v);
    for _ in 0..200 {
        let u = 0.5 * (lo + hi);
        if hugoniot(target, u) < hugoniot(flyer, v - u) {
            lo = u;
        } else {
            hi = u;
        }
    }
    let u = 0.5 * (lo + hi);
    (u, hugoniot(target, u))
}

/// Pressure on a linear Us–Up Hugoniot: p = ρ0 (c0 + s up) up.
pub fn linear_hugoniot(mat: &MaterialParams, up: f64) -> f64 {
    let (rho0, c0, s) = us_up(mat);
    rho0 * (c0 + s * up) * up
}

#[derive(Clone, Debug, Serialize)]
pub struct ImpactResult {
    /// Exact on the linear Us–Up Hugoniots.
    pub u_exact_m_s: f64,
    pub p_exact_pa: f64,
    /// Exact on each EOS's own Rankine-Hugoniot curve (equal for Mie-Grüneisen materials).
    pub u_eos_m_s: f64,
    pub p_eos_pa: f64,
    /// Plateaux in the shocked target and flyer.
    pub p_target_pa: f64,
    pub u_target_m_s: f64,
    pub p_flyer_pa: f64,
    pub u_flyer_m_s: f64,
    pub err_p: f64,
    /// |u − u_exact| / u_exact.
    pub err_u: f64,
    pub err_p_flyer: f64,
    pub err_u_flyer: f64,
}

pub fn measure_impact(d: &Derived, s: &ImpactSpec, pr: &Profile) -> ImpactResult {
    let (scene, f) = (d.scene, d.raw);
    let (fm, tm) = (&scene.mats[s.flyer], &scene.mats[s.target]);
    let v = s.velocity_m_s;
    let (u_ex, p_ex) = impact_solution(fm, tm, v, linear_hugoniot);
    let (u_eos, p_eos) = impact_solution(fm, tm, v, |m, up| jump(m, m.rho0 as f64, 0.0, up).p1_pa);
    let l = &scene.layout;
    let x_if = interface_position(scene, f, s.target, s.interface_m);
    let clear = INTERFACE_CLEARANCE_CELLS * l.dx as f64;
    // Shocked cells on each side: bulk material with p above half the exact value, clear
    // of the interface; the plateau is the mean over the central half of each run.
    let side = |m: usize| -> (f64, f64) {
        let mut sel = Vec::new();
        for (k, x) in pr.x_m.iter().enumerate() {
            let c = l.idx(GHOST + k, GHOST);
            if f.vf[m * l.n + c] as f64 > BULK_FRACTION
                && (x - x_if).abs() >= clear
                && pr.p[k] >= 0.5 * p_ex
            {
                sel.push(k);
            }
        }
        central_half(&sel).map_or((0.0, 0.0), |r| {
            (mean(r.clone(), |k| pr.p[k]), mean(r, |k| pr.u[k]))
        })
    };
    let (pt, ut) = side(s.target);
    let (pf, uf) = side(s.flyer);
    ImpactResult {
        u_exact_m_s: u_ex,
        p_exact_pa: p_ex,
        u_eos_m_s: u_eos,
        p_eos_pa: p_eos,
        p_target_pa: pt,
        u_target_m_s: ut,
        p_flyer_pa: pf,
        u_flyer_m_s: uf,
        err_p: (pt - p_ex) / p_ex,
        err_u: (ut - u_ex) / u_ex,
        err_p_flyer: (pf - p_ex) / p_ex,
        err_u_flyer: (uf - u_ex) / u_ex,
    }
}
