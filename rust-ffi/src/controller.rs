//! The planner handle (`rg_controller`): configuration, frames, targets, the clearance
//! callback, one `rg_controller_step` per planner period (its input `rg_cycle_input`), and
//! the paths EE⁺ / EE⁻.

use super::{
    ByDof, Fail, LastError, ModelAny, ToC, by_dof, c_bool, config_or_default, dof_out, fixed, fixed_opt, free_handle,
    from_c, guarded, impl_handle, last_error_of, model_for_new, on_handle, put_handle, rg_clearance_fn, rg_config,
    rg_external_force, rg_gripper_state, rg_model, rg_planner_output, rg_status, with_handle,
};
use core::ffi::{c_char, c_void};
use reactive_grasp::controller::{Controller, FrameId, PlannerInput, PlannerOutput, TargetInput};
use reactive_grasp::error::Error;
use reactive_grasp::pick::{ExternalForce, GripperState};
use reactive_grasp::regulation::{ClearanceQuery, QueryFailed};
use reactive_grasp::spatial::Transform;

/// The planner: one `rg_controller_step` per planner period.
pub struct rg_controller {
    inner: ByDof<Box<Controller<6>>, Box<Controller<7>>>,
    callback: rg_clearance_fn,
    user: *mut c_void,
    error: LastError,
    poisoned: bool,
}

impl rg_controller {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
}

impl_handle!(rg_controller);

/// Adapts the C callback to the core's clearance query.
struct CallbackQuery {
    callback: rg_clearance_fn,
    user: *mut c_void,
}

impl ClearanceQuery for CallbackQuery {
    fn clearance(&mut self, points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed> {
        match self.callback {
            None => {
                clearance_m.fill(f64::INFINITY);
                Ok(())
            }
            Some(cb) => {
                let code =
                    unsafe { cb(self.user, points_m.as_ptr().cast::<f64>(), points_m.len(), clearance_m.as_mut_ptr()) };
                if code == 0 { Ok(()) } else { Err(QueryFailed { code }) }
            }
        }
    }
}

/// A controller for `model` (copied) with `config` (NULL: defaults).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_new(
    model: *const rg_model,
    config: *const rg_config,
    out: *mut *mut rg_controller,
) -> rg_status {
    guarded(|| {
        let m = model_for_new(model, out)?;
        let cfg = config_or_default(config)?;
        let inner = match &m.inner {
            ModelAny::D6(r, _) => ByDof::D6(Box::new(Controller::new(r.clone(), cfg)?)),
            ModelAny::D7(r, _) => ByDof::D7(Box::new(Controller::new(r.clone(), cfg)?)),
        };
        let c = rg_controller {
            inner,
            callback: None,
            user: core::ptr::null_mut(),
            error: LastError::new(),
            poisoned: false,
        };
        put_handle(c, out);
        Ok(())
    })
}

/// Frees a controller (NULL: nothing).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_free(controller: *mut rg_controller) {
    free_handle(controller)
}

/// The message of the last failed call on this controller ("" after a success). Valid until
/// the next call on the handle. Never NULL for a non-NULL handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_last_error(controller: *const rg_controller) -> *const c_char {
    last_error_of(controller, c"controller is NULL")
}

/// Number of actuated joints of the controller's model.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_dof(controller: *mut rg_controller, dof: *mut usize) -> rg_status {
    dof_out(controller, dof, rg_controller::dof)
}

/// Replaces the tunable parameters at run time (α_max, gains, d_min/d_max, …); the stream
/// parameters and the waypoint spacing must stay those the controller was made with.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_config(
    controller: *mut rg_controller,
    config: *const rg_config,
) -> rg_status {
    with_handle(controller, |c| {
        let cfg = ref_in!(config, "config").to_rust()?;
        by_dof!(c.inner, ctl => ctl.set_config(cfg)?);
        Ok(())
    })
}

/// The current parameters.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_get_config(controller: *mut rg_controller, config: *mut rg_config) -> rg_status {
    with_handle(controller, |c| {
        let out = ref_out!(config, "config");
        *out = by_dof!(c.inner, ctl => rg_config::from_config(ctl.config()));
        Ok(())
    })
}

/// Names the base frame (for example "panda_link0"), so targets can name it.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_base_frame_name(
    controller: *mut rg_controller,
    name: *const c_char,
) -> rg_status {
    with_handle(controller, |c| {
        let name = str_in!(name, "name");
        by_dof!(c.inner, ctl => ctl.set_base_frame_name(name));
        Ok(())
    })
}

/// Registers a frame targets may be expressed in, by its pose in the base frame
/// (`base_T_frame`), its position within 10 m of the base frame's origin (`MAX_POSITION_M`) and
/// its quaternion of norm 1 ± 1e-3. Call at initialisation (it allocates). Writes the frame's id.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_add_frame(
    controller: *mut rg_controller,
    name: *const c_char,
    base_T_frame_position_m: *const f64,
    base_T_frame_quat_xyzw: *const f64,
    frame_id: *mut usize,
) -> rg_status {
    with_handle(controller, |c| {
        let name = str_in!(name, "name");
        let p = array_in!(base_T_frame_position_m, 3, "base_T_frame_position_m");
        let q = array_in!(base_T_frame_quat_xyzw, 4, "base_T_frame_quat_xyzw");
        let out = ref_out!(frame_id, "frame_id");
        let t = Transform::from_position_quaternion(p, q)?;
        *out = by_dof!(c.inner, ctl => ctl.add_frame(name, t)?);
        Ok(())
    })
}

/// The id of a registered frame by name (`RG_ERR_UNKNOWN_FRAME` if none).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_frame_id(
    controller: *mut rg_controller,
    name: *const c_char,
    frame_id: *mut usize,
) -> rg_status {
    with_handle(controller, |c| {
        let name = str_in!(name, "name");
        let out = ref_out!(frame_id, "frame_id");
        let id: Option<FrameId> = by_dof!(c.inner, ctl => ctl.frame_id(name));
        *out = id.ok_or(Fail::msg(rg_status::RG_ERR_UNKNOWN_FRAME, "no frame of that name is registered"))?;
        Ok(())
    })
}

/// The desired tool pose for the grasp, `frame_T_goal`, perceived at `stamp_s` (controller
/// clock, finite and within ±1e10 s), in the frame of id `frame_id` (0 is the base frame), its
/// position within 10 m of that frame's origin. A rejected target leaves the last good one in
/// place. A convenience: the same as the target of an `rg_controller_step` (`has_target` 1), with
/// the same rules, applied at once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_target(
    controller: *mut rg_controller,
    stamp_s: f64,
    frame_id: usize,
    frame_T_goal_position_m: *const f64,
    frame_T_goal_quat_xyzw: *const f64,
) -> rg_status {
    on_handle!(
        controller,
        (p, q) = (
            array_in!(frame_T_goal_position_m, 3, "frame_T_goal_position_m"),
            array_in!(frame_T_goal_quat_xyzw, 4, "frame_T_goal_quat_xyzw")
        ),
        ctl => ctl.set_target_pose(stamp_s, frame_id, p, q)?
    )
}

/// Forgets the target, the path and the grasp latch (before the next object).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_clear_target(controller: *mut rg_controller) -> rg_status {
    on_handle!(controller, ctl => ctl.clear_target())
}

/// Reports the gripper's state (the pick phases' feedback: holding, or an empty closure).
/// Rejects NULL, a stamp beyond ±1e10 s or non-finite, a width that is non-finite or outside
/// [0, 10] m; on error nothing changes. Only the newest report counts (see `rg_gripper_state`
/// for what `moving` and `holding` must mean): report after every change, at least once per
/// planner period while a command is executing; a closure with no report that has stopped moving
/// within `gripper_timeout_s` of the grasp event counts as empty. A convenience: the same as the
/// gripper state of an `rg_controller_step` (`has_gripper_state` 1), applied at once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_gripper_state(
    controller: *mut rg_controller,
    state: *const rg_gripper_state,
) -> rg_status {
    on_handle!(controller, g = from_c::<GripperState, _>(ref_in!(state, "state"))?, ctl => ctl.set_gripper_state(&g)?)
}

/// Reports the external force on the tool (the pick's compliant closure: once in contact
/// while closing, the tool yields to it; see `pick_closing_compliance_m_s_per_n`). Rejects
/// NULL, a stamp beyond ±1e10 s or non-finite, a component non-finite or beyond ±1e4 N; on
/// error nothing changes. Reports older than `external_force_timeout_s` (0.1 s by default) are
/// not used: report faster than 1 / `external_force_timeout_s` (10 Hz), best once per planner
/// period (60 Hz; franka_state_controller publishes `F_ext` at 30 Hz by default). The frame is
/// the base frame: see `rg_external_force`. A convenience: the same as the external force of an
/// `rg_controller_step` (`has_external_force` 1), applied at once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_external_force(
    controller: *mut rg_controller,
    force: *const rg_external_force,
) -> rg_status {
    on_handle!(controller, f = from_c::<ExternalForce, _>(ref_in!(force, "force"))?, ctl => ctl.set_external_force(&f)?)
}

/// External speed scale in [0, 1] (for example a person near the robot, §4.3). A convenience: the
/// same as the speed scale of an `rg_controller_step` (`has_speed_scale` 1), applied at once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_speed_scale(controller: *mut rg_controller, scale: f64) -> rg_status {
    on_handle!(controller, ctl => ctl.set_speed_scale(scale)?)
}

/// Commands a smooth stop until `rg_controller_resume`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_request_stop(controller: *mut rg_controller) -> rg_status {
    on_handle!(controller, ctl => ctl.request_stop())
}

/// Ends a stop requested by `rg_controller_request_stop`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_resume(controller: *mut rg_controller) -> rg_status {
    on_handle!(controller, ctl => ctl.resume())
}

/// Sets the clearance query asked about the tool and the waypoints of EE⁺ (NULL callback: no
/// obstacles). `user` is passed back unchanged. How often a cycle (`rg_controller_step`,
/// `rg_controller_update`) calls it: `rg_controller_step`'s documentation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_set_clearance_callback(
    controller: *mut rg_controller,
    callback: rg_clearance_fn,
    user: *mut c_void,
) -> rg_status {
    with_handle(controller, |c| {
        c.callback = callback;
        c.user = user;
        Ok(())
    })
}

/// One planner cycle's input, for `rg_controller_step`: the measured joints and time, and
/// whatever else arrived since the previous cycle, each part present when its `has_` byte is 1
/// (0: absent, the controller keeps its last value; any other byte is refused with
/// `RG_ERR_OUT_OF_RANGE` naming the field). Start from `rg_cycle_input_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct rg_cycle_input {
    /// sizeof(rg_cycle_input) as the caller was compiled with (`rg_cycle_input_init` sets it).
    pub struct_size: usize,
    /// Controller time (finite, within ±1e10 s, never decreasing).
    pub t_s: f64,
    /// The measured joint positions, `n_q` of them (the model's DoF).
    pub q_rad: *const f64,
    /// Length of `q_rad`.
    pub n_q: usize,
    /// The measured joint velocities, `n_qd` of them (the model's DoF), or NULL (not measured).
    pub qd_rad_s: *const f64,
    /// Length of `qd_rad_s` (unread when it is NULL).
    pub n_qd: usize,
    /// 1: a new target perception (the `target_` fields), as `rg_controller_set_target`.
    pub has_target: u8,
    /// The target's perception time (controller clock).
    pub target_stamp_s: f64,
    /// The frame of the target's pose, an id from `rg_controller_add_frame` (0: the base frame).
    pub target_frame_id: usize,
    /// The desired tool position for the grasp in the target's frame.
    pub target_frame_T_goal_position_m: [f64; 3],
    /// The desired tool orientation for the grasp in the target's frame, a unit quaternion.
    pub target_frame_T_goal_quat_xyzw: [f64; 4],
    /// 1: a new gripper report (`gripper_state`), as `rg_controller_set_gripper_state`.
    pub has_gripper_state: u8,
    /// The gripper report.
    pub gripper_state: rg_gripper_state,
    /// 1: a new external force report (`external_force`), as `rg_controller_set_external_force`.
    pub has_external_force: u8,
    /// The external force report.
    pub external_force: rg_external_force,
    /// 1: a new external speed scale (`speed_scale`), as `rg_controller_set_speed_scale`.
    pub has_speed_scale: u8,
    /// External speed scale in [0, 1].
    pub speed_scale: f64,
}

impl rg_cycle_input {
    /// The optional parts, converted (presence bytes and the gripper's booleans checked); the
    /// controller validates the values.
    fn news<const N: usize>(&self, measured: PlannerInput<N>) -> Result<PlannerInput<N>, Fail> {
        let target = if c_bool(self.has_target, "rg_cycle_input.has_target (0 or 1)")? {
            let frame_T_goal = Transform::from_position_quaternion(
                self.target_frame_T_goal_position_m,
                self.target_frame_T_goal_quat_xyzw,
            )?;
            Some(TargetInput { stamp_s: self.target_stamp_s, frame: self.target_frame_id, frame_T_goal })
        } else {
            None
        };
        let gripper = match c_bool(self.has_gripper_state, "rg_cycle_input.has_gripper_state (0 or 1)")? {
            true => Some(from_c(&self.gripper_state)?),
            false => None,
        };
        let external_force = match c_bool(self.has_external_force, "rg_cycle_input.has_external_force (0 or 1)")? {
            true => Some(from_c(&self.external_force)?),
            false => None,
        };
        let speed_scale =
            c_bool(self.has_speed_scale, "rg_cycle_input.has_speed_scale (0 or 1)")?.then_some(self.speed_scale);
        Ok(PlannerInput { target, gripper, external_force, speed_scale, ..measured })
    }
}

/// Writes an input with nothing present (no joints: set `t_s`, `q_rad`, `n_q` before a step),
/// `struct_size` set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_cycle_input_init(input: *mut rg_cycle_input) -> rg_status {
    guarded(|| {
        let out = ref_out!(input, "input");
        let zero_gripper = rg_gripper_state { stamp_s: 0.0, width_m: 0.0, moving: 0, holding: 0 };
        *out = rg_cycle_input {
            struct_size: core::mem::size_of::<rg_cycle_input>(),
            t_s: 0.0,
            q_rad: core::ptr::null(),
            n_q: 0,
            qd_rad_s: core::ptr::null(),
            n_qd: 0,
            has_target: 0,
            target_stamp_s: 0.0,
            target_frame_id: 0,
            target_frame_T_goal_position_m: [0.0; 3],
            target_frame_T_goal_quat_xyzw: [0.0, 0.0, 0.0, 1.0],
            has_gripper_state: 0,
            gripper_state: zero_gripper,
            has_external_force: 0,
            external_force: rg_external_force { stamp_s: 0.0, base_force_n: [0.0; 3] },
            has_speed_scale: 0,
            speed_scale: 1.0,
        };
        Ok(())
    })
}

/// THE per-cycle call: one planner cycle with everything that arrived since the previous one
/// (`rg_cycle_input`). Every part is validated before any is applied: the measured joints (as
/// `rg_controller_update`), then each present part by the rules of its setter
/// (`rg_controller_set_target`, `_set_gripper_state`, `_set_external_force`, `_set_speed_scale`);
/// a refused input (NULL, a `struct_size` that is not this library's sizeof(rg_cycle_input):
/// `RG_ERR_INCOMPATIBLE_STRUCT`, a presence byte other than 0/1, NaN/Inf, a wrong length, an
/// unknown frame, a value out of range) changes no state and leaves `*output` unwritten. On
/// success the present parts are applied, then the cycle runs on them and writes `*output`. The
/// clearance callback is called as documented here: with `law` `RG_LAW_OURS`, exactly once in a
/// cycle that tracks a target (at most 256 points: the tool, then the waypoints of EE⁺ up to
/// `d_max_m` plus one `waypoint_spacing_m` ahead), not at all in a rejected cycle, without a
/// target, with a stale target (older than `target_timeout_s` while the motion needs it) or a
/// stop requested; with `RG_LAW_PIJ` and `RG_LAW_VS` (no obstacle regulation) never.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_step(
    controller: *mut rg_controller,
    input: *const rg_cycle_input,
    output: *mut rg_planner_output,
) -> rg_status {
    fn run<const N: usize>(
        ctl: &mut Controller<N>,
        query: &mut CallbackQuery,
        input: &rg_cycle_input,
        q: &[f64],
        qd: Option<&[f64]>,
    ) -> Result<rg_planner_output, Fail> {
        let input = input.news(measured::<N>(input.t_s, q, qd)?)?;
        cycle(ctl, query, &input)
    }
    with_handle(controller, |c| {
        let i = ref_in!(input, "input");
        if i.struct_size != core::mem::size_of::<rg_cycle_input>() {
            return Err(Fail::msg(
                rg_status::RG_ERR_INCOMPATIBLE_STRUCT,
                "rg_cycle_input.struct_size differs from this library's sizeof(rg_cycle_input): call rg_cycle_input_init",
            ));
        }
        let (q, qd) = joints_in!(c.dof(), (i.q_rad, i.n_q, "q_rad"), optional(i.qd_rad_s, i.n_qd, "qd_rad_s"));
        let out = ref_out!(output, "output");
        let mut query = CallbackQuery { callback: c.callback, user: c.user };
        let result = by_dof!(c.inner, ctl => run(ctl, &mut query, i, q, qd)?);
        *out = result;
        Ok(())
    })
}

/// One planner cycle with the measured joints only: the same as `rg_controller_step` with
/// nothing else present (a convenience; targets and reports then come through the setters). At
/// controller time `t_s` (finite, within ±1e10 s, never decreasing) with the measured joint
/// positions `q_rad[0..n_q]` and, optionally (NULL), velocities `qd_rad_s[0..n_qd]`. Each
/// position must lie within its joint's range widened by 0.1 rad (or m; `Q_RANGE_TOLERANCE`: a
/// robot braking at its limit is measured slightly beyond it), within ±1000 rad for a continuous
/// joint; each velocity within 2 × its joint's velocity limit (`MEASURED_VELOCITY_FACTOR`); else
/// `RG_ERR_OUT_OF_RANGE`. Writes `*output` only on success; a rejected cycle changes no state.
/// The clearance callback: as `rg_controller_step`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_update(
    controller: *mut rg_controller,
    t_s: f64,
    q_rad: *const f64,
    n_q: usize,
    qd_rad_s: *const f64,
    n_qd: usize,
    output: *mut rg_planner_output,
) -> rg_status {
    fn run<const N: usize>(
        ctl: &mut Controller<N>,
        query: &mut CallbackQuery,
        t_s: f64,
        q: &[f64],
        qd: Option<&[f64]>,
    ) -> Result<rg_planner_output, Fail> {
        cycle(ctl, query, &measured::<N>(t_s, q, qd)?)
    }
    with_handle(controller, |c| {
        let (q, qd) = joints_in!(c.dof(), (q_rad, n_q, "q_rad"), optional(qd_rad_s, n_qd, "qd_rad_s"));
        let out = ref_out!(output, "output");
        let mut query = CallbackQuery { callback: c.callback, user: c.user };
        let result = by_dof!(c.inner, ctl => run(ctl, &mut query, t_s, q, qd)?);
        *out = result;
        Ok(())
    })
}

fn measured<const N: usize>(t_s: f64, q: &[f64], qd: Option<&[f64]>) -> Result<PlannerInput<N>, Fail> {
    Ok(PlannerInput::measured(t_s, fixed(q, "q_rad")?, fixed_opt(qd, "qd_rad_s")?))
}

fn cycle<const N: usize>(
    ctl: &mut Controller<N>,
    query: &mut CallbackQuery,
    input: &PlannerInput<N>,
) -> Result<rg_planner_output, Fail> {
    let mut out = PlannerOutput::<N>::default();
    ctl.update(input, query, &mut out)?;
    Ok(out.to_c())
}

/// Copies EE⁺ (from the current waypoint to the goal) as xyz triples into
/// `points_xyz_m[0..3·capacity]` and writes the number of points to `*n_points`. If
/// `capacity` is too small, nothing is copied, `*n_points` is the number needed and the
/// status is `RG_ERR_BUFFER_TOO_SMALL`; a capacity no buffer can have (3·capacity doubles
/// beyond the address space) is `RG_ERR_OUT_OF_RANGE`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_path_plus(
    controller: *mut rg_controller,
    points_xyz_m: *mut f64,
    capacity: usize,
    n_points: *mut usize,
) -> rg_status {
    copy_path(controller, points_xyz_m, capacity, n_points, true)
}

/// Copies EE⁻ (executed waypoints, oldest first, bounded history), as `rg_controller_path_plus`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_controller_path_minus(
    controller: *mut rg_controller,
    points_xyz_m: *mut f64,
    capacity: usize,
    n_points: *mut usize,
) -> rg_status {
    copy_path(controller, points_xyz_m, capacity, n_points, false)
}

fn copy_path(
    controller: *mut rg_controller,
    points: *mut f64,
    capacity: usize,
    n: *mut usize,
    plus: bool,
) -> rg_status {
    with_handle(controller, |c| {
        let count = ref_out!(n, "n_points");
        let needed = by_dof!(c.inner, ctl => if plus { ctl.path_plus().len() } else { ctl.path_minus().count() });
        if needed > capacity {
            *count = needed;
            return Err(Fail::msg(rg_status::RG_ERR_BUFFER_TOO_SMALL, "capacity is smaller than the path"));
        }
        let mut k = 0;
        if needed == 0 {
            // Nothing to copy: a size query with (NULL, 0) is fine.
            *count = 0;
            return Ok(());
        }
        // The caller's capacity meets a multiplication here: checked, never wrapped (a wrapped
        // length would be a slice shorter than the path, i.e. a panic inside the guard).
        let len = capacity.checked_mul(3).ok_or(Error::OutOfRange {
            what: "capacity (points of 3 doubles: 3 × capacity overflows size_t)",
            value: capacity as f64,
        })?;
        let buf = slice_out!(points, len, "points_xyz_m");
        by_dof!(c.inner, ctl => {
            let mut put = |p: &nalgebra::Vector3<f64>| {
                buf[3 * k..3 * k + 3].copy_from_slice(p.as_slice());
                k += 1;
            };
            if plus { ctl.path_plus().for_each(|p| put(&p)) } else { ctl.path_minus().for_each(&mut put) }
        });
        *count = k;
        Ok(())
    })
}
