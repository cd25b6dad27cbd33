// The viscosity part of the eos_q_dt pass (shaders/dt.wgsl): twin of src/cpu/viscosity.rs
// (seed eqs 4.12–4.13). A ghost cell takes the value of its mirror/copy source
// (compute_cell); its own sound speed cs_own is the source's, bit for bit (the halo copied
// the source's state, and the EOS is pointwise).
#ifdef EOS_Q_DT
fn q_cell(i0: u32, j0: u32, cs_own: f32) -> f32 {
    let src = compute_cell(i0, j0);
    let i = src.x;
    let c = idx(src.x, src.y);
    let div = divergence(i, vec2<f32>(ux[c], uy[c]), vec2<f32>(ux[c + 1u], uy[c + 1u]),
                         vec2<f32>(ux[c + W], uy[c + W]), vec2<f32>(ux[c + W + 1u], uy[c + W + 1u]));
    var rho_c = 0.0;
    for (var m = 0u; m < NMAT; m++) { rho_c += vf_at(m * N + c) * rho[m * N + c]; }
    var qc = 0.0;
    if (div < 0.0 && !open_ghost(i0, j0)) {
        let ld = QLEN * div;
        qc = rho_c * (params.q_quad * params.q_quad * ld * ld + params.q_lin * cs_own * QLEN * abs(div));
    }
    return qc;
}
#endif
