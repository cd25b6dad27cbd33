// Node mass after a sweep, ¼ Σ of its 4 cells' post-sweep masses: twin of
// src/model/node_mass.rs::node_mass_post, shared by advect_mom and ke_fix (included in
// those two only: it reads the mpost binding).
fn node_mass_post(n: u32) -> f32 {
    return 0.25 * (mpost[n - W - 1u] + mpost[n - W] + mpost[n - 1u] + mpost[n]);
}
