//! The configuration through the C ABI: `rg_config`, expanded from the core's one table
//! (`for_each_config_field!`, [`reactive_grasp::config::PARAMS`]), its conversions and checks,
//! `rg_config_init` and the table of parameters (`rg_config_param_*`).

use core::ffi::c_char;

use super::{CEnum, Fail, guarded, rg_status};
use reactive_grasp::config::{
    ControlLaw, InterpolatorConfig, ObstacleDistance, PARAMS, Param, ParamKind, ParamValue, field_type, find_param,
};
use reactive_grasp::controller::ControllerConfig;
use reactive_grasp::error::Error;

/// How C holds a parameter of each Rust type: `double`, `size_t`, a C-safe boolean (`uint8_t`
/// holding 0 or 1: C may write any byte there, which a Rust `bool` must never hold) and an
/// enum as its `int32_t`.
pub trait CField: ParamValue {
    /// The field's type in `rg_config`.
    type C: Copy + core::fmt::Debug;
    /// Its C spelling.
    const C_TYPE: &'static str;
    /// The value as C holds it.
    fn to_c(self) -> Self::C;
    /// What C wrote, as the table passes it (range-checked before [`CField::from_c`]).
    fn c_to_f64(c: Self::C) -> f64;
    /// The value of a field already accepted by the table's check.
    fn from_c(c: Self::C) -> Self {
        Self::from_f64(Self::c_to_f64(c))
    }
}

impl CField for f64 {
    type C = f64;
    const C_TYPE: &'static str = "double";
    fn to_c(self) -> f64 {
        self
    }
    fn c_to_f64(c: f64) -> f64 {
        c
    }
}

impl CField for usize {
    type C = usize;
    const C_TYPE: &'static str = "size_t";
    fn to_c(self) -> usize {
        self
    }
    fn c_to_f64(c: usize) -> f64 {
        c as f64
    }
}

impl CField for bool {
    type C = u8;
    const C_TYPE: &'static str = "uint8_t";
    fn to_c(self) -> u8 {
        u8::from(self)
    }
    fn c_to_f64(c: u8) -> f64 {
        f64::from(c)
    }
}

/// [`CField`] of a value enum: its `int32_t`.
macro_rules! enum_c_field {
    ($($t:ty),*) => {$(
        impl CField for $t {
            type C = i32;
            const C_TYPE: &'static str = <$t as CEnum>::ABI.c_name;
            fn to_c(self) -> i32 {
                self.into()
            }
            fn c_to_f64(c: i32) -> f64 {
                f64::from(c)
            }
        }
    )*};
}
enum_c_field!(ControlLaw, ObstacleDistance);

/// A field of `rg_config`: its C type, where it is, and how to read what C wrote there.
pub struct CFieldInfo {
    /// The field's name (the table's row of the same index has it too).
    pub name: &'static str,
    /// Its C type (`double`, `size_t`, `uint8_t` or the enum's `rg_*` name).
    pub c_type: &'static str,
    /// `offsetof(rg_config, name)`.
    pub offset: usize,
    raw: fn(&rg_config) -> f64,
}

impl CFieldInfo {
    /// What C wrote into the field, as a double (any byte of a boolean, any `int32_t` of an enum:
    /// this is what the table's check sees before the value is converted).
    pub fn get_raw(&self, c: &rg_config) -> f64 {
        (self.raw)(c)
    }
}

/// `rg_config` and its field table from the core's field list (see `for_each_config_field!`).
macro_rules! c_config {
    (stream { $($s:ident,)* } planner { $($p:ident,)* }) => {
        /// Parameters of the planner and of the 1 kHz stream (one struct for both, so the two
        /// loops agree), in the order of the table; written into the header by `tools/rg-header`.
        #[repr(C)]
        #[derive(Debug, Clone, Copy)]
        pub struct rg_config {
            /// `sizeof(rg_config)` as the caller compiled it: checked against this library's.
            pub struct_size: usize,
            $( #[allow(missing_docs)] pub $s: <field_type::$s as CField>::C, )*
            $( #[allow(missing_docs)] pub $p: <field_type::$p as CField>::C, )*
        }

        impl rg_config {
            /// The C struct of `c`, `struct_size` set.
            pub fn from_config(c: &ControllerConfig) -> Self {
                rg_config {
                    struct_size: core::mem::size_of::<rg_config>(),
                    $( $s: CField::to_c(c.stream.$s), )*
                    $( $p: CField::to_c(c.$p), )*
                }
            }

            /// The same values as a [`ControllerConfig`], not validated (a boolean or enum field
            /// outside its values is not refused here: check with [`rg_config::check_fields`] first).
            pub fn to_config_unchecked(&self) -> ControllerConfig {
                ControllerConfig {
                    stream: InterpolatorConfig { $( $s: CField::from_c(self.$s), )* },
                    $( $p: CField::from_c(self.$p), )*
                }
            }
        }

        /// The fields of `rg_config` but `struct_size`, in the order of the table's rows.
        pub static C_FIELDS: &[CFieldInfo] = &[
            $( CFieldInfo {
                name: stringify!($s),
                c_type: <field_type::$s as CField>::C_TYPE,
                offset: core::mem::offset_of!(rg_config, $s),
                raw: |c| <field_type::$s as CField>::c_to_f64(c.$s),
            }, )*
            $( CFieldInfo {
                name: stringify!($p),
                c_type: <field_type::$p as CField>::C_TYPE,
                offset: core::mem::offset_of!(rg_config, $p),
                raw: |c| <field_type::$p as CField>::c_to_f64(c.$p),
            }, )*
        ];
    };
}
reactive_grasp::for_each_config_field!(c_config);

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
    /// 1: the value must be > `min_value`; 0: >=.
    pub min_exclusive: u8,
    /// 1: the value must be < `max_value`; 0: <=.
    pub max_exclusive: u8,
    /// Byte offset of the field in `rg_config` (`offsetof(rg_config, name)`).
    pub offset: usize,
}

impl rg_param_info {
    fn of(p: &Param, field: &CFieldInfo) -> Self {
        let [name, unit, doc] = p.info.c_strings();
        rg_param_info {
            name: name.as_ptr(),
            unit: unit.as_ptr(),
            doc: doc.as_ptr(),
            kind: p.info.kind.into(),
            default_value: p.default_value(),
            min_value: p.info.min_value,
            max_value: p.info.max_value,
            min_exclusive: u8::from(p.info.min_exclusive),
            max_exclusive: u8::from(p.info.max_exclusive),
            offset: field.offset,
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

    /// Every boolean field holds 0 or 1 and every enum field one of its enum's values (C may
    /// write any byte or `int32_t` there); the error names the field, e.g.
    /// "virtual_orientation = 2 is not a bool (0 or 1)".
    pub fn check_fields(&self) -> Result<(), Error> {
        PARAMS
            .iter()
            .zip(C_FIELDS)
            .filter(|(p, _)| matches!(p.info.kind, ParamKind::Bool | ParamKind::Enum))
            .try_for_each(|(p, f)| p.info.check(f.get_raw(self)))
    }

    /// The validated Rust configuration.
    pub(super) fn to_rust(self) -> Result<ControllerConfig, Fail> {
        self.check_struct_size()?;
        self.check_fields()?;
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
        *out = rg_param_info::of(p, &C_FIELDS[index]);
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

/// The value of the parameter `name` in `*config` (an integer or a boolean as 0.0 / 1.0; what C
/// wrote into the field, unchecked: a boolean byte of 2 reads 2.0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_config_get_param(
    config: *const rg_config,
    name: *const c_char,
    value: *mut f64,
) -> rg_status {
    guarded(|| {
        let c = ref_in!(config, "config");
        c.check_struct_size()?;
        let (index, _) = param_named(name)?;
        let out = ref_out!(value, "value");
        *out = C_FIELDS[index].get_raw(c);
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
        c.check_fields()?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `rg_config` holds every row of the table, in its order, each field its kind's C type.
    #[test]
    fn the_struct_is_the_table_in_order_and_round_trips() {
        assert_eq!(C_FIELDS.len(), PARAMS.len());
        let mut last_end = core::mem::size_of::<usize>();
        for (p, f) in PARAMS.iter().zip(C_FIELDS) {
            assert_eq!(p.info.name(), f.name);
            let size = match p.info.kind {
                ParamKind::Real => 8,
                ParamKind::Integer => core::mem::size_of::<usize>(),
                ParamKind::Bool => 1,
                ParamKind::Enum => 4,
            };
            assert!(f.offset >= last_end, "{} overlaps the previous field", f.name);
            last_end = f.offset + size;
            if p.info.kind == ParamKind::Bool {
                assert_eq!(f.c_type, "uint8_t", "{}", f.name);
            }
        }
        assert!(last_end <= core::mem::size_of::<rg_config>());
        let mut c = ControllerConfig::default();
        for (k, p) in PARAMS.iter().enumerate() {
            let v = match p.info.kind {
                ParamKind::Bool => 1.0 - p.default_value(),
                ParamKind::Integer | ParamKind::Enum => p.info.max_value,
                ParamKind::Real if p.info.max_value.is_finite() => p.info.max_value,
                ParamKind::Real => 1.0 + k as f64,
            };
            p.set(&mut c, v).unwrap();
        }
        let raw = rg_config::from_config(&c);
        raw.check_fields().unwrap();
        assert_eq!(raw.to_config_unchecked(), c);
    }

    #[test]
    fn an_enum_or_boolean_outside_its_values_is_refused_naming_the_field() {
        let mut raw = rg_config::from_config(&ControllerConfig::default());
        raw.law = 7;
        assert_eq!(raw.check_fields().unwrap_err().to_string(), "law = 7 is out of range [0, 3]");
        raw.law = 0;
        raw.pick_enabled = 2;
        assert_eq!(raw.check_fields().unwrap_err().to_string(), "pick_enabled = 2 is not a bool (0 or 1)");
        raw.pick_enabled = 0;
        raw.virtual_orientation = 0x80;
        assert_eq!(raw.check_fields().unwrap_err().to_string(), "virtual_orientation = 128 is not a bool (0 or 1)");
        raw.virtual_orientation = 1;
        raw.check_fields().unwrap();
    }
}
