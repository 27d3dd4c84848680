//! What the configuration table knows about a parameter ([`ParamInfo`]: name, unit, doc,
//! kind, range) and how its values and names are written, below both the table
//! (`crate::config`) and the errors that name a parameter (`crate::error`).

use core::ffi::CStr;
use core::fmt;

/// Largest magnitude of any parameter, whatever its range says ("inf" included): a gain, period
/// or distance of 1e9 in its unit is a unit error, and the bound keeps every product of the
/// planner finite (a gain of 1e308 was accepted and made every cycle's output NaN; found by
/// tests/fuzz_abi.cpp).
pub const MAX_PARAM_MAGNITUDE: f64 = 1e9;

crate::value_enum::value_enum! {
    /// Kind of a parameter's value (explicit values, never renumbered).
    pub enum ParamKind {
        /// A real number (`f64`).
        Real = 0,
        /// An unsigned integer (`usize`); passed as a double holding an integer.
        Integer = 1,
        /// A boolean; passed as 0.0 / 1.0.
        Bool = 2,
        /// A value enum; passed as a double holding one of the enum's values, which are the
        /// integers of the parameter's range.
        Enum = 3,
    }
}

/// What the table knows about one parameter (everything but how to reach its field).
#[derive(Debug, PartialEq)]
pub struct ParamInfo {
    pub(crate) name: &'static CStr,
    pub(crate) unit: &'static CStr,
    pub(crate) doc: &'static CStr,
    /// Kind of the value.
    pub kind: ParamKind,
    /// The name of the field's Rust type (`f64`, `usize`, `bool` or the enum's name).
    pub type_name: &'static str,
    /// Lower bound of the valid range.
    pub min_value: f64,
    /// Upper bound of the valid range (may be infinite).
    pub max_value: f64,
    /// The value must be `> min_value` (else `>=`).
    pub min_exclusive: bool,
    /// The value must be `< max_value` (else `<=`).
    pub max_exclusive: bool,
}

impl ParamInfo {
    /// The field name, e.g. `alpha_max_m_s`.
    pub fn name(&self) -> &'static str {
        self.name.to_str().unwrap_or("")
    }
    /// The unit ("m/s", "rad", "1/s", "s"; "" for none).
    pub fn unit(&self) -> &'static str {
        self.unit.to_str().unwrap_or("")
    }
    /// One line of documentation.
    pub fn doc(&self) -> &'static str {
        self.doc.to_str().unwrap_or("")
    }
    /// The name, unit and doc as NUL-terminated static strings (for a C caller).
    pub fn c_strings(&self) -> [&'static CStr; 3] {
        [self.name, self.unit, self.doc]
    }

    /// Whether `value` is of the right kind, inside the range and within ±[`MAX_PARAM_MAGNITUDE`].
    pub fn accepts(&self, value: f64) -> bool {
        let above = if self.min_exclusive { value > self.min_value } else { value >= self.min_value };
        let below = if self.max_exclusive { value < self.max_value } else { value <= self.max_value };
        let integral = self.kind == ParamKind::Real || value.fract() == 0.0;
        // An enum's range is its values (checked by the table test), so a value inside it is one.
        above && below && integral && value.abs() <= MAX_PARAM_MAGNITUDE
    }

    /// Writes the valid range as an interval, e.g. `(0, inf)` or `[1, 16]`.
    pub fn write_range(&self, f: &mut impl fmt::Write) -> fmt::Result {
        f.write_char(if self.min_exclusive { '(' } else { '[' })?;
        write_number(f, self.min_value)?;
        f.write_str(", ")?;
        write_number(f, self.max_value)?;
        f.write_char(if self.max_exclusive { ')' } else { ']' })
    }
}

/// A number as a person reads it: `-1`, `0.001`, `inf`, `1e308` (never 300 digits).
pub fn write_number(f: &mut impl fmt::Write, v: f64) -> fmt::Result {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) { write!(f, "{v}") } else { write!(f, "{v:e}") }
}

/// A parameter name as a caller spelled it, kept for the error message in a fixed buffer
/// (truncated to 63 bytes at a character boundary) so that reporting it never allocates.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct ParamName {
    bytes: [u8; 63],
    len: u8,
}

impl From<&str> for ParamName {
    fn from(s: &str) -> Self {
        let mut len = s.len().min(63);
        while !s.is_char_boundary(len) {
            len -= 1;
        }
        let mut bytes = [0; 63];
        bytes[..len].copy_from_slice(&s.as_bytes()[..len]);
        ParamName { bytes, len: len as u8 }
    }
}

impl ParamName {
    /// The (possibly truncated) name.
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..self.len as usize]).unwrap_or("")
    }
}

impl fmt::Display for ParamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for ParamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}
