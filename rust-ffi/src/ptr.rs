//! Checks of what C passes in: the one set of pointer, slice and string macros and the length
//! helpers. Each macro returns `Err(Fail)` from the enclosing function on a bad argument,
//! before any reference or slice is formed from the pointer.

/// `Err` from the enclosing function: `$what is NULL`.
macro_rules! null_fail {
    ($what:literal) => {
        return Err($crate::Fail::msg($crate::rg_status::RG_ERR_NULL_POINTER, concat!($what, " is NULL")))
    };
}

/// Refuses a NULL pointer (for out-pointers written later).
macro_rules! check_null {
    ($ptr:expr, $what:literal) => {{
        if $ptr.is_null() {
            null_fail!($what);
        }
    }};
}

/// `&T` from a pointer, NULL refused.
macro_rules! ref_in {
    ($ptr:expr, $what:literal) => {{
        match unsafe { $ptr.as_ref() } {
            Some(r) => r,
            None => null_fail!($what),
        }
    }};
}

/// `&mut T` from a pointer, NULL refused.
macro_rules! ref_out {
    ($ptr:expr, $what:literal) => {{
        match unsafe { $ptr.as_mut() } {
            Some(r) => r,
            None => null_fail!($what),
        }
    }};
}

/// `&[T]` from `(ptr, len)`: NULL refused, and a length no buffer can have (more than
/// `isize::MAX` bytes: the size computation would overflow) is an error, not a slice.
macro_rules! slice_in {
    ($ptr:expr, $len:expr, $what:literal) => {{
        check_null!($ptr, $what);
        $crate::check_byte_size($ptr, $len, concat!($what, " length (its size in bytes exceeds the address space)"))?;
        unsafe { core::slice::from_raw_parts($ptr, $len) }
    }};
}

/// `&mut [T]` from `(ptr, len)`, checked as [`slice_in!`].
macro_rules! slice_out {
    ($ptr:expr, $len:expr, $what:literal) => {{
        check_null!($ptr, $what);
        $crate::check_byte_size($ptr, $len, concat!($what, " length (its size in bytes exceeds the address space)"))?;
        unsafe { core::slice::from_raw_parts_mut($ptr, $len) }
    }};
}

/// `Option<&[T]>`: `None` for NULL (an optional argument), else as [`slice_in!`].
macro_rules! opt_slice_in {
    ($ptr:expr, $len:expr, $what:literal) => {{ if $ptr.is_null() { None } else { Some(slice_in!($ptr, $len, $what)) } }};
}

/// `Option<&mut [T]>`: `None` for NULL (an optional output), else as [`slice_out!`].
macro_rules! opt_slice_out {
    ($ptr:expr, $len:expr, $what:literal) => {{ if $ptr.is_null() { None } else { Some(slice_out!($ptr, $len, $what)) } }};
}

/// A DoF-long array and an optional (NULL) one from C, `(&[f64], Option<&[f64]>)`: both lengths
/// checked against the DoF before any slice is formed (the optional one's only when non-NULL).
macro_rules! joints_in {
    ($dof:expr, ($a:expr, $na:expr, $wa:literal), optional ($b:expr, $nb:expr, $wb:literal)) => {{
        $crate::expect_len($na, $dof, $wa)?;
        if !$b.is_null() {
            $crate::expect_len($nb, $dof, $wb)?;
        }
        (slice_in!($a, $na, $wa), opt_slice_in!($b, $nb, $wb))
    }};
}

/// A fixed-size array `[f64; N]` read from a pointer, with NULL refused.
macro_rules! array_in {
    ($ptr:expr, $n:literal, $what:literal) => {{
        let mut a = [0.0f64; $n];
        a.copy_from_slice(slice_in!($ptr, $n, $what));
        a
    }};
}

/// A UTF-8 `&str` from a NUL-terminated C string, NULL refused.
macro_rules! str_in {
    ($ptr:expr, $what:literal) => {{
        check_null!($ptr, $what);
        match unsafe { std::ffi::CStr::from_ptr($ptr) }.to_str() {
            Ok(s) => s,
            Err(_) => {
                return Err($crate::Fail::msg(
                    $crate::rg_status::RG_ERR_INVALID_UTF8,
                    concat!($what, " is not valid UTF-8"),
                ));
            }
        }
    }};
}

use super::{Error, Fail};

/// `len` elements of `T` must fit in the address space (`isize::MAX` bytes), as
/// `slice::from_raw_parts` requires: a caller's length times the element size is checked, never
/// wrapped.
pub(super) fn check_byte_size<T>(_ptr: *const T, len: usize, what: &'static str) -> Result<(), Fail> {
    match len.checked_mul(core::mem::size_of::<T>()) {
        Some(bytes) if bytes <= isize::MAX as usize => Ok(()),
        _ => Err(Error::OutOfRange { what, value: len as f64 }.into()),
    }
}

/// Checks a caller's array length against the expected one before any slice is formed
/// from the pointer (a wrong length must be an error, not a slice over foreign memory).
pub(super) fn expect_len(n: usize, expected: usize, what: &'static str) -> Result<(), Fail> {
    if n == expected { Ok(()) } else { Err(Error::WrongLength { what, expected, got: n }.into()) }
}

/// `[f64; N]` from a slice of length N.
pub(super) fn fixed<const N: usize>(s: &[f64], what: &'static str) -> Result<[f64; N], Fail> {
    expect_len(s.len(), N, what)?;
    let mut a = [0.0; N];
    a.copy_from_slice(s);
    Ok(a)
}

/// `Option<[f64; N]>` from an optional slice of length N.
pub(super) fn fixed_opt<const N: usize>(s: Option<&[f64]>, what: &'static str) -> Result<Option<[f64; N]>, Fail> {
    s.map(|v| fixed(v, what)).transpose()
}

/// A C-safe boolean (`uint8_t`): 0 or 1, anything else refused naming the field (`what`). C may
/// write any byte there (memset, an uninitialised byte, another language's true), which a Rust
/// `bool` must never hold.
pub(crate) fn c_bool(v: u8, what: &'static str) -> Result<bool, crate::Fail> {
    match v {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(reactive_grasp::error::Error::OutOfRange { what, value: f64::from(v) }.into()),
    }
}
