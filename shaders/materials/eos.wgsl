// Equations of state: twin of src/materials/eos.rs.

// The kind codes and parameter slots (EOS_MIE_GRUNEISEN, MG_S, …) are generated into the
// header from src/materials/models.rs.

// (η, capped ρ) of a Mie-Grüneisen material (eos.rs::mg_state; cap of seed 4.2.1).
fn mg_state(m: u32, rho: f32) -> vec2<f32> {
    let rho_c = min(rho, mats[m].rho_max);
    return vec2<f32>(1.0 - mats[m].rho0 / rho_c, rho_c);
}

// p = A(ρ) + B(ρ) e (eos.rs::eos_ab).
fn eos_ab(m: u32, rho: f32) -> vec2<f32> {
    let mp = mats[m];
    let rho0 = mp.rho0;
    if (mp.eos_kind == EOS_IDEAL_GAS) {
        return vec2<f32>(0.0, (mp.k[IG_GAMMA] - 1.0) * rho);
    } else if (mp.eos_kind == EOS_MIE_GRUNEISEN) {
        let s = mp.k[MG_S];
        let g0 = mp.k[MG_GAMMA0];
        let k0 = mp.k[MG_K0];
        let eta = mg_state(m, rho).x;
        var xi: f32;
        if (eta > 0.0) {
            let den = 1.0 - s * eta;
            xi = k0 * eta * (1.0 - 0.5 * g0 * eta) / (den * den);
        } else {
            xi = k0 * eta;
        }
        var b = g0 * rho;
        if (eta > 0.0) { b = g0 * rho0; }
        return vec2<f32>(xi, b);
    }
    let mu = rho / rho0 - 1.0;
    var c2 = mp.k[PL_C2];
    var c6 = mp.k[PL_C6];
    if (mu < 0.0) { c2 = 0.0; c6 = 0.0; }
    let a = mp.k[PL_C0] + mu * (mp.k[PL_C1] + mu * (c2 + mu * mp.k[PL_C3]));
    let b = (mp.k[PL_C4] + mu * (mp.k[PL_C5] + mu * c6)) * rho0;
    return vec2<f32>(a, b);
}

fn eos_pressure(m: u32, rho: f32, e: f32) -> f32 {
    let ab = eos_ab(m, rho);
    return max(ab.x + ab.y * e, mats[m].p_cut);
}

// Seed eq 4.8 with the energy term (eos.rs::eos_sound_speed2).
fn eos_sound_speed2(m: u32, rho: f32, e: f32, p: f32) -> f32 {
    let mp = mats[m];
    let rho0 = mp.rho0;
    var c2: f32;
    if (mp.eos_kind == EOS_IDEAL_GAS) {
        c2 = mp.k[IG_GAMMA] * p / rho;
    } else if (mp.eos_kind == EOS_MIE_GRUNEISEN) {
        let s = mp.k[MG_S];
        let g0 = mp.k[MG_GAMMA0];
        let k0 = mp.k[MG_K0];
        let st = mg_state(m, rho);
        let eta = st.x;
        let rho_c = st.y;
        if (eta > 0.0) {
            let den = 1.0 - s * eta;
            let dxi = k0 * (1.0 + (s - g0) * eta) / (den * den * den);
            c2 = rho0 / (rho_c * rho_c) * (dxi + g0 * p);
        } else {
            c2 = k0 * rho0 / (rho_c * rho_c) + g0 * (e + p / rho_c);
        }
    } else {
        let mu = rho / rho0 - 1.0;
        var cc2 = mp.k[PL_C2];
        var c6 = mp.k[PL_C6];
        if (mu < 0.0) { cc2 = 0.0; c6 = 0.0; }
        let big_e = rho0 * e;
        let dp_dmu = mp.k[PL_C1] + mu * (2.0 * cc2 + 3.0 * mu * mp.k[PL_C3]) + (mp.k[PL_C5] + 2.0 * c6 * mu) * big_e;
        let b = (mp.k[PL_C4] + mu * (mp.k[PL_C5] + mu * c6)) * rho0;
        c2 = dp_dmu / rho0 + p / (rho * rho) * b;
    }
    return max(c2, mp.c2_min);
}

// Seed eq 4.7 generalised (eos.rs::eos_energy_update).
fn eos_energy_update(m: u32, rho1: f32, e0: f32, p0: f32, q: f32, dv: f32, dw: f32) -> f32 {
    let ab = eos_ab(m, rho1);
    return (e0 - dv * (0.5 * (ab.x + p0) + q) + dw) / (1.0 + 0.5 * ab.y * dv);
}
