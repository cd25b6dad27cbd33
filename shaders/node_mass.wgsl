// Node mass after a sweep, ¼ Σ of its 4 cells' post-sweep masses: twin of
// src/cpu/advect_mom.rs::node_mass_post, shared by advect_mom and ke_fix (which binds
// mpost but not the mass fluxes).
fn node_mass_post(n: u32) -> f32 {
    return 0.25 * (mpost[n - W - 1u] + mpost[n - W] + mpost[n - 1u] + mpost[n]);
}
