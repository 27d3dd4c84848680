//! Plain structs declared once, for the layers above the core that must spell them in another
//! language: `declared_struct!` defines the struct exactly as written and an exported macro
//! `for_each_<struct>_field!` that hands its fields (documentation, name, type, in declaration
//! order) to a macro of the caller's. The ABI crate expands it into the C mirror of the struct
//! and its conversion, so that no field list is kept twice.

/// Defines the struct as written and the exported macro `$each!` over its fields:
///
/// ```ignore
/// declared_struct! {
///     $ for_each_gripper_state_field;
///     /// doc
///     #[derive(Debug, Clone, Copy, PartialEq)]
///     pub struct GripperState {
///         /// doc
///         pub stamp_s: f64,
///     }
/// }
/// ```
///
/// `$each!(callback { tokens })` expands to `callback! { tokens fields { ["doc", …] name: Type, … } }`.
/// Types are the declaration's tokens: they name the core's types unqualified, and `N` for the
/// DoF of a `<const N: usize>` struct, so the caller must have those names in scope. (`$d` is a
/// `$`, for the macro this one defines.)
macro_rules! declared_struct {
    (
        $d:tt $each:ident;
        $(#[doc = $sdoc:literal])*
        #[derive($($derive:ident),*)]
        pub struct $name:ident $(<const $n:ident: usize>)? {
            $( $(#[doc = $doc:literal])+ pub $field:ident: $ty:ty, )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive($($derive),*)]
        pub struct $name $(<const $n: usize>)? {
            $( $(#[doc = $doc])+ pub $field: $ty, )*
        }

        #[doc = concat!(
            "Calls `callback! { tokens fields { [\"doc\", …] name: Type, … } }` with the fields of `",
            module_path!(), "::", stringify!($name),
            "`, in declaration order (see the core's `declared_struct!`)."
        )]
        #[macro_export]
        macro_rules! $each {
            ($d callback:ident { $d($d tokens:tt)* }) => {
                $d callback! { $d($d tokens)* fields { $( [$($doc),+] $field: $ty, )* } }
            };
        }
    };
}
pub(crate) use declared_struct;
