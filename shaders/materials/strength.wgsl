// Strength and damage laws: twin of src/materials/strength.rs.

// The kind codes and parameter slots (STRENGTH_JOHNSON_COOK, JC_A, DAMAGE_JC_SOFTENING,
// JCD_D1, …) are generated into the header from src/materials/models.rs.
const STRENGTH_NONE: u32 = 0u;
const DAMAGE_NONE: u32 = 0u;
const S_XX: u32 = 0u;
const S_YY: u32 = 1u;
const S_XY: u32 = 2u;
const S_EPS: u32 = 3u;
const S_DMG: u32 = 4u;
const ZA_RATE_MIN: f32 = 1.0;
const FAILURE_STRAIN_MIN: f32 = 1e-4;
const SIGMA_EQ_TINY: f32 = 1.0;
const SG_T_REF_K: f32 = 300.0;

// Whether material m has strength state (Layout::solid).
fn solid(m: u32) -> bool { return ((SOLID_MASK >> m) & 1u) == 1u; }
// Strength component q of solid m in cell c: solids one after another (Layout::sidx).
fn sidx(q: u32, m: u32, c: u32) -> u32 {
    return (q * NSOLID + countOneBits(SOLID_MASK & ((1u << m) - 1u))) * N + c;
}

fn temperature(m: u32, e: f32) -> f32 { return mats[m].t_room + e / mats[m].cv; }

fn homologous(m: u32, t: f32) -> f32 {
    let tr = mats[m].t_room;
    return clamp((t - tr) / (mats[m].t_melt - tr), 0.0, 1.0);
}

fn sg_melt(m: u32, eta: f32) -> f32 {
    let y = mats[m].y;
    return y[SG_T_M0] * exp(2.0 * y[SG_A] * (1.0 - 1.0 / eta)) * pow(eta, 2.0 * (y[SG_GAMMA0] - y[SG_A] - 1.0 / 3.0));
}

fn shear_modulus(m: u32, rho: f32, p: f32, t: f32) -> f32 {
    let mp = mats[m];
    let g0 = mp.shear_g;
    if (mp.strength_kind == STRENGTH_STEINBERG_GUINAN) {
        let eta = rho / mp.rho0;
        if (t >= sg_melt(m, eta)) { return 0.0; }
        let g = g0 * (1.0 + mp.y[SG_GP] * max(p, 0.0) / pow(eta, 1.0 / 3.0) + mp.y[SG_GT] * (t - SG_T_REF_K));
        return max(g, 0.0);
    }
    if (t >= mp.t_melt) { return 0.0; }
    return g0;
}

fn yield_stress(m: u32, eps_p: f32, rate: f32, t: f32, rho: f32, p: f32) -> f32 {
    let mp = mats[m];
    let y = mp.y;
    let eps = max(eps_p, 0.0);
    var yv = 0.0;
    if (mp.strength_kind == STRENGTH_ELASTIC_PLASTIC) {
        if (t >= mp.t_melt) { yv = 0.0; } else { yv = y[EPP_Y0] + y[EPP_H] * eps; }
    } else if (mp.strength_kind == STRENGTH_JOHNSON_COOK) {
        let ts = homologous(m, t);
        let rs = max(rate / y[JC_EPS_DOT0], 1.0);
        var hard = y[JC_A];
        if (eps > 0.0) { hard = y[JC_A] + y[JC_B] * pow(eps, y[JC_N]); }
        var soft = 1.0;
        if (ts >= 1.0) { soft = 0.0; } else if (ts > 0.0) { soft = 1.0 - pow(ts, y[JC_M]); }
        yv = hard * (1.0 + y[JC_C] * log(rs)) * soft;
    } else if (mp.strength_kind == STRENGTH_STEINBERG_GUINAN) {
        let g = shear_modulus(m, rho, p, t);
        let work = y[SG_Y0] * pow(1.0 + y[SG_BETA] * (eps + y[SG_EPS_I]), y[SG_N]);
        yv = min(work, y[SG_Y_MAX]) * g / mp.shear_g;
    } else if (mp.strength_kind == STRENGTH_ZERILLI_ARMSTRONG_BCC || mp.strength_kind == STRENGTH_ZERILLI_ARMSTRONG_FCC) {
        if (t < mp.t_melt) {
            let lr = log(max(rate, ZA_RATE_MIN));
            if (mp.strength_kind == STRENGTH_ZERILLI_ARMSTRONG_BCC) {
                let th = exp(-y[ZAB_C3] * t + y[ZAB_C4] * t * lr);
                var ep = 0.0;
                if (eps > 0.0) { ep = pow(eps, y[ZAB_N]); }
                yv = y[ZAB_C0] + y[ZAB_C1] * th + y[ZAB_C5] * ep;
            } else {
                let th = exp(-y[ZAF_C3] * t + y[ZAF_C4] * t * lr);
                yv = y[ZAF_C0] + y[ZAF_C2] * sqrt(eps) * th;
            }
        }
    }
    return max(yv, 0.0);
}

fn failure_strain(m: u32, triaxiality: f32, rate: f32, t_star: f32) -> f32 {
    let d = mats[m].d;
    let sig = min(triaxiality, d[JCD_TRIAX_MAX]);
    let rs = max(rate / d[JCD_EPS_DOT0], 1.0);
    let ef = (d[JCD_D1] + d[JCD_D2] * exp(d[JCD_D3] * sig)) * (1.0 + d[JCD_D4] * log(rs)) * (1.0 + d[JCD_D5] * t_star);
    return max(ef, FAILURE_STRAIN_MIN);
}
