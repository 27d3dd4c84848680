//! The boundary's guard and error reporting (as rustls-ffi's panic.rs): every export runs in
//! [`with_handle`] (calls on a handle) or [`guarded`] (calls without one), which catch panics,
//! poison the handle, and keep the last error message in a fixed buffer (never allocating).

use core::ffi::c_char;
use core::fmt::{self, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::{RG_ERROR_CAPACITY, rg_model, rg_status};
use reactive_grasp::error::Error;

pub(super) struct Fail {
    status: rg_status,
    error: Option<Error>,
    text: &'static str,
    /// For an enum value C wrote that its enum does not list: the enum's C name.
    not_enum: Option<&'static str>,
}

impl Fail {
    pub(super) fn msg(status: rg_status, text: &'static str) -> Self {
        Fail { status, error: None, text, not_enum: None }
    }

    /// `RG_ERR_INVALID_ENUM`: "`field` is not an `enum_c_name`".
    pub(super) fn not_enum(field: &'static str, enum_c_name: &'static str) -> Self {
        Fail { not_enum: Some(enum_c_name), ..Self::msg(rg_status::RG_ERR_INVALID_ENUM, field) }
    }

    #[cfg(test)]
    pub(super) fn status(&self) -> rg_status {
        self.status
    }
}

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        let status = match e {
            Error::NonFinite { .. } => rg_status::RG_ERR_NON_FINITE,
            Error::WrongLength { .. } => rg_status::RG_ERR_WRONG_LENGTH,
            Error::NonUnitQuaternion { .. } => rg_status::RG_ERR_NON_UNIT_QUATERNION,
            Error::UnknownFrame { .. } => rg_status::RG_ERR_UNKNOWN_FRAME,
            Error::InvalidConfig { .. } => rg_status::RG_ERR_INVALID_CONFIG,
            // A NaN or infinite field is reported as such (the range would reject it too).
            Error::InvalidParameter { value, .. } if !value.is_finite() => rg_status::RG_ERR_NON_FINITE,
            Error::InvalidParameter { .. } => rg_status::RG_ERR_INVALID_CONFIG,
            Error::UnknownParameter { .. } => rg_status::RG_ERR_UNKNOWN_PARAMETER,
            Error::InvalidModel { .. } => rg_status::RG_ERR_INVALID_MODEL,
            Error::OutOfRange { .. } | Error::OutsideRange { .. } => rg_status::RG_ERR_OUT_OF_RANGE,
        };
        Fail { status, error: Some(e), text: "", not_enum: None }
    }
}

impl fmt::Display for Fail {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.error, self.not_enum) {
            (Some(e), _) => write!(f, "{e}"),
            (None, Some(enum_c_name)) => write!(f, "{} is not an {enum_c_name}", self.text),
            (None, None) => f.write_str(self.text),
        }
    }
}

/// A NUL-terminated message in a fixed buffer (truncated to fit).
pub(super) struct LastError {
    pub(super) buf: [u8; RG_ERROR_CAPACITY],
    len: usize,
}

impl LastError {
    pub(super) fn new() -> Self {
        LastError { buf: [0; RG_ERROR_CAPACITY], len: 0 }
    }

    fn set(&mut self, what: &dyn fmt::Display) {
        self.len = 0;
        let _ = write!(self, "{what}");
        self.buf[self.len] = 0;
    }

    fn clear(&mut self) {
        self.len = 0;
        self.buf[0] = 0;
    }
}

impl Write for LastError {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &b in s.as_bytes() {
            if self.len + 1 >= RG_ERROR_CAPACITY {
                break;
            }
            // Keep the buffer a valid C string even if the message held a NUL.
            self.buf[self.len] = if b == 0 { b'?' } else { b };
            self.len += 1;
        }
        Ok(())
    }
}

/// A boxed handle with a last-error buffer and a poison flag (see [`impl_handle!`]).
pub(super) trait Handle {
    fn last_error(&mut self) -> &mut LastError;
    fn poisoned(&mut self) -> &mut bool;
    fn message(&self) -> *const c_char;
}

/// Implements [`Handle`] for a struct with the fields `error: LastError` and `poisoned: bool`.
macro_rules! impl_handle {
    ($t:ty) => {
        impl $crate::Handle for $t {
            fn last_error(&mut self) -> &mut $crate::LastError {
                &mut self.error
            }
            fn poisoned(&mut self) -> &mut bool {
                &mut self.poisoned
            }
            fn message(&self) -> *const core::ffi::c_char {
                self.error.buf.as_ptr().cast()
            }
        }
    };
}
pub(super) use impl_handle;

/// Frees a handle made by `Box::into_raw` (NULL: nothing); a panic in a destructor stays here.
pub(super) fn free_handle<H>(h: *mut H) {
    if !h.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(h) })));
    }
}

/// A handle's core object for the model's DoF (6 or 7 joints): the controller's and the
/// interpolator's `inner`, dispatched with [`by_dof!`].
pub(super) enum ByDof<A, B> {
    D6(A),
    D7(B),
}

impl<A, B> ByDof<A, B> {
    pub(super) fn dof(&self) -> usize {
        match self {
            ByDof::D6(_) => 6,
            ByDof::D7(_) => 7,
        }
    }
}

/// `$body` with `$x` bound to the object of a [`ByDof`] (`&mut`), whatever its DoF.
macro_rules! by_dof {
    ($inner:expr, $x:ident => $body:expr) => {
        match &mut $inner {
            $crate::ByDof::D6($x) => $body,
            $crate::ByDof::D7($x) => $body,
        }
    };
}
pub(super) use by_dof;

/// An export that runs `$body` on the handle's object (`$x`), after reading its arguments
/// (`pattern = expression,`: after the handle's NULL and poison checks, before its object is
/// used): the panic guard and the last error as [`with_handle`]; both may use `?`.
macro_rules! on_handle {
    ($h:expr, $x:ident => $body:expr) => {
        $crate::with_handle($h, |handle| {
            $crate::by_dof!(handle.inner, $x => $body);
            Ok(())
        })
    };
    ($h:expr, $v:pat = $e:expr, $x:ident => $body:expr) => {
        $crate::with_handle($h, |handle| {
            let $v = $e;
            $crate::by_dof!(handle.inner, $x => $body);
            Ok(())
        })
    };
}
pub(super) use on_handle;

/// A `_new` export's preamble: the model it is made from (NULL or poisoned refused) and the
/// out-pointer (NULL refused), in that order.
pub(super) fn model_for_new<'a, H>(model: *const rg_model, out: *mut *mut H) -> Result<&'a rg_model, Fail> {
    let m = ref_in!(model, "model");
    if m.poisoned {
        return Err(Fail::msg(rg_status::RG_ERR_POISONED, "model is poisoned"));
    }
    check_null!(out, "out");
    Ok(m)
}

/// Hands a new handle to C through `*out` (checked non-NULL by the caller, e.g. [`model_for_new`]).
pub(super) fn put_handle<H>(handle: H, out: *mut *mut H) {
    unsafe { *out = Box::into_raw(Box::new(handle)) };
}

/// A `_dof` export: the handle's number of joints into `*dof`.
pub(super) fn dof_out<H: Handle>(h: *mut H, dof: *mut usize, of: fn(&H) -> usize) -> rg_status {
    with_handle(h, |handle| {
        *ref_out!(dof, "dof") = of(handle);
        Ok(())
    })
}

/// The handle's last-error message, or `null_message` for a NULL handle (never NULL).
pub(super) fn last_error_of<H: Handle>(h: *const H, null_message: &'static core::ffi::CStr) -> *const c_char {
    match unsafe { h.as_ref() } {
        Some(h) => h.message(),
        None => null_message.as_ptr(),
    }
}

/// Runs `f` on the handle behind `h` inside a panic guard.
pub(super) fn with_handle<H: Handle>(h: *mut H, f: impl FnOnce(&mut H) -> Result<(), Fail>) -> rg_status {
    let Some(handle) = (unsafe { h.as_mut() }) else {
        return rg_status::RG_ERR_NULL_POINTER;
    };
    if *handle.poisoned() {
        return rg_status::RG_ERR_POISONED;
    }
    let result = catch_unwind(AssertUnwindSafe(|| f(handle)));
    // SAFETY: the closure's borrow has ended; `h` is the same valid pointer.
    let handle = unsafe { &mut *h };
    match result {
        Ok(Ok(())) => {
            handle.last_error().clear();
            rg_status::RG_OK
        }
        Ok(Err(fail)) => {
            handle.last_error().set(&fail);
            fail.status
        }
        Err(_) => {
            *handle.poisoned() = true;
            handle.last_error().set(&"internal error (panic) caught at the C boundary; the handle is poisoned");
            rg_status::RG_ERR_PANIC
        }
    }
}

thread_local! {
    /// The message of the last failed handle-less call (constructors, free functions) on
    /// this thread: a fixed buffer, so reporting never allocates.
    static THREAD_ERROR: core::cell::RefCell<LastError> = core::cell::RefCell::new(LastError::new());
}

fn set_thread_error(what: &dyn fmt::Display) {
    let _ = THREAD_ERROR.try_with(|e| e.borrow_mut().set(what));
}

/// Runs a function that has no handle yet (constructors, free functions) in a panic guard;
/// its message goes to the calling thread's `rg_last_error()`.
pub(super) fn guarded(f: impl FnOnce() -> Result<(), Fail>) -> rg_status {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {
            let _ = THREAD_ERROR.try_with(|e| e.borrow_mut().clear());
            rg_status::RG_OK
        }
        Ok(Err(fail)) => {
            set_thread_error(&fail);
            fail.status
        }
        Err(_) => {
            set_thread_error(&"internal error (panic) caught at the C boundary");
            rg_status::RG_ERR_PANIC
        }
    }
}

/// The message of the last failed call without a handle (`*_new`, `rg_config_init`,
/// `rg_rotation_to_quaternion`, `rg_interaction_cylinder_speed_scale`) on the calling
/// thread; "" after a success. Valid until the next such call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn rg_last_error() -> *const c_char {
    THREAD_ERROR.try_with(|e| e.borrow().buf.as_ptr().cast::<c_char>()).unwrap_or(c"".as_ptr())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{rg_model_dof, rg_model_free, rg_model_last_error, rg_model_new_panda};
    use std::ffi::CStr;

    /// A panic inside a call is caught, reported as RG_ERR_PANIC, and poisons the handle.
    #[test]
    fn panics_are_caught_and_poison_the_handle() {
        let mut m = core::ptr::null_mut();
        assert_eq!(unsafe { rg_model_new_panda(&mut m) }, rg_status::RG_OK);
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let s = with_handle(m, |_| -> Result<(), Fail> { panic!("boom") });
        std::panic::set_hook(hook);
        assert_eq!(s, rg_status::RG_ERR_PANIC);
        let mut dof = 0;
        assert_eq!(unsafe { rg_model_dof(m, &mut dof) }, rg_status::RG_ERR_POISONED);
        let msg = unsafe { CStr::from_ptr(rg_model_last_error(m)) }.to_str().unwrap();
        assert!(msg.contains("poisoned"));
        unsafe { rg_model_free(m) };
    }

    #[test]
    fn error_buffer_truncates_and_stays_a_c_string() {
        let mut e = LastError::new();
        let long = "x".repeat(1000);
        e.set(&long.as_str());
        assert_eq!(e.len, RG_ERROR_CAPACITY - 1);
        assert_eq!(e.buf[RG_ERROR_CAPACITY - 1], 0);
        e.set(&"a\0b");
        assert_eq!(&e.buf[..4], b"a?b\0");
    }
}
