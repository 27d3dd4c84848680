//! Runs planner cycles in a loop (for profilers: `valgrind --tool=callgrind`).
use reactive_grasp::controller::{BASE_FRAME, Controller, ControllerConfig, PlannerInput, PlannerOutput};
use reactive_grasp::model::{PANDA_Q_READY_RAD, panda};
use reactive_grasp::regulation::NoObstacles;

fn main() {
    let mut controller = Controller::new(panda(), ControllerConfig::default()).unwrap();
    let mut out = PlannerOutput::<7>::default();
    let mut q = PANDA_Q_READY_RAD;
    let mut t = 0.0;
    for _ in 0..2000 {
        controller.set_target_pose(t, BASE_FRAME, [0.55, -0.3 + 0.05 * t, 0.1], [1.0, 0.0, 0.0, 0.0]).unwrap();
        controller.update(&PlannerInput::measured(t, q, None), &mut NoObstacles, &mut out).unwrap();
        for i in 0..7 {
            q[i] += out.qd_setpoint_rad_s[i] / 60.0;
        }
        t += 1.0 / 60.0;
    }
    println!("{:?}", out.phase);
}
