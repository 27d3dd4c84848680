//! Errors of the core. Every variant carries only `'static` data so that building
//! one on the real-time path never allocates.

use core::fmt;

use crate::param::{MAX_PARAM_MAGNITUDE, ParamInfo, ParamKind, ParamName, write_number};

/// What went wrong, with enough context to tell the caller which input to fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Error {
    /// A number that must be finite was NaN or infinite.
    NonFinite {
        /// The input.
        what: &'static str,
        /// The element.
        index: usize,
    },
    /// A slice had the wrong length.
    WrongLength {
        /// The input.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it had.
        got: usize,
    },
    /// A quaternion whose norm is not 1 (tolerance 1e-3).
    NonUnitQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// A frame id that was never registered with the controller.
    UnknownFrame {
        /// The id.
        id: usize,
    },
    /// A configuration value outside its documented range.
    InvalidConfig {
        /// What is wrong, naming the parameters.
        what: &'static str,
    },
    /// A robot description that cannot be turned into a serial chain.
    InvalidModel {
        /// What is wrong.
        what: &'static str,
        /// The joint (index in the description).
        joint: usize,
    },
    /// A value outside its documented range (e.g. a speed scale outside [0, 1]).
    OutOfRange {
        /// The input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// An element outside a range that depends on the input's model (a joint's position or
    /// velocity limits), or a norm beyond its bound: the message gives the range.
    OutsideRange {
        /// The input.
        what: &'static str,
        /// The element (a joint's index); `None` for the norm of the whole input.
        index: Option<usize>,
        /// The element's value, or the norm.
        value: f64,
        /// The range's lower end.
        min: f64,
        /// The range's upper end.
        max: f64,
        /// Printed after the range: its unit and what it is.
        note: &'static str,
    },
    /// A configuration parameter of the wrong kind or outside its range (see
    /// [`crate::config::PARAMS`]).
    InvalidParameter {
        /// The parameter's row of the table.
        param: &'static ParamInfo,
        /// The refused value.
        value: f64,
    },
    /// A parameter name that is not in the configuration table.
    UnknownParameter {
        /// The name given.
        name: ParamName,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { what, index } => write!(f, "{what}[{index}] is NaN or infinite"),
            Error::WrongLength { what, expected, got } => {
                write!(f, "{what} has length {got}, expected {expected}")
            }
            Error::NonUnitQuaternion { norm } => {
                write!(f, "quaternion norm is {norm}, expected 1 (tolerance 1e-3)")
            }
            Error::UnknownFrame { id } => write!(f, "frame id {id} is not registered"),
            Error::InvalidConfig { what } => write!(f, "invalid configuration: {what}"),
            Error::InvalidModel { what, joint } => {
                write!(f, "invalid robot model at joint {joint}: {what}")
            }
            Error::OutOfRange { what, value } => write!(f, "{what} = {value} is out of range"),
            Error::OutsideRange { what, index, value, min, max, note } => {
                match index {
                    Some(i) => write!(f, "{what}[{i}] = ")?,
                    None => write!(f, "{what} has norm ")?,
                }
                write_number(f, value)?;
                f.write_str(if index.is_some() { " is out of range [" } else { ", out of range [" })?;
                write_number(f, min)?;
                f.write_str(", ")?;
                write_number(f, max)?;
                write!(f, "] {note}")
            }
            Error::InvalidParameter { param, value } => {
                write!(f, "{} = ", param.name())?;
                write_number(f, value)?;
                match param.kind {
                    ParamKind::Bool if value != 0.0 && value != 1.0 => f.write_str(" is not a bool (0 or 1)"),
                    ParamKind::Integer | ParamKind::Enum if value.is_finite() && value.fract() != 0.0 => {
                        f.write_str(" is not an integer in ")?;
                        param.write_range(f)
                    }
                    _ if value.is_finite() && value.abs() > MAX_PARAM_MAGNITUDE => {
                        f.write_str(" is beyond 1e9, the largest magnitude of any parameter")
                    }
                    _ => {
                        f.write_str(" is out of range ")?;
                        param.write_range(f)?;
                        match param.unit() {
                            "" => Ok(()),
                            unit => write!(f, " {unit}"),
                        }
                    }
                }
            }
            Error::UnknownParameter { name } => write!(f, "unknown configuration parameter \"{name}\""),
        }
    }
}

impl std::error::Error for Error {}

/// Largest magnitude of a controller time (`t_s` of a cycle, a target's `stamp_s`): about 317
/// years, so Unix-epoch seconds fit, while the clock's resolution stays below 2 µs (a double's
/// spacing at 1e10) and every difference of two times is finite. A time beyond it is a unit or
/// clock error (a stamp of 1e300 s was accepted before and left the next cycles "going back").
pub const MAX_TIME_S: f64 = 1e10;

/// Checks that the time `t_s` is finite (else `NonFinite { what }`) and within ±[`MAX_TIME_S`]
/// (else `OutOfRange { what: beyond }`).
pub fn check_time(what: &'static str, beyond: &'static str, t_s: f64) -> Result<(), Error> {
    if !t_s.is_finite() {
        return Err(Error::NonFinite { what, index: 0 });
    }
    if t_s.abs() > MAX_TIME_S {
        return Err(Error::OutOfRange { what: beyond, value: t_s });
    }
    Ok(())
}

/// Checks that every element of `values` is finite.
pub fn check_finite(what: &'static str, values: &[f64]) -> Result<(), Error> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite { what, index }),
        None => Ok(()),
    }
}
