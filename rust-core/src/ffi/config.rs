//! The configuration through the C ABI: `rg_config_init`, the conversions, and the table of
//! parameters (`rg_config_param_*`, generated from [`crate::config::PARAMS`]).

use core::ffi::c_char;

use super::{Fail, guarded, rg_status};
use crate::config::{PARAMS, Param, find_param};
use crate::controller::ControllerConfig;
use crate::error::Error;

pub use crate::config::rg_config;

/// One row of the configuration table. All strings are static, NUL-terminated and owned by the
/// library: never free them.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct rg_param_info {
    /// The `rg_config` field name, e.g. "alpha_max_m_s".
    pub name: *const c_char,
    /// "m/s", "rad", "1/s", "s", ... ("" for none).
    pub unit: *const c_char,
    /// One line of documentation.
    pub doc: *const c_char,
    /// An `rg_param_kind` value.
    pub kind: i32,
    /// The value `rg_config_init` writes.
    pub default_value: f64,
    /// Lower bound of the valid range.
    pub min_value: f64,
    /// Upper bound of the valid range (may be +INFINITY).
    pub max_value: f64,
    /// true: the value must be > `min_value`, else >=.
    pub min_exclusive: bool,
    /// true: the value must be < `max_value`, else <=.
    pub max_exclusive: bool,
    /// Byte offset of the field in `rg_config` (`offsetof(rg_config, name)`).
    pub offset: usize,
}

impl rg_param_info {
    fn of(p: &Param) -> Self {
        let [name, unit, doc] = p.info.c_strings();
        rg_param_info {
            name: name.as_ptr(),
            unit: unit.as_ptr(),
            doc: doc.as_ptr(),
            kind: p.info.kind.into(),
            default_value: p.default_value(),
            min_value: p.info.min_value,
            max_value: p.info.max_value,
            min_exclusive: p.info.min_exclusive,
            max_exclusive: p.info.max_exclusive,
            offset: p.info.offset,
        }
    }
}

impl rg_config {
    /// Refuses a struct compiled against another layout (before any field past `struct_size`
    /// is read).
    fn check_struct_size(&self) -> Result<(), Fail> {
        if self.struct_size != core::mem::size_of::<rg_config>() {
            return Err(Fail::msg(
                rg_status::RG_ERR_INCOMPATIBLE_STRUCT,
                "rg_config.struct_size differs from this library's sizeof(rg_config): call rg_config_init",
            ));
        }
        Ok(())
    }

    /// The validated Rust configuration.
    pub(super) fn to_rust(self) -> Result<ControllerConfig, Fail> {
        self.check_struct_size()?;
        self.check_enums()?;
        let c = self.to_config_unchecked();
        c.validate()?;
        Ok(c)
    }
}

/// `config` (checked) or the defaults for NULL.
pub(super) fn config_or_default(config: *const rg_config) -> Result<ControllerConfig, Fail> {
    match unsafe { config.as_ref() } {
        None => Ok(ControllerConfig::default()),
        Some(c) => c.to_rust(),
    }
}

fn param_named(name: *const c_char) -> Result<(usize, &'static Param), Fail> {
    let name = str_in!(name, "name");
    find_param(name).ok_or_else(|| Error::UnknownParameter { name: name.into() }.into())
}

/// Writes the default parameters (the paper's setup) into `*config`, `struct_size` included.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_init(config: *mut rg_config) -> rg_status {
    guarded(|| {
        let out = ref_out!(config, "config");
        *out = rg_config::from_config(&ControllerConfig::default());
        Ok(())
    })
}

/// Number of parameters in the table (the fields of `rg_config` but `struct_size`).
#[unsafe(no_mangle)]
pub extern "C" fn rg_config_param_count() -> usize {
    PARAMS.len()
}

/// Row `index` (0 ≤ index < `rg_config_param_count()`, in the order of the `rg_config`
/// fields) of the table into `*info`; `RG_ERR_OUT_OF_RANGE` for a bad index.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_param_info(index: usize, info: *mut rg_param_info) -> rg_status {
    guarded(|| {
        let out = ref_out!(info, "info");
        let p = PARAMS.get(index).ok_or(Error::OutOfRange {
            what: "parameter index (0 <= index < rg_config_param_count())",
            value: index as f64,
        })?;
        *out = rg_param_info::of(p);
        Ok(())
    })
}

/// The index in the table of the parameter `name`; `RG_ERR_UNKNOWN_PARAMETER` (the message
/// names it) if there is none.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_param_index(name: *const c_char, index: *mut usize) -> rg_status {
    guarded(|| {
        let out = ref_out!(index, "index");
        *out = param_named(name)?.0;
        Ok(())
    })
}

/// The value of the parameter `name` in `*config` (an integer or a bool as 0.0 / 1.0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_get_param(
    config: *const rg_config,
    name: *const c_char,
    value: *mut f64,
) -> rg_status {
    guarded(|| {
        let c = ref_in!(config, "config");
        c.check_struct_size()?;
        let (_, p) = param_named(name)?;
        let out = ref_out!(value, "value");
        *out = p.get_raw(c);
        Ok(())
    })
}

/// Sets the parameter `name` of `*config` to `value` after checking its kind (an integer, a
/// bool as 0.0 or 1.0), its range (`rg_config_param_info`) and |value| ≤ 1e9 for every parameter
/// (`MAX_PARAM_MAGNITUDE`: an unbounded range still refuses absurd values); the error
/// (`rg_last_error()`) names the parameter, e.g.
/// "alpha_max_m_s = -1 is out of range (0, inf) m/s". On error `*config` is unchanged. The
/// checks between parameters (`d_min_m < d_max_m`, the periods) are `rg_config_validate`'s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_set_param(config: *mut rg_config, name: *const c_char, value: f64) -> rg_status {
    guarded(|| {
        let c = ref_out!(config, "config");
        c.check_struct_size()?;
        let (_, p) = param_named(name)?;
        c.check_enums()?;
        let mut rust = c.to_config_unchecked();
        p.set(&mut rust, value)?;
        *c = rg_config::from_config(&rust);
        Ok(())
    })
}

/// Checks what `rg_controller_new` checks: `struct_size`, the range of every field (its table
/// range and within ±1e9) and the checks between fields (`d_min_m < d_max_m`, `sample_period_s <=
/// setpoint_period_s <= stale_after_s`, at most 200 samples per setpoint: `setpoint_period_s /
/// sample_period_s <= 200`, `MAX_SAMPLES_PER_SETPOINT`); the error names the parameter(s).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_validate(config: *const rg_config) -> rg_status {
    guarded(|| {
        ref_in!(config, "config").to_rust()?;
        Ok(())
    })
}
