//! The C spelling of the core's value enums: each enum is declared once, in the core
//! (`value_enum!`: Rust names, values, docs); here it gets its C type name and the prefix of its
//! values (`Phase::GraspReady` → `RG_PHASE_GRASP_READY`), which `tools/rg-header` writes into
//! the header. In C structs an enum is an `int32_t` (its `rg_*` typedef before C23), converted
//! with the enum's `TryFrom<i32>`, which refuses any value the enum does not list.

use reactive_grasp::value_enum::{ValueEnumInfo, ValueVariant};

/// A value enum of the core as C spells it.
#[derive(Debug)]
pub struct AbiEnumInfo {
    /// The C type name, e.g. `rg_phase`.
    pub c_name: &'static str,
    /// The prefix of the values' C names, e.g. `RG_PHASE_`.
    pub prefix: &'static str,
    /// Values whose C name is not prefix + the variant's name in upper snake case
    /// (Rust variant name, C name).
    pub renamed: &'static [(&'static str, &'static str)],
    /// The enum's names, values and documentation (the core's).
    pub info: &'static ValueEnumInfo,
}

impl AbiEnumInfo {
    /// The C name of `v`, e.g. `RG_PHASE_GRASP_READY` for `GraspReady`.
    pub fn variant_c_name(&self, v: &ValueVariant) -> String {
        if let Some((_, c)) = self.renamed.iter().find(|(r, _)| *r == v.name) {
            return (*c).to_string();
        }
        let mut s = String::from(self.prefix);
        for (k, ch) in v.name.chars().enumerate() {
            if ch.is_ascii_uppercase() && k > 0 {
                s.push('_');
            }
            s.push(ch.to_ascii_uppercase());
        }
        s
    }
}

/// A core enum that C sees: its C spelling.
pub trait CEnum: Copy + TryFrom<i32, Error = i32> + Into<i32> {
    /// How C spells this enum.
    const ABI: AbiEnumInfo;
}

/// Implements [`CEnum`] for each `Enum as c_type_name, "PREFIX_" [rename { Variant: "C_NAME" }]`,
/// defines a `pub type c_type_name = i32;` (how a C struct holds it) and lists them all in
/// `ABI_ENUMS` (header order).
macro_rules! c_enums {
    ($( $t:ty as $cname:ident, $prefix:literal $(, rename { $($from:ident: $to:literal),* })?; )*) => {
        $(
            impl $crate::enums::CEnum for $t {
                const ABI: $crate::enums::AbiEnumInfo = $crate::enums::AbiEnumInfo {
                    c_name: stringify!($cname),
                    prefix: $prefix,
                    renamed: &[$($( (stringify!($from), $to), )*)?],
                    info: &<$t>::INFO,
                };
            }
            #[doc = concat!("An `", stringify!($t), "` value as C holds it (`", stringify!($cname), "`).")]
            pub type $cname = i32;
        )*

        /// The enums of the ABI, in header order (for `tools/rg-header`).
        pub const ABI_ENUMS: &[&$crate::enums::AbiEnumInfo] = &[ $( &<$t as $crate::enums::CEnum>::ABI, )* ];
    };
}
pub(crate) use c_enums;
