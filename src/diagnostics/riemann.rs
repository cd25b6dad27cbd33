//! Exact Riemann solver for the ideal gas (Toro, "Riemann Solvers and Numerical Methods for
//! Fluid Dynamics", ch. 4): star pressure by Newton iteration on the pressure function,
//! then sampling of the self-similar solution; and the L1 error of a simulated profile.

use serde::Serialize;

use super::Profile;
use crate::deck::RiemannSpec;

#[derive(Clone, Copy, Debug)]
pub struct Star {
    pub p: f64,
    pub u: f64,
}

fn sound(g: f64, s: [f64; 3]) -> f64 {
    (g * s[2] / s[0]).sqrt()
}

/// Toro eq 4.6–4.7: f_K(p) and its derivative.
fn f_k(g: f64, p: f64, s: [f64; 3]) -> (f64, f64) {
    let (rho, pk) = (s[0], s[2]);
    let c = sound(g, s);
    if p > pk {
        let a = 2.0 / ((g + 1.0) * rho);
        let b = (g - 1.0) / (g + 1.0) * pk;
        let q = (a / (p + b)).sqrt();
        ((p - pk) * q, q * (1.0 - 0.5 * (p - pk) / (b + p)))
    } else {
        // Rarefaction (Toro eqs 4.7, 4.37).
        let z = (g - 1.0) / (2.0 * g);
        let f = 2.0 * c / (g - 1.0) * ((p / pk).powf(z) - 1.0);
        (f, (p / pk).powf(-(g + 1.0) / (2.0 * g)) / (rho * c))
    }
}

/// Star-region pressure and velocity (Toro section 4.3.1).
pub fn star(g: f64, l: [f64; 3], r: [f64; 3]) -> Star {
    let du = r[1] - l[1];
    // Two-rarefaction guess (Toro eq 4.46), robust for all Sod-type states.
    let (cl, cr) = (sound(g, l), sound(g, r));
    let z = (g - 1.0) / (2.0 * g);
    let mut p =
        ((cl + cr - 0.5 * (g - 1.0) * du) / (cl / l[2].powf(z) + cr / r[2].powf(z))).powf(1.0 / z);
    p = p.max(1e-12);
    for _ in 0..100 {
        let (fl, dl) = f_k(g, p, l);
        let (fr, dr) = f_k(g, p, r);
        let dp = (fl + fr + du) / (dl + dr);
        let pn = (p - dp).max(1e-14 * p);
        let change = 2.0 * (pn - p).abs() / (pn + p);
        p = pn;
        if change < 1e-14 {
            break;
        }
    }
    let (fl, _) = f_k(g, p, l);
    let (fr, _) = f_k(g, p, r);
    Star {
        p,
        u: 0.5 * (l[1] + r[1]) + 0.5 * (fr - fl),
    }
}

/// Solution (ρ, u, p) at similarity coordinate ξ = (x − x0)/t (Toro section 4.5).
pub fn sample(g: f64, l: [f64; 3], r: [f64; 3], st: Star, xi: f64) -> [f64; 3] {
    let gm = (g - 1.0) / (g + 1.0);
    if xi <= st.u {
        let c = sound(g, l);
        if st.p > l[2] {
            let sl =
                l[1] - c * ((g + 1.0) / (2.0 * g) * st.p / l[2] + (g - 1.0) / (2.0 * g)).sqrt();
            if xi <= sl {
                l
            } else {
                let pr = st.p / l[2];
                [l[0] * (pr + gm) / (gm * pr + 1.0), st.u, st.p]
            }
        } else {
            let shl = l[1] - c;
            let cstar = c * (st.p / l[2]).powf((g - 1.0) / (2.0 * g));
            let stl = st.u - cstar;
            if xi <= shl {
                l
            } else if xi >= stl {
                [l[0] * (st.p / l[2]).powf(1.0 / g), st.u, st.p]
            } else {
                let k = 2.0 / (g + 1.0) + gm / c * (l[1] - xi);
                let rho = l[0] * k.powf(2.0 / (g - 1.0));
                let u = 2.0 / (g + 1.0) * (c + (g - 1.0) / 2.0 * l[1] + xi);
                [rho, u, l[2] * k.powf(2.0 * g / (g - 1.0))]
            }
        }
    } else {
        let c = sound(g, r);
        if st.p > r[2] {
            let sr =
                r[1] + c * ((g + 1.0) / (2.0 * g) * st.p / r[2] + (g - 1.0) / (2.0 * g)).sqrt();
            if xi >= sr {
                r
            } else {
                let pr = st.p / r[2];
                [r[0] * (pr + gm) / (gm * pr + 1.0), st.u, st.p]
            }
        } else {
            let shr = r[1] + c;
            let cstar = c * (st.p / r[2]).powf((g - 1.0) / (2.0 * g));
            let str_ = st.u + cstar;
            if xi >= shr {
                r
            } else if xi <= str_ {
                [r[0] * (st.p / r[2]).powf(1.0 / g), st.u, st.p]
            } else {
                let k = 2.0 / (g + 1.0) - gm / c * (r[1] - xi);
                let rho = r[0] * k.powf(2.0 / (g - 1.0));
                let u = 2.0 / (g + 1.0) * (-c + (g - 1.0) / 2.0 * r[1] + xi);
                [rho, u, r[2] * k.powf(2.0 * g / (g - 1.0))]
            }
        }
    }
}

/// Sub-cell samples for the exact cell average.
pub const CELL_SAMPLES: usize = 16;

#[derive(Clone, Debug, Serialize)]
pub struct Measured {
    pub p_star: f64,
    pub u_star: f64,
    /// L1 norms (1/L) Σ |q − q_exact| Δx of density, velocity and pressure.
    pub l1_density: f64,
    pub l1_velocity: f64,
    pub l1_pressure: f64,
    /// L1 norm of the specific internal energy e = p/((γ − 1)ρ).
    pub l1_energy: f64,
    /// The cell at the contact (x = diaphragm + u* t): simulated and exact cell-average
    /// density and specific energy, and their relative errors. Where the contact separates
    /// two densities (Sod) the cell straddles it and these say little; where it does not
    /// (a double rarefaction) they show heating or cooling of the centre.
    pub centre_density: f64,
    pub centre_density_exact: f64,
    pub centre_density_error: f64,
    pub centre_energy: f64,
    pub centre_energy_exact: f64,
    pub centre_energy_error: f64,
    pub cells: usize,
}

/// Exact cell average of (ρ, u, p, ρe) over the cell of centre x and width dx.
fn cell_average(r: &RiemannSpec, st: Star, x: f64, dx: f64, t: f64) -> [f64; 4] {
    let mut ex = [0.0; 4];
    for s in 0..CELL_SAMPLES {
        let xs = x + ((s as f64 + 0.5) / CELL_SAMPLES as f64 - 0.5) * dx;
        let v = sample(
            r.gamma,
            r.left,
            r.right,
            st,
            (xs - r.diaphragm_m) / t.max(1e-300),
        );
        let w = [v[0], v[1], v[2], v[2] / (r.gamma - 1.0)];
        for q in 0..4 {
            ex[q] += w[q] / CELL_SAMPLES as f64;
        }
    }
    ex
}

pub fn measure(r: &RiemannSpec, pr: &Profile, dx: f64, t: f64) -> Measured {
    let st = star(r.gamma, r.left, r.right);
    let (mut l1r, mut l1u, mut l1p, mut l1e) = (0.0, 0.0, 0.0, 0.0);
    let n = pr.x_m.len();
    let x_contact = r.diaphragm_m + st.u * t;
    let mut centre = 0;
    for k in 0..n {
        let ex = cell_average(r, st, pr.x_m[k], dx, t);
        l1r += (pr.rho[k] - ex[0]).abs();
        l1u += (pr.u[k] - ex[1]).abs();
        l1p += (pr.p[k] - ex[2]).abs();
        l1e += (pr.e[k] - ex[3] / ex[0]).abs();
        if (pr.x_m[k] - x_contact).abs() < (pr.x_m[centre] - x_contact).abs() {
            centre = k;
        }
    }
    let nf = n.max(1) as f64;
    let (rho_c, e_c, rho_x, e_x) = if n > 0 {
        let ex = cell_average(r, st, pr.x_m[centre], dx, t);
        (pr.rho[centre], pr.e[centre], ex[0], ex[3] / ex[0])
    } else {
        (0.0, 0.0, 0.0, 0.0)
    };
    Measured {
        p_star: st.p,
        u_star: st.u,
        l1_density: l1r / nf,
        l1_velocity: l1u / nf,
        l1_pressure: l1p / nf,
        l1_energy: l1e / nf,
        centre_density: rho_c,
        centre_density_exact: rho_x,
        centre_density_error: rho_c / rho_x - 1.0,
        centre_energy: e_c,
        centre_energy_exact: e_x,
        centre_energy_error: e_c / e_x - 1.0,
        cells: n,
    }
}
