//! Enums with explicit, stable integer values (the values other programs store and send:
//! never renumbered, only appended), declared once with `value_enum!`, which also records
//! each enum's names, values and documentation ([`ValueEnumInfo`]) for the tools and bindings
//! that spell it in another language.

/// One value of a `value_enum!` enum.
#[derive(Debug)]
pub struct ValueVariant {
    /// The Rust variant name, e.g. `GraspReady`.
    pub name: &'static str,
    /// The value (never renumbered).
    pub value: i32,
    /// The documentation lines.
    pub doc: &'static [&'static str],
}

/// A `value_enum!` enum: its name, documentation and values.
#[derive(Debug)]
pub struct ValueEnumInfo {
    /// The Rust type name, e.g. `Phase`.
    pub name: &'static str,
    /// The documentation lines.
    pub doc: &'static [&'static str],
    /// The values in declaration order.
    pub variants: &'static [ValueVariant],
}

/// Defines an enum with explicit values, its `TryFrom<i32>` (an unknown value is returned as
/// the error) and `From<Enum> for i32`, and its description as `Enum::INFO`:
///
/// ```ignore
/// value_enum! {
///     /// doc
///     pub enum Phase {
///         /// doc
///         Idle = 0,
///     }
/// }
/// ```
macro_rules! value_enum {
    (
        $(#[doc = $doc:literal])*
        pub enum $name:ident {
            $( $(#[doc = $vdoc:literal])* $var:ident = $val:literal, )*
        }
    ) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name {
            $( $(#[doc = $vdoc])* $var = $val, )*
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
            /// This enum's names, values and documentation.
            pub const INFO: $crate::value_enum::ValueEnumInfo = $crate::value_enum::ValueEnumInfo {
                name: stringify!($name),
                doc: &[$($doc),*],
                variants: &[ $( $crate::value_enum::ValueVariant {
                    name: stringify!($var),
                    value: $val,
                    doc: &[$($vdoc),*],
                }, )* ],
            };
        }
    };
}
pub(crate) use value_enum;
