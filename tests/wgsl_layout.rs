//! The structs shared with the GPU (src/wgsl.rs): the WGSL generated from each Rust
//! definition, laid out by naga's WGSL frontend (the one wgpu compiles the passes with),
//! must put every member at the offset the Rust `repr(C)` struct has, and span the same size;
//! the uniform block must also pass the uniform address space's layout rules.

use ballista::layout::{Control, Params};
use ballista::materials::MaterialParams;
use ballista::wgsl::WgslStruct;

/// naga's layout of `S` as its generated WGSL declares it, as (name, offset) and size;
/// `usage` declares a variable of it, so that the validator checks that address space.
fn naga_layout<S: WgslStruct>(usage: &str) -> (Vec<(String, u32)>, u32) {
    naga_layout_of::<S>(&S::wgsl(), usage)
}

fn naga_layout_of<S: WgslStruct>(decl: &str, usage: &str) -> (Vec<(String, u32)>, u32) {
    let src = format!("{decl}\n{usage}\n");
    let module = naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{}: {}\n{src}", S::NAME, e.emit_to_string(&src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}: {e:?}\n{src}", S::NAME));
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(S::NAME) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                let m = members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect();
                return (m, *span);
            }
        }
    }
    panic!("{} not found in\n{src}", S::NAME);
}

fn check<S: WgslStruct>(usage: &str) {
    let (members, span) = naga_layout::<S>(usage);
    let rust: Vec<(String, u32)> = S::members()
        .iter()
        .map(|m| (m.name.to_string(), m.offset as u32))
        .collect();
    assert_eq!(members, rust, "{}: member offsets, WGSL vs Rust", S::NAME);
    assert_eq!(
        span as usize,
        std::mem::size_of::<S>(),
        "{}: size, WGSL vs Rust",
        S::NAME
    );
}

#[test]
fn params_is_laid_out_alike_and_is_a_valid_uniform_block() {
    check::<Params>("@group(0) @binding(0) var<uniform> prm: Params;");
}

#[test]
fn control_is_laid_out_alike() {
    check::<Control>("@group(0) @binding(0) var<storage, read_write> ctrl: Control;");
}

#[test]
fn the_control_blocks_tile_words_follow_its_fixed_members() {
    // The GPU declares the block with the quiet-tile words after the fixed members
    // (layout::CONTROL_TAIL); the host writes them at the Rust struct's size.
    let decl = Control::wgsl_with_tail(ballista::layout::CONTROL_TAIL);
    let usage = "@group(0) @binding(0) var<storage, read_write> ctrl: Control;";
    let (members, _) = naga_layout_of::<Control>(&decl, usage);
    let (fixed, tail) = members.split_at(members.len() - 1);
    let rust: Vec<(String, u32)> = Control::members()
        .iter()
        .map(|m| (m.name.to_string(), m.offset as u32))
        .collect();
    assert_eq!(fixed, &rust[..]);
    assert_eq!(
        tail[0],
        ("tiles".to_string(), std::mem::size_of::<Control>() as u32)
    );
}

#[test]
fn material_params_are_laid_out_alike() {
    check::<MaterialParams>(
        "@group(0) @binding(0) var<storage, read> mats: array<MaterialParams>;",
    );
}

#[test]
fn a_member_out_of_place_is_caught() {
    // The check itself: a WGSL vec4 after three scalars sits at 16, not 12.
    struct Skewed;
    impl WgslStruct for Skewed {
        const NAME: &'static str = "Skewed";
        fn members() -> Vec<ballista::wgsl::WgslMember> {
            let m = |name, ty, offset| ballista::wgsl::WgslMember { name, ty, offset };
            vec![
                m("a", "f32", 0),
                m("b", "f32", 4),
                m("c", "f32", 8),
                m("v", "vec4<f32>", 12),
            ]
        }
    }
    let (members, _) = naga_layout::<Skewed>("");
    assert_eq!(members[3], ("v".to_string(), 16));
}
