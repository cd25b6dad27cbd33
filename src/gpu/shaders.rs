//! The WGSL sources (compiled into the binary) and the one preprocessing step they use:
//! `#ifdef NAME` / `#else` / `#endif` lines select the entry point of a shared file, so a
//! pipeline declares only the bindings its own entry point needs.

/// What every pass shares, prepended after the generated layout header: the layout helpers,
/// the material laws (twins of `src/materials/`) and the shared model (twins of
/// `src/model/`), one WGSL file per Rust file.
pub const COMMON: &str = concat!(
    include_str!("../../shaders/common.wgsl"),
    include_str!("../../shaders/materials/eos.wgsl"),
    include_str!("../../shaders/materials/strength.wgsl"),
    include_str!("../../shaders/model/advection.wgsl"),
    include_str!("../../shaders/model/boundary.wgsl"),
    include_str!("../../shaders/model/closure.wgsl"),
    include_str!("../../shaders/model/kinematics.wgsl"),
);

pub fn source(file: &str) -> Option<&'static str> {
    Some(match file {
        "tiles" => include_str!("../../shaders/tiles.wgsl"),
        // eos_q_dt's EOS and viscosity parts, then the dt passes.
        "dt" => concat!(
            include_str!("../../shaders/eos.wgsl"),
            include_str!("../../shaders/viscosity.wgsl"),
            include_str!("../../shaders/dt.wgsl")
        ),
        "pdv" => include_str!("../../shaders/pdv.wgsl"),
        "accelerate" => include_str!("../../shaders/accelerate.wgsl"),
        "halo" => include_str!("../../shaders/halo.wgsl"),
        "flux_calc" => include_str!("../../shaders/flux_calc.wgsl"),
        "advect_cell" => concat!(
            include_str!("../../shaders/model/interface.wgsl"),
            include_str!("../../shaders/advect_cell.wgsl")
        ),
        "advect_mom" => concat!(
            include_str!("../../shaders/model/node_mass.wgsl"),
            include_str!("../../shaders/advect_mom.wgsl")
        ),
        "copy_state" => include_str!("../../shaders/copy_state.wgsl"),
        "ke_fix" => concat!(
            include_str!("../../shaders/model/node_mass.wgsl"),
            include_str!("../../shaders/ke_fix.wgsl")
        ),
        "sliver" => include_str!("../../shaders/sliver.wgsl"),
        "reduce" => include_str!("../../shaders/reduce.wgsl"),
        "plasticity" => include_str!("../../shaders/plasticity.wgsl"),
        "damage" => include_str!("../../shaders/damage.wgsl"),
        _ => return None,
    })
}

/// Keep the lines whose `#ifdef` conditions hold for `defines` (no nesting).
pub fn preprocess(src: &str, defines: &[&str]) -> String {
    let mut out = String::with_capacity(src.len());
    let mut keep = true;
    for line in src.lines() {
        let t = line.trim();
        if let Some(name) = t.strip_prefix("#ifdef ") {
            keep = defines.contains(&name.trim());
        } else if t == "#else" {
            keep = !keep;
        } else if t == "#endif" {
            keep = true;
        } else if keep {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}
