//! The grasp of a symmetric object: which of its equivalent grasp poses the tool goes to.
//!
//! An object symmetric about the grasp's approach axis (the tool z) of order `n` (a cube
//! grasped from above: 4) has `n` equivalent grasp poses, `R·Rz(2πk/n)`. A detector reports
//! one of them by a fixed rule (e.g. the yaw nearest 0), so for an object that turns (carried
//! on a curve) the reported pose folds by `2π/n` whenever the rule's boundary is crossed, and
//! a controller that follows it turns the hand by 90° back and forth. The choice here keeps the
//! equivalent nearest the current estimate (the grasp follows the object continuously through
//! any turn, whatever the detector's folding); only while a new choice is harmless (before the
//! descent) it moves to the equivalent nearest the tool, and then only when that one is nearer
//! than the kept one by more than a hysteresis (no switching back and forth between two
//! equally near ones). The first perception takes the equivalent nearest the tool.
//!
//! Of an object that moves (a belt), the reference the choice is measured against is not the
//! tool but the tool turned about the approach axis so that its fingers close across the
//! object's motion ([`across_motion_reference`]): what the estimate gets wrong along the
//! motion (its lag, a belt that stops or restarts while the hand hides the object) then moves
//! the object along the open fingers instead of into one. An open parallel gripper has its
//! whole clearance, `(opening − object width)/2`, along its closing axis; along the motion,
//! with the closing axis at the angle `β` to it, an error `e` takes `e·|cos β|` of it, and of
//! the `order` equivalents one has `|cos β| ≤ sin(π/order)` (the cube's: `≤ sin 45°`, the
//! nearest-the-tool one can have 1).

use core::f64::consts::PI;

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::orientation::log_so3;

/// The geodesic angle between two rotations.
fn angle_rad(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    log_so3(&(a.transpose() * b)).norm()
}

/// The equivalent `base_R_goal·Rz(2πk/order)` nearest `reference` and its angle to it
/// (`order` ≤ 1: the pose itself).
pub fn nearest_equivalent(base_R_goal: &Matrix3<f64>, order: usize, reference: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let mut best = (*base_R_goal, angle_rad(base_R_goal, reference));
    for k in 1..order.max(1) {
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), 2.0 * PI * k as f64 / order as f64);
        let r = base_R_goal * turn.matrix();
        let d = angle_rad(&r, reference);
        if d < best.1 {
            best = (r, d);
        }
    }
    best
}

/// The grasp orientation to use for a perceived `base_R_goal` of an object of symmetry
/// `order`: the equivalent nearest `kept` (the current estimate's; `None` for the first
/// perception: nearest `base_R_tool`), or, if `may_switch`, the one nearest `base_R_tool`
/// when it is nearer the tool than that by more than `hysteresis_rad`.
pub fn choose_grasp_rotation(
    base_R_goal: &Matrix3<f64>,
    order: usize,
    kept: Option<&Matrix3<f64>>,
    base_R_tool: &Matrix3<f64>,
    hysteresis_rad: f64,
    may_switch: bool,
) -> Matrix3<f64> {
    let (to_tool, tool_angle) = nearest_equivalent(base_R_goal, order, base_R_tool);
    let Some(kept) = kept else { return to_tool };
    let (continued, _) = nearest_equivalent(base_R_goal, order, kept);
    if may_switch && tool_angle + hysteresis_rad < angle_rad(&continued, base_R_tool) { to_tool } else { continued }
}

/// The reference rotation for an object moving at `velocity_m_s` (base frame): `base_R_goal`'s
/// approach axis `z`, its closing axis (the y axis) across the velocity's part across `z`,
/// of the two such the one whose closing axis is nearer `base_R_near`'s (the grasp kept, or
/// the tool). `None` when that part of the velocity is under `min_speed_m_s` (no direction).
pub fn across_motion_reference(
    base_R_goal: &Matrix3<f64>,
    base_R_near: &Matrix3<f64>,
    velocity_m_s: &Vector3<f64>,
    min_speed_m_s: f64,
) -> Option<Matrix3<f64>> {
    let z = base_R_goal.column(2).into_owned();
    let u = velocity_m_s - z * z.dot(velocity_m_s);
    if u.norm() < min_speed_m_s || u.norm() == 0.0 {
        return None;
    }
    let mut y = z.cross(&u).normalize();
    if y.dot(&base_R_near.column(1)) < 0.0 {
        y = -y;
    }
    Some(Matrix3::from_columns(&[y.cross(&z), y, z]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn top_grasp(yaw: f64) -> Matrix3<f64> {
        *(Rotation3::from_axis_angle(&Vector3::z_axis(), yaw) * Rotation3::from_axis_angle(&Vector3::x_axis(), PI))
            .matrix()
    }

    /// The detector's rule: the cube's yaw folded into [−45°, 45°).
    fn folded(yaw: f64) -> f64 {
        let q = 0.5 * PI;
        yaw - q * (yaw / q).round()
    }

    /// A cube turning through two full turns, reported folded: the choice follows the true
    /// yaw continuously (never a step beyond the turn between perceptions), and it is one of
    /// the reported pose's equivalents.
    #[test]
    fn a_turning_cube_is_followed_through_the_folds() {
        let tool = top_grasp(0.3);
        let mut kept: Option<Matrix3<f64>> = None;
        let step = 0.02;
        for k in 0..((4.0 * PI / step) as usize) {
            let yaw = 0.3 + k as f64 * step;
            let reported = top_grasp(folded(yaw));
            let r = choose_grasp_rotation(&reported, 4, kept.as_ref(), &tool, 0.3, false);
            assert!(angle_rad(&r, &top_grasp(yaw)) < 1e-9, "k {k}: {}", angle_rad(&r, &top_grasp(yaw)));
            let (_, d) = nearest_equivalent(&reported, 4, &r);
            assert!(d < 1e-9);
            kept = Some(r);
        }
    }

    /// Before the descent the choice moves to the equivalent nearest the tool, only when it is
    /// nearer by more than the hysteresis; the first perception takes the one nearest the tool.
    #[test]
    fn the_tool_nearest_equivalent_wins_only_beyond_the_hysteresis() {
        let tool = top_grasp(0.0);
        let first = choose_grasp_rotation(&top_grasp(1.4), 4, None, &tool, 0.3, true);
        assert!(angle_rad(&first, &top_grasp(1.4 - 0.5 * PI)) < 1e-9);
        // Kept at 50°: the equivalent at −40° is nearer the tool, by 10° < the hysteresis.
        let kept = top_grasp(50f64.to_radians());
        let r = choose_grasp_rotation(&top_grasp(50f64.to_radians()), 4, Some(&kept), &tool, 0.3, true);
        assert!(angle_rad(&r, &kept) < 1e-9);
        // Kept at 70°: the one at −20° is nearer by 50° > the hysteresis; not while descending.
        let kept = top_grasp(70f64.to_radians());
        let r = choose_grasp_rotation(&top_grasp(70f64.to_radians()), 4, Some(&kept), &tool, 0.3, true);
        assert!(angle_rad(&r, &top_grasp(-20f64.to_radians())) < 1e-9);
        let r = choose_grasp_rotation(&top_grasp(70f64.to_radians()), 4, Some(&kept), &tool, 0.3, false);
        assert!(angle_rad(&r, &kept) < 1e-9);
        // Order 1: the pose as perceived.
        let r = choose_grasp_rotation(&top_grasp(2.0), 1, Some(&tool), &tool, 0.3, true);
        assert!(angle_rad(&r, &top_grasp(2.0)) < 1e-12);
    }

    /// The across-motion reference is a rotation with the goal's approach axis and its closing
    /// axis across the motion; of a cube's four equivalents the one nearest it closes at
    /// `|cos β| ≤ sin 45°` to the motion, the least of the four, for any yaw and direction.
    #[test]
    fn the_reference_closes_across_the_motion_and_its_nearest_equivalent_at_most_45_degrees_off() {
        for i in 0..72 {
            let yaw = -PI + i as f64 * (2.0 * PI / 72.0) + 0.01;
            let goal = top_grasp(yaw);
            for j in 0..16 {
                let heading = j as f64 * (2.0 * PI / 16.0);
                let v = Vector3::new(heading.cos(), heading.sin(), 0.3) * 0.1;
                let tool = top_grasp(0.2 * j as f64);
                let r = across_motion_reference(&goal, &tool, &v, 0.025).unwrap();
                assert!(
                    (r.transpose() * r - Matrix3::identity()).norm() < 1e-12 && (r.determinant() - 1.0).abs() < 1e-12
                );
                assert!((r.column(2) - goal.column(2)).norm() < 1e-12);
                let u = Vector3::new(heading.cos(), heading.sin(), 0.0);
                assert!(r.column(1).dot(&u).abs() < 1e-12);
                assert!(r.column(1).dot(&tool.column(1)) >= 0.0);
                let (best, _) = nearest_equivalent(&goal, 4, &r);
                let cos_best = best.column(1).dot(&u).abs();
                assert!(cos_best <= (0.25 * PI).sin() + 1e-12, "yaw {yaw} heading {heading}: {cos_best}");
                for k in 0..4 {
                    let e = goal * Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5 * PI * k as f64).matrix();
                    assert!(cos_best <= e.column(1).dot(&u).abs() + 1e-12);
                }
            }
        }
        // Slower across the approach axis than the threshold (here: along it only): no direction.
        let goal = top_grasp(0.0);
        assert!(across_motion_reference(&goal, &goal, &Vector3::new(0.02, 0.0, -0.5), 0.025).is_none());
        assert!(across_motion_reference(&goal, &goal, &Vector3::zeros(), 0.0).is_none());
    }
}
