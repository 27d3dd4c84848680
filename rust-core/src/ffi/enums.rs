//! The ABI's enums: one definition each, the Rust enum that the core uses and C sees.
//!
//! cbindgen does not expand macros, so [`abi_enum!`] also records each enum's C spelling
//! ([`AbiEnumInfo`]) and `tools/rg-header` writes the C declaration from it.

/// One value of an ABI enum as C spells it.
#[derive(Debug)]
pub struct AbiVariant {
    /// The C name, e.g. `RG_PHASE_IDLE`.
    pub c_name: &'static str,
    /// The value (never renumbered).
    pub value: i32,
    /// The documentation lines.
    pub doc: &'static [&'static str],
}

/// An ABI enum as C spells it.
#[derive(Debug)]
pub struct AbiEnumInfo {
    /// The C type name, e.g. `rg_phase`.
    pub c_name: &'static str,
    /// The documentation lines.
    pub doc: &'static [&'static str],
    /// The values in declaration order.
    pub variants: &'static [AbiVariant],
}

/// Defines a `#[repr(i32)]` enum with explicit values, its `TryFrom<i32>` (an unknown value
/// is returned as the error) and `From<Enum> for i32`, and its C spelling as `Enum::ABI`:
///
/// ```ignore
/// abi_enum! {
///     /// doc
///     pub enum Phase as rg_phase {
///         /// doc
///         Idle = 0 as RG_PHASE_IDLE,
///     }
/// }
/// ```
macro_rules! abi_enum {
    (
        $(#[doc = $doc:literal])*
        pub enum $name:ident as $cname:ident {
            $( $(#[doc = $vdoc:literal])* $var:ident = $val:literal as $cvar:ident, )*
        }
    ) => {
        $(#[doc = $doc])*
        #[doc = concat!("\n\nC: `", stringify!($cname), "`.")]
        #[repr(i32)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name {
            $( $(#[doc = $vdoc])* #[doc = concat!("\n\nC: `", stringify!($cvar), "`.")] $var = $val, )*
        }

        impl TryFrom<i32> for $name {
            type Error = i32;
            fn try_from(v: i32) -> Result<Self, i32> {
                match v {
                    $( $val => Ok(Self::$var), )*
                    _ => Err(v),
                }
            }
        }

        impl From<$name> for i32 {
            fn from(v: $name) -> i32 {
                v as i32
            }
        }

        impl $name {
            /// This enum as the C header spells it.
            pub const ABI: $crate::ffi::AbiEnumInfo = $crate::ffi::AbiEnumInfo {
                c_name: stringify!($cname),
                doc: &[$($doc),*],
                variants: &[ $( $crate::ffi::AbiVariant {
                    c_name: stringify!($cvar),
                    value: $val,
                    doc: &[$($vdoc),*],
                }, )* ],
            };
        }
    };
}
pub(crate) use abi_enum;
