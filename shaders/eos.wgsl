// The EOS part of the eos_q_dt pass (shaders/dt.wgsl): twin of src/cpu/eos.rs. Material
// pressures into pm, and the cell sound speed c = max c_m returned.
#ifdef EOS_Q_DT
fn eos_cell(c: u32) -> f32 {
    var c2_max = 0.0;
    for (var m = 0u; m < NMAT; m++) {
        let k = m * N + c;
        var pk = 0.0;
        if (vf_at(k) > params.vf_min) {
            pk = eos_pressure(m, rho[k], e[k]);
            var c2 = eos_sound_speed2(m, rho[k], e[k], pk);
            if (HAS_STRENGTH && mats[m].strength_kind != STRENGTH_NONE) {
                if (sv[sidx(S_DMG, m, c)] >= 1.0) {
                    pk = max(pk, 0.0);
                } else {
                    let g = shear_modulus(m, rho[k], pk, temperature(m, e[k]));
                    c2 += 4.0 / 3.0 * g / rho[k];
                }
            }
            c2_max = max(c2_max, c2);
        }
        pm[k] = pk;
    }
    return sqrt(c2_max);
}
#endif
