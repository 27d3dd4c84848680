//! The real-time path allocates nothing, locks nothing, logs nothing.
//!
//! A counting global allocator records every allocation made on the test's own thread
//! while armed; the planner step and the interpolator sample must make none after
//! construction. A source scan proves the absence of locks, logging and I/O in the
//! modules the 1 kHz loop runs.

#[path = "support/pick_world.rs"]
#[allow(dead_code)]
mod pick_world;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::interpolation::{Interpolator, InterpolatorConfig};
use reactive_grasp::kinematics::{KinematicsData, forward_kinematics};
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::regulation::{ClearanceQuery, QueryFailed};

struct Counting;

// Both the switch and the count are per thread: the tests of this file run in parallel, and a
// shared counter would add another test's allocations to this one's (a flaky failure seen in CI).
thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts one allocation on this thread if it is armed (`try_with`: the thread-locals may be
/// gone while a thread exits).
fn record_allocation() {
    if ARMED.try_with(|a| a.get()).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record_allocation();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record_allocation();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count_allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|n| n.get());
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    ALLOCATIONS.with(|n| n.get()) - before
}

/// An obstacle sphere 0.25 m ahead: the regulation runs its full path every cycle.
struct Sphere;
impl ClearanceQuery for Sphere {
    fn clearance(&mut self, points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed> {
        for (p, c) in points_m.iter().zip(clearance_m.iter_mut()) {
            let d = ((p[0] - 0.5).powi(2) + (p[1] + 0.1).powi(2) + (p[2] - 0.3).powi(2)).sqrt();
            *c = (d - 0.05).max(0.0);
        }
        Ok(())
    }
}

#[test]
fn counting_allocator_sees_allocations() {
    let n = count_allocations(|| {
        let v: Vec<u8> = Vec::with_capacity(16);
        std::hint::black_box(v);
    });
    assert_eq!(n, 1);
}

#[test]
fn planner_step_interpolator_sample_and_kinematics_do_not_allocate() {
    let model = panda();
    let mut controller = Controller::new(model.clone(), ControllerConfig::default()).unwrap();
    let mut interp = Interpolator::new(InterpolatorConfig::default(), &model.limits, &PANDA_Q_READY_RAD).unwrap();
    let mut kin = KinematicsData::<7>::new();
    let mut out = PlannerOutput::<7>::default();
    let mut q = PANDA_Q_READY_RAD;
    let mut qd = [0.0; 7];
    let mut sphere = Sphere;
    // Warm up: the first cycles create the line.
    let mut t = 0.0;
    let mut step = |t: f64,
                    q: &mut [f64; 7],
                    qd: &mut [f64; 7],
                    controller: &mut Controller<7>,
                    interp: &mut Interpolator<7>,
                    out: &mut PlannerOutput<7>| {
        let y = 0.1 * t;
        controller.set_target_pose(t, BASE_FRAME, [0.55, -0.3 + y, 0.1], [1.0, 0.0, 0.0, 0.0]).unwrap();
        controller.update(&PlannerInput::measured(t, *q, Some(*qd)), &mut sphere, out).unwrap();
        interp.set_setpoint(&out.qd_setpoint_rad_s, Some(q)).unwrap();
        for _ in 0..17 {
            interp.sample(qd);
            for i in 0..7 {
                q[i] += qd[i] * 1e-3;
            }
        }
    };
    for _ in 0..30 {
        step(t, &mut q, &mut qd, &mut controller, &mut interp, &mut out);
        t += 1.0 / 60.0;
    }
    let n = count_allocations(|| {
        for _ in 0..300 {
            step(t, &mut q, &mut qd, &mut controller, &mut interp, &mut out);
            forward_kinematics(&model, &q, &mut kin);
            t += 1.0 / 60.0;
        }
    });
    assert_eq!(n, 0, "the planner/interpolator loop allocated {n} times");
    // Stop, stale and ramp-down paths too.
    let n = count_allocations(|| {
        interp.request_stop();
        for _ in 0..500 {
            interp.sample(&mut qd);
        }
        controller.request_stop();
        controller.update(&PlannerInput::measured(t + 10.0, q, None), &mut sphere, &mut out).unwrap();
    });
    assert_eq!(n, 0);
}

/// The pick phases allocate nothing either: a whole pick with an empty first
/// closure (approach, descent, closure, retreat, a second attempt, lift, done), gripper
/// reports included.
#[test]
fn the_pick_phases_do_not_allocate() {
    use reactive_grasp::controller::Phase;
    let mut w = pick_world::PickWorld::new(ControllerConfig::default(), 2.0 / 60.0);
    w.present = false;
    let mut out = PlannerOutput::<7>::default();
    let mut seen = [false; 10];
    let n = count_allocations(|| {
        for _ in 0..3000 {
            w.step(&mut out);
            seen[out.phase as usize] = true;
            if out.phase == Phase::Retreating {
                w.present = true;
            }
            if out.phase == Phase::Done {
                break;
            }
        }
    });
    assert_eq!(n, 0, "the pick allocated {n} times");
    for p in [Phase::Approaching, Phase::Descending, Phase::Closing, Phase::Retreating, Phase::Lifting, Phase::Done] {
        assert!(seen[p as usize], "{p:?} not reached");
    }
}

/// The modules the 1 kHz loop and the planner run contain no lock, no logging, no I/O.
#[test]
fn real_time_modules_have_no_locks_logging_or_io() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
    let forbidden = [
        "Mutex",
        "RwLock",
        "Condvar",
        "println!",
        "eprintln!",
        "print!",
        "dbg!",
        "log::",
        "std::io",
        "std::fs",
        "thread::sleep",
        "std::time::Instant",
    ];
    for module in [
        "interpolation.rs",
        "limits.rs",
        "controller.rs",
        "law.rs",
        "trace.rs",
        "line.rs",
        "advance.rs",
        "estimate.rs",
        "regulation.rs",
        "orientation.rs",
        "pick.rs",
        "goal.rs",
        "cycle.rs",
        "gripper.rs",
        "strategy.rs",
        "tracker.rs",
        "baseline.rs",
        "kinematics.rs",
        "spatial.rs",
    ] {
        let text = std::fs::read_to_string(format!("{dir}/{module}")).unwrap();
        // Only the production part: stop at the unit tests.
        let code = text.split("#[cfg(test)]").next().unwrap();
        for f in forbidden {
            assert!(!code.contains(f), "{module} contains `{f}`");
        }
    }
}

/// The one-call cycle with every optional input (target, gripper report, external force,
/// speed scale) allocates nothing either.
#[test]
fn a_cycle_carrying_every_optional_input_does_not_allocate() {
    use reactive_grasp::controller::TargetInput;
    use reactive_grasp::pick::{ExternalForce, GripperState};
    use reactive_grasp::spatial::Transform;
    let mut controller = Controller::new(panda(), ControllerConfig::default()).unwrap();
    let mut out = PlannerOutput::<7>::default();
    let mut sphere = Sphere;
    let mut cycle = |t: f64, controller: &mut Controller<7>, out: &mut PlannerOutput<7>| {
        let pose = Transform::from_position_quaternion([0.55, -0.3 + 0.1 * t, 0.1], [1.0, 0.0, 0.0, 0.0]).unwrap();
        let input = PlannerInput {
            target: Some(TargetInput { stamp_s: t, frame: BASE_FRAME, frame_T_goal: pose }),
            gripper: Some(GripperState { stamp_s: t, width_m: 0.08, moving: false, holding: false }),
            external_force: Some(ExternalForce { stamp_s: t, base_force_n: [0.0, 0.0, -1.0].into() }),
            speed_scale: Some(0.5),
            ..PlannerInput::measured(t, PANDA_Q_READY_RAD, Some([0.0; 7]))
        };
        controller.update(&input, &mut sphere, out).unwrap();
    };
    for k in 0..30 {
        cycle(k as f64 / 60.0, &mut controller, &mut out);
    }
    let n = count_allocations(|| {
        for k in 30..330 {
            cycle(k as f64 / 60.0, &mut controller, &mut out);
        }
    });
    assert_eq!(n, 0, "the one-call cycle allocated {n} times");
    assert_eq!(controller.pick().gripper_state().map(|g| g.width_m), Some(0.08));
}
