//! The C mirrors of the core's plain structs (the planner output, the joint descriptions and
//! limits, the gripper and force reports, the interaction cylinder), expanded from the core's one declaration of each
//! (`for_each_<struct>_field!`): the `#[repr(C)]` struct, its conversion (to C for what the
//! library writes, from C, checked, for what it reads) and the description of its C fields that
//! `tools/rg-header` writes into the header and the Python binding's generated module. How each
//! Rust field type is held in C is [`CMirror`]: a `double`, `size_t` or `uint32_t` as itself, a
//! boolean as a C-safe `uint8_t` (0 or 1), an enum as its `int32_t`, a joint array (`[f64; N]`)
//! as `double[RG_MAX_DOF]` with the struct's `dof`, a pose as its position and quaternion, and a
//! nested declared struct as its fields, prefixed with the field's name (`gripper_width_m`).

use nalgebra::Vector3;

use super::{CEnum, Fail, RG_MAX_DOF};
use reactive_grasp::cycle::{Phase, PlannerOutput, StopReason};
use reactive_grasp::gripper::{ExternalForce, GripperCommand, GripperRequest, GripperState};
use reactive_grasp::model::{JointDesc, JointKind, JointLimits};
use reactive_grasp::regulation::InteractionCylinder;
use reactive_grasp::spatial::Transform;

/// The joint arrays' length in the C mirrors: the declarations' `[f64; N]` name `N`, which in
/// this module is the largest DoF (a conversion from a struct of `N` joints pads the rest with 0).
const N: usize = RG_MAX_DOF;

/// What a C field holds, for its type and comment in the header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CPartKind {
    /// A number or an array of numbers.
    Number,
    /// A C-safe boolean: `uint8_t`, 1 or 0.
    Bool,
    /// An enum, by its C type name (`rg_phase`); held as `int32_t`.
    Enum(&'static str),
}

/// One field of a C mirror as the header declares it.
#[derive(Debug, Clone)]
pub struct CPart {
    /// The C field name (a nested part: the Rust field's name, `_`, the part's name).
    pub name: String,
    /// The C element type (`double`, `size_t`, `uint32_t`, `uint8_t`, `int32_t`, an enum's name).
    pub c_type: &'static str,
    /// The array length, if an array.
    pub len: Option<usize>,
    /// The length as the header spells it (`RG_MAX_DOF` for a joint array, else the number).
    pub len_name: Option<String>,
    /// `offsetof(struct, name)`.
    pub offset: usize,
    /// The documentation lines (each with its leading space, as `///` gives it).
    pub doc: Vec<&'static str>,
    /// What the field holds.
    pub kind: CPartKind,
}

impl CPart {
    fn of(c_type: &'static str, len: Option<usize>, kind: CPartKind) -> Vec<CPart> {
        let len_name = len.map(|l| l.to_string());
        vec![CPart { name: String::new(), c_type, len, len_name, offset: 0, doc: Vec::new(), kind }]
    }
}

/// How C holds a Rust type of a declared struct's field.
pub trait CMirror {
    /// The C representation.
    type C: Copy + core::fmt::Debug;
    /// Its C fields, offsets relative to the start of [`CMirror::C`] (one unnamed part for a
    /// scalar or an array).
    fn parts() -> Vec<CPart>;
}

/// The conversion of what the library writes to C.
pub trait ToC<C> {
    /// The value as C holds it.
    fn to_c(&self) -> C;
}

/// The conversion of what C wrote, checked (a boolean byte other than 0/1, an enum value the
/// enum does not list are refused, naming the field).
pub(crate) trait FromC<C>: Sized {
    /// The value of `c`, or the refusal naming `field`.
    fn from_c(c: &C, field: &FieldName) -> Result<Self, Fail>;
}

/// What C wrote into a whole mirror (`rg_gripper_state`, …), checked field by field.
pub(crate) fn from_c<T: FromC<C>, C>(c: &C) -> Result<T, Fail> {
    // A whole struct is no field: each field's name comes from the struct's own expansion.
    T::from_c(c, &FieldName { path: "", bool_what: "" })
}

/// A field's C name in the messages of [`FromC`] (static: reporting an error never allocates).
pub(crate) struct FieldName {
    /// `struct.field`.
    pub(crate) path: &'static str,
    /// `struct.field (0 or 1)`, for a boolean.
    pub(crate) bool_what: &'static str,
}

macro_rules! same_in_c {
    ($($t:ty => $c_type:literal),*) => {$(
        impl CMirror for $t {
            type C = $t;
            fn parts() -> Vec<CPart> {
                CPart::of($c_type, None, CPartKind::Number)
            }
        }
        impl ToC<$t> for $t {
            fn to_c(&self) -> $t {
                *self
            }
        }
        impl FromC<$t> for $t {
            fn from_c(c: &$t, _: &FieldName) -> Result<Self, Fail> {
                Ok(*c)
            }
        }
    )*};
}
same_in_c!(f64 => "double", u32 => "uint32_t", usize => "size_t");

impl CMirror for bool {
    type C = u8;
    fn parts() -> Vec<CPart> {
        CPart::of("uint8_t", None, CPartKind::Bool)
    }
}

impl ToC<u8> for bool {
    fn to_c(&self) -> u8 {
        u8::from(*self)
    }
}

impl FromC<u8> for bool {
    fn from_c(c: &u8, field: &FieldName) -> Result<Self, Fail> {
        super::c_bool(*c, field.bool_what)
    }
}

macro_rules! enum_in_c {
    ($($t:ty),*) => {$(
        impl CMirror for $t {
            type C = i32;
            fn parts() -> Vec<CPart> {
                CPart::of("int32_t", None, CPartKind::Enum(<$t as CEnum>::ABI.c_name))
            }
        }
        impl ToC<i32> for $t {
            fn to_c(&self) -> i32 {
                (*self).into()
            }
        }
        impl FromC<i32> for $t {
            fn from_c(c: &i32, field: &FieldName) -> Result<Self, Fail> {
                <$t>::try_from(*c)
                    .map_err(|_| Fail::not_enum(field.path, <$t as CEnum>::ABI.c_name))
            }
        }
    )*};
}
enum_in_c!(Phase, StopReason, GripperCommand, JointKind);

impl<const K: usize> CMirror for [f64; K] {
    type C = [f64; K];
    fn parts() -> Vec<CPart> {
        CPart::of("double", Some(K), CPartKind::Number)
    }
}

/// A joint array of `M` joints into C's `K` entries (the rest 0), or a fixed array as itself.
impl<const M: usize, const K: usize> ToC<[f64; K]> for [f64; M] {
    fn to_c(&self) -> [f64; K] {
        const { assert!(M <= K, "more joints than the C array holds") };
        let mut c = [0.0; K];
        c[..M].copy_from_slice(self);
        c
    }
}

impl<const K: usize> FromC<[f64; K]> for [f64; K] {
    fn from_c(c: &[f64; K], _: &FieldName) -> Result<Self, Fail> {
        Ok(*c)
    }
}

impl CMirror for Vector3<f64> {
    type C = [f64; 3];
    fn parts() -> Vec<CPart> {
        <[f64; 3]>::parts()
    }
}

impl FromC<[f64; 3]> for Vector3<f64> {
    fn from_c(c: &[f64; 3], _: &FieldName) -> Result<Self, Fail> {
        Ok(Vector3::from(*c))
    }
}

/// A pose in C: its position and unit quaternion (the header names them `<field>_position_m`,
/// `<field>_quat_xyzw`).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CPose {
    /// Position (m).
    pub position_m: [f64; 3],
    /// Orientation, a unit quaternion (x, y, z, w).
    pub quat_xyzw: [f64; 4],
}

impl CMirror for Transform {
    type C = CPose;
    fn parts() -> Vec<CPart> {
        let part = |name: &str, len: usize, offset: usize, doc: &'static str| CPart {
            name: name.into(),
            c_type: "double",
            len: Some(len),
            len_name: Some(len.to_string()),
            offset,
            doc: vec![doc],
            kind: CPartKind::Number,
        };
        vec![
            part("position_m", 3, core::mem::offset_of!(CPose, position_m), " Its position."),
            part("quat_xyzw", 4, core::mem::offset_of!(CPose, quat_xyzw), " Its orientation (x, y, z, w)."),
        ]
    }
}

impl ToC<CPose> for Transform {
    fn to_c(&self) -> CPose {
        CPose { position_m: self.translation_m.into(), quat_xyzw: self.quaternion_xyzw() }
    }
}

/// Which way a mirror crosses the boundary: the library writes it (`output`) or reads it
/// (`input`: converted with `FromC`, enums held as `int32_t` since C may write any value).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// The library writes it.
    Output,
    /// The library reads it.
    Input,
}

/// Appends the C parts of one Rust field: its own documentation, then each part's.
fn push_field(
    parts: &mut Vec<CPart>,
    field: &str,
    rust_type: &str,
    doc: &[&'static str],
    offset: usize,
    of_type: Vec<CPart>,
) {
    for (k, p) in of_type.into_iter().enumerate() {
        let name = if p.name.is_empty() { field.to_string() } else { format!("{field}_{}", p.name) };
        // A joint array of the declaration (`[f64; N]`) has the header's RG_MAX_DOF entries.
        let joint_array = rust_type.replace(' ', "") == "[f64;N]";
        let len_name = if joint_array { Some("RG_MAX_DOF".to_string()) } else { p.len_name };
        // The field's own documentation once, on its first part.
        let mut lines = if k == 0 { doc.to_vec() } else { Vec::new() };
        lines.extend(p.doc);
        parts.push(CPart { name, len_name, offset: offset + p.offset, doc: lines, ..p });
    }
}

/// A C mirror as `tools/rg-header` writes it.
#[derive(Debug)]
pub struct MirrorInfo {
    /// The C type name.
    pub c_name: &'static str,
    /// The struct's documentation lines.
    pub doc: &'static [&'static str],
    /// Which way it crosses the boundary.
    pub direction: Direction,
    /// `sizeof` of the struct.
    pub size: usize,
    /// Its C fields in order.
    pub parts: fn() -> Vec<CPart>,
    /// C fields of an enum the header declares `int32_t` although the library writes them: a
    /// caller must take a value its header does not list (from a newer library) as "none", and in
    /// C++ may store one there (an enum-typed field would refuse it).
    pub open_enums: &'static [&'static str],
}

/// The C mirror of a core struct from its declaration: `c_mirror! { /// doc  output|input
/// rg_name = RustName [<N>]; fields { … } }`, the tokens the core's `for_each_<struct>_field!`
/// hands over. A struct over `N` joints gets a leading `dof`.
macro_rules! c_mirror {
    (
        $(#[doc = $sdoc:literal])*
        $dir:ident $cname:ident = $rust:ident $(<$n:ident>)?;
        $(open enums { $($open:ident),* };)?
        fields { $( [$($doc:literal),+] $field:ident: $ty:ty, )* }
    ) => {
        $(#[doc = $sdoc])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy)]
        pub struct $cname {
            $( #[doc = " Number of valid entries of the joint arrays (the model's DoF)."] pub dof: c_mirror!(@usize $n), )?
            $( $(#[doc = $doc])+ pub $field: <$ty as CMirror>::C, )*
        }

        impl $cname {
            /// The C fields in order, as the header declares them.
            pub fn c_parts() -> Vec<CPart> {
                #[allow(unused_mut)]
                let mut parts = Vec::new();
                $(
                    let _ = stringify!($n);
                    push_field(
                        &mut parts,
                        "dof",
                        "usize",
                        &[" Number of valid entries of the joint arrays (the model's DoF)."],
                        core::mem::offset_of!($cname, dof),
                        <usize as CMirror>::parts(),
                    );
                )?
                $(
                    push_field(
                        &mut parts,
                        stringify!($field),
                        stringify!($ty),
                        &[$($doc),+],
                        core::mem::offset_of!($cname, $field),
                        <$ty as CMirror>::parts(),
                    );
                )*
                parts
            }

            /// The header's description of this mirror.
            pub const INFO: MirrorInfo = MirrorInfo {
                c_name: stringify!($cname),
                doc: &[$($sdoc),*],
                direction: c_mirror!(@direction $dir),
                open_enums: &[$($(stringify!($open)),*)?],
                size: core::mem::size_of::<$cname>(),
                parts: $cname::c_parts,
            };
        }

        c_mirror!(@$dir $cname = $rust $(<$n>)?; $( $field, )*);
    };
    (@usize $n:ident) => { usize };
    (@direction output) => { Direction::Output };
    (@direction input) => { Direction::Input };
    (@output $cname:ident = $rust:ident $(<$n:ident>)?; $( $field:ident, )*) => {
        impl<$(const $n: usize)?> ToC<$cname> for $rust $(<$n>)? {
            fn to_c(&self) -> $cname {
                $cname { $( dof: $n, )? $( $field: ToC::to_c(&self.$field), )* }
            }
        }
        c_mirror!(@nested $cname = $rust $(<$n>)?);
    };
    (@input $cname:ident = $rust:ident; $( $field:ident, )*) => {
        impl FromC<$cname> for $rust {
            fn from_c(c: &$cname, _: &FieldName) -> Result<Self, Fail> {
                Ok($rust {
                    $( $field: FromC::from_c(&c.$field, &FieldName {
                        path: concat!(stringify!($cname), ".", stringify!($field)),
                        bool_what: concat!(stringify!($cname), ".", stringify!($field), " (0 or 1)"),
                    })?, )*
                })
            }
        }
        c_mirror!(@nested $cname = $rust);
    };
    // A struct without joints can be a field of another mirror (its parts prefixed there).
    (@nested $cname:ident = $rust:ident) => {
        impl CMirror for $rust {
            type C = $cname;
            fn parts() -> Vec<CPart> {
                $cname::c_parts()
            }
        }
    };
    (@nested $cname:ident = $rust:ident <$n:ident>) => {};
}

reactive_grasp::for_each_joint_desc_field!(c_mirror {
    /// One joint as a URDF describes it (what walking a chain with urdfdom yields), plus the
    /// acceleration and jerk limits a URDF does not carry. Fixed joints are folded into the
    /// chain. Accepted (else `RG_ERR_INVALID_MODEL` naming the joint and the bound,
    /// `RG_ERR_NON_FINITE` for NaN/Inf): the origin within 10 m of the parent frame
    /// (`MAX_POSITION_M`); `q_min < q_max`, within ±1000 rad for a revolute joint
    /// (`MAX_JOINT_RANGE_RAD`), ±10 m for a prismatic one; `qd_max` in [1e-3, 100]
    /// (`MAX_JOINT_VELOCITY`), `qdd_max` in [1e-3, 1e4] (`MAX_JOINT_ACCELERATION`), `qddd_max` in
    /// [1e-3, 1e7] (`MAX_JOINT_JERK`), the lower bound `MIN_JOINT_LIMIT`: physical magnitudes, so
    /// that no accepted model makes an output non-finite (a placeholder such as DBL_MAX is refused).
    input rg_joint_desc = JointDesc;
});

reactive_grasp::for_each_joint_limits_field!(c_mirror {
    /// Per-joint limits of a model (entries past `dof` are 0).
    output rg_joint_limits = JointLimits<N>;
});

reactive_grasp::for_each_gripper_request_field!(c_mirror {
    /// The gripper command of a cycle (in C: the `gripper_*` fields of `rg_planner_output`).
    output rg_gripper_request = GripperRequest;
});

reactive_grasp::for_each_planner_output_field!(c_mirror {
    /// One planner cycle's result (see the Rust `PlannerOutput`). Arrays hold `dof` entries.
    output rg_planner_output = PlannerOutput<N>;
    open enums { gripper_command };
});

reactive_grasp::for_each_gripper_state_field!(c_mirror {
    /// What the caller reports about the gripper (`rg_controller_set_gripper_state`).
    ///
    /// `moving` and `holding` are C-safe booleans: 1 (true) or 0 (false), any other byte refused.
    /// `moving` must be 1 from the moment a command (a change of `gripper_command` or
    /// `gripper_width_m`) is sent until the motion it started has finished, including the time
    /// before the hand starts: a report with `moving` 0 stamped at or after the grasp event's
    /// cycle is the closure's outcome (`holding` 1: lift; 0: the closure was empty, retry or
    /// fail), and a report of a hand at rest, open (`holding` 0, `width_m` at least 0.9 ×
    /// `gripper_width_m`), lets the descent start. After a successful closure, a report with `moving`
    /// 0 and `holding` 0 is a slip. `holding` is the hand's judgement that it holds an
    /// object: with franka_gripper, the last grasp action succeeded (the fingers stopped within the
    /// grasp goal's epsilon of its width: the epsilon is the caller's, the grasp width is
    /// `gripper_grasp_width_m`), no open since, and the width not below the grasp width minus the
    /// inner epsilon.
    input rg_gripper_state = GripperState;
});

reactive_grasp::for_each_external_force_field!(c_mirror {
    /// What the caller reports about the external force on the tool
    /// (`rg_controller_set_external_force`), in the base frame. franka_ros' `F_ext` (libfranka's
    /// `K_F_ext_hat_K`) is expressed in the stiffness frame `<arm_id>_K`, not the base frame: rotate
    /// it into the base frame (libfranka's `O_F_ext_hat_K` is the same force in the base frame), and
    /// negate it (see `base_force_n`).
    input rg_external_force = ExternalForce;
});

reactive_grasp::for_each_interaction_cylinder_field!(c_mirror {
    /// The operator's interaction area (§4.3): an upright cylinder in the base frame.
    input rg_interaction_cylinder = InteractionCylinder;
});

/// The mirrors the header declares, in its order (`rg_gripper_request` is not one: its fields
/// are `rg_planner_output`'s `gripper_*`).
pub const MIRRORS: &[MirrorInfo] = &[
    rg_gripper_state::INFO,
    rg_external_force::INFO,
    rg_planner_output::INFO,
    rg_joint_desc::INFO,
    rg_joint_limits::INFO,
    rg_interaction_cylinder::INFO,
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rg_status;

    /// Each mirror's parts tile the C struct as a C compiler lays it out: in order, each at the
    /// next offset its alignment allows, none overlapping, the size the end rounded up to 8.
    #[test]
    fn the_parts_are_the_c_layout_of_each_mirror() {
        for m in MIRRORS {
            let mut end = 0usize;
            for p in (m.parts)() {
                let (size, align) = match p.c_type {
                    "double" | "size_t" => (8, 8),
                    "uint32_t" | "int32_t" => (4, 4),
                    "uint8_t" => (1, 1),
                    t => panic!("{}: C type {t}", m.c_name),
                };
                let at = end.next_multiple_of(align);
                assert_eq!(p.offset, at, "{}.{}", m.c_name, p.name);
                end = at + size * p.len.unwrap_or(1);
            }
            assert_eq!(m.size, end.next_multiple_of(8), "sizeof({})", m.c_name);
            let parts = (m.parts)();
            for open in m.open_enums {
                let p = parts.iter().find(|p| p.name == *open).unwrap_or_else(|| panic!("{}.{open}", m.c_name));
                assert!(matches!(p.kind, CPartKind::Enum(_)), "{}.{open} is not an enum", m.c_name);
            }
        }
    }

    #[test]
    fn the_planner_output_flattens_its_pose_and_gripper_request() {
        let names: Vec<String> = rg_planner_output::c_parts().into_iter().map(|p| p.name).collect();
        let at = |n: &str| names.iter().position(|x| x == n).unwrap_or_else(|| panic!("{n} missing"));
        assert_eq!(at("dof"), 0);
        assert_eq!(at("base_T_tool_quat_xyzw"), at("base_T_tool_position_m") + 1);
        assert_eq!(
            &names[at("gripper_command")..at("gripper_command") + 4],
            ["gripper_command", "gripper_width_m", "gripper_speed_m_s", "gripper_force_n"]
        );
        assert_eq!(names.last().map(String::as_str), Some("attempt"));
    }

    #[test]
    fn an_input_mirror_refuses_a_bad_boolean_byte_or_enum_value_naming_the_field() {
        let c = rg_gripper_state { stamp_s: 0.0, width_m: 0.0, moving: 0, holding: 2 };
        let e = from_c::<GripperState, _>(&c).unwrap_err();
        assert_eq!(e.to_string(), "rg_gripper_state.holding (0 or 1) = 2 is out of range");
        let j = rg_joint_desc {
            kind: 7,
            origin_xyz_m: [0.0; 3],
            origin_rpy_rad: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            q_min: -1.0,
            q_max: 1.0,
            qd_max: 1.0,
            qdd_max: 1.0,
            qddd_max: 1.0,
        };
        let e = from_c::<JointDesc, _>(&j).unwrap_err();
        assert_eq!(e.to_string(), "rg_joint_desc.kind is not an rg_joint_kind");
        assert_eq!(e.status(), rg_status::RG_ERR_INVALID_ENUM);
    }
}
