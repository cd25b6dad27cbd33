//! Structs the host and the GPU share, defined once: `wgsl_struct!` declares the Rust struct
//! (`repr(C)`, Pod) and, from the same member list, its WGSL declaration, which the
//! generated header (`layout::wgsl_header`) carries into every pass. `tests/wgsl_layout.rs`
//! parses the generated WGSL with naga and checks every member's offset and the struct's
//! size against the Rust layout, and validates the uniform block's address-space rules.

/// One member of a shared struct: its name, WGSL type and byte offset in the Rust struct.
#[derive(Clone, Debug, PartialEq)]
pub struct WgslMember {
    pub name: &'static str,
    pub ty: &'static str,
    pub offset: usize,
}

/// A struct whose WGSL declaration is generated from its Rust definition.
pub trait WgslStruct: Sized {
    const NAME: &'static str;
    fn members() -> Vec<WgslMember>;
    /// `struct NAME { member: type, … };`
    fn wgsl() -> String {
        let mut s = format!("struct {} {{\n", Self::NAME);
        for m in Self::members() {
            s += &format!("    {}: {},\n", m.name, m.ty);
        }
        s + "};\n"
    }
    /// The declaration with one more member after the fixed ones (a runtime-sized array
    /// that follows the Rust struct's bytes in the same buffer).
    fn wgsl_with_tail(tail: &str) -> String {
        let s = Self::wgsl();
        let body = s.strip_suffix("};\n").expect("a struct declaration");
        format!("{body}    {tail},\n}};\n")
    }
}

/// `wgsl_struct! { /// doc
///     pub struct Name { /// doc
///         pub field: rust_type = "wgsl_type", … } }`
#[macro_export]
macro_rules! wgsl_struct {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$fmeta:meta])* pub $field:ident : $ty:ty = $wgsl:literal ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }
        impl $crate::wgsl::WgslStruct for $name {
            const NAME: &'static str = stringify!($name);
            fn members() -> Vec<$crate::wgsl::WgslMember> {
                vec![$($crate::wgsl::WgslMember {
                    name: stringify!($field),
                    ty: $wgsl,
                    offset: core::mem::offset_of!($name, $field),
                }),*]
            }
        }
    };
}
