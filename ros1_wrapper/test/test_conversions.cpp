// Messages into the base frame (conversions.h) against closed forms: a camera frame rotated 90°
// about z and shifted by (1, 2, 3) in tf2, targets / clouds / points expressed in it; a force
// sensor frame rotated about two axes, its forces rotated (not shifted) and sign-corrected; the tf
// fallback within and beyond tf_tolerance; the refusals (non-finite, non-unit, no frame).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/time.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_ros/buffer.h>

#include "reactive_grasp_ros/conversions.h"

using namespace reactive_grasp_ros;

namespace {

const double kS = std::sqrt(0.5);  // sin 45° = cos 45°

geometry_msgs::TransformStamped base_T_camera(double stamp_s) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = "base";
  t.header.stamp = ros::Time(stamp_s);
  t.child_frame_id = "camera";
  t.transform.translation.x = 1.0;
  t.transform.translation.y = 2.0;
  t.transform.translation.z = 3.0;
  t.transform.rotation.z = kS;  // 90° about z: camera x = base y, camera y = -base x
  t.transform.rotation.w = kS;
  return t;
}

struct Frames {
  tf2_ros::Buffer buffer{ros::Duration(100.0)};
  Frames() {
    buffer.setUsingDedicatedThread(true);  // as with a TransformListener: lookups may wait (timeout)
    buffer.setTransform(base_T_camera(10.0), "test");
    buffer.setTransform(base_T_camera(11.0), "test");
    geometry_msgs::TransformStamped fixed = base_T_camera(0.0);
    fixed.child_frame_id = "fixed";
    buffer.setTransform(fixed, "test", /*is_static=*/true);
  }
};

geometry_msgs::PoseStamped pose_in(const std::string& frame, double stamp_s) {
  geometry_msgs::PoseStamped m;
  m.header.frame_id = frame;
  m.header.stamp = ros::Time(stamp_s);
  m.pose.position.x = 0.1;
  m.pose.position.y = 0.2;
  m.pose.position.z = 0.3;
  m.pose.orientation.w = 1.0;
  return m;
}

}  // namespace

TEST(FrameResolver, TransformsAtTheStampAndFallsBackWithinTheTolerance) {
  Frames f;
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  tf2::Transform t;
  std::string error;
  ASSERT_TRUE(frames.lookup("camera", ros::Time(10.5), &t, &error)) << error;
  EXPECT_NEAR(t.getOrigin().y(), 2.0, 1e-12);
  EXPECT_TRUE(frames.lookup("base", ros::Time(10.5), &t, &error));
  EXPECT_EQ(t.getOrigin().length(), 0.0) << "the base frame is the identity";
  // 0.3 s after the newest transform: within tf_tolerance, the newest is used.
  EXPECT_TRUE(frames.lookup("camera", ros::Time(11.3), &t, &error)) << error;
  // 1 s after it: refused, and the message says by how much.
  EXPECT_FALSE(frames.lookup("camera", ros::Time(12.0), &t, &error));
  EXPECT_NE(error.find("tf_tolerance"), std::string::npos) << error;
  EXPECT_NE(error.find("1.000000 s away"), std::string::npos) << error;
  // A larger tolerance accepts it: the parameter is what decides.
  const FrameResolver lenient(f.buffer, "base", 0.0, 2.0);
  EXPECT_TRUE(lenient.lookup("camera", ros::Time(12.0), &t, &error)) << error;
  // Static frames at any stamp; unknown and empty frames refused by name.
  EXPECT_TRUE(frames.lookup("fixed", ros::Time(500.0), &t, &error)) << error;
  EXPECT_FALSE(frames.lookup("nowhere", ros::Time(10.5), &t, &error));
  EXPECT_NE(error.find("nowhere"), std::string::npos) << error;
  EXPECT_FALSE(frames.lookup("", ros::Time(10.5), &t, &error));
  EXPECT_NE(error.find("frame_id is empty"), std::string::npos) << error;
}

TEST(TargetInBase, AnyFrameIntoTheBaseFrame) {
  Frames f;
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  const TargetInBase r = target_in_base(pose_in("camera", 10.5), frames, ros::Time(20.0));
  ASSERT_TRUE(r.ok) << r.error;
  // base_p = (1, 2, 3) + Rz(90°) (0.1, 0.2, 0.3) = (1 - 0.2, 2 + 0.1, 3 + 0.3).
  EXPECT_NEAR(r.base_T_goal.position_m[0], 0.8, 1e-12);
  EXPECT_NEAR(r.base_T_goal.position_m[1], 2.1, 1e-12);
  EXPECT_NEAR(r.base_T_goal.position_m[2], 3.3, 1e-12);
  EXPECT_NEAR(r.base_T_goal.quat_xyzw[2], kS, 1e-12);
  EXPECT_NEAR(r.base_T_goal.quat_xyzw[3], kS, 1e-12);
  EXPECT_EQ(r.stamp, ros::Time(10.5));
  // A zero stamp or one from the future means "now".
  EXPECT_EQ(target_in_base(pose_in("base", 0.0), frames, ros::Time(20.0)).stamp, ros::Time(20.0));
  EXPECT_EQ(target_in_base(pose_in("base", 25.0), frames, ros::Time(20.0)).stamp, ros::Time(20.0));
}

TEST(TargetInBase, BadPosesAreRefusedWithTheReason) {
  Frames f;
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  geometry_msgs::PoseStamped m = pose_in("base", 10.5);
  m.pose.position.y = std::numeric_limits<double>::quiet_NaN();
  TargetInBase r = target_in_base(m, frames, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "position is not finite");
  m = pose_in("base", 10.5);
  m.pose.orientation.w = 2.0;
  r = target_in_base(m, frames, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("norm 2"), std::string::npos) << r.error;
  r = target_in_base(pose_in("", 10.5), frames, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("frame_id is empty"), std::string::npos) << r.error;
  r = target_in_base(pose_in("nowhere", 10.5), frames, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("no transform base <- nowhere"), std::string::npos) << r.error;
}

TEST(CloudInBase, PointsAndSensorOriginInTheBaseFrame) {
  Frames f;
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  sensor_msgs::PointCloud2 cloud;
  cloud.header.frame_id = "camera";
  cloud.header.stamp = ros::Time(10.5);
  sensor_msgs::PointCloud2Modifier mod(cloud);
  mod.setPointCloud2FieldsByString(1, "xyz");
  mod.resize(2);
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  *x = 1.0f, *y = 0.0f, *z = 0.0f;
  ++x, ++y, ++z;
  *x = 0.0f, *y = 1.0f, *z = 0.5f;
  const CloudInBase r = cloud_in_base(cloud, frames);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.points_xyz_m.size(), 6u);
  const float expected[6] = {1.0f, 3.0f, 3.0f, 0.0f, 2.0f, 3.5f};  // (1,2,3) + Rz(90°) p
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.points_xyz_m[i], expected[i], 1e-6) << i;
  EXPECT_NEAR(r.sensor_origin_m[0], 1.0, 1e-12);
  EXPECT_NEAR(r.sensor_origin_m[1], 2.0, 1e-12);
  EXPECT_NEAR(r.sensor_origin_m[2], 3.0, 1e-12);

  sensor_msgs::PointCloud2 rgb;
  rgb.header = cloud.header;
  sensor_msgs::PointCloud2Modifier(rgb).setPointCloud2FieldsByString(1, "rgb");
  const CloudInBase bad = cloud_in_base(rgb, frames);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("without float x/y/z"), std::string::npos) << bad.error;
}

TEST(PointInBase, EmptyFrameIsTheBaseAndNonFinitePointsAreRefused) {
  Frames f;
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  geometry_msgs::PointStamped m;
  m.header.stamp = ros::Time(10.5);
  m.point.x = 0.5;
  std::array<double, 3> p{};
  std::string error;
  ASSERT_TRUE(point_in_base(m, frames, &p, &error)) << error;
  EXPECT_EQ(p[0], 0.5);
  m.header.frame_id = "camera";
  ASSERT_TRUE(point_in_base(m, frames, &p, &error)) << error;
  EXPECT_NEAR(p[0], 1.0, 1e-12);
  EXPECT_NEAR(p[1], 2.5, 1e-12);
  m.point.z = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(point_in_base(m, frames, &p, &error));
  EXPECT_EQ(error, "position is not finite");
}

namespace {

geometry_msgs::WrenchStamped wrench_in(const std::string& frame, double stamp_s, double fx, double fy, double fz) {
  geometry_msgs::WrenchStamped m;
  m.header.frame_id = frame;
  m.header.stamp = ros::Time(stamp_s);
  m.wrench.force.x = fx;
  m.wrench.force.y = fy;
  m.wrench.force.z = fz;
  m.wrench.torque.x = 7.0;  // never used: the core takes the force at the tool
  return m;
}

}  // namespace

TEST(ForceInBase, RotatedIntoTheBaseFrameNotShiftedAndSignCorrected) {
  Frames f;
  // A sensor frame at (1, 2, 3), rotated by q = Rz(90°) Rx(90°): tf2 composes the quaternion,
  // the expectation below is the hand-computed matrix.
  geometry_msgs::TransformStamped sensor = base_T_camera(10.0);
  sensor.child_frame_id = "sensor";
  const tf2::Quaternion q =
      tf2::Quaternion(tf2::Vector3(0, 0, 1), M_PI / 2) * tf2::Quaternion(tf2::Vector3(1, 0, 0), M_PI / 2);
  sensor.transform.rotation.x = q.x();
  sensor.transform.rotation.y = q.y();
  sensor.transform.rotation.z = q.z();
  sensor.transform.rotation.w = q.w();
  f.buffer.setTransform(sensor, "test");
  sensor.header.stamp = ros::Time(11.0);
  f.buffer.setTransform(sensor, "test");
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  // Rx(90°) (1, 2, 3) = (1, -3, 2); Rz(90°) (x, y, z) = (-y, x, z): (3, 1, 2). The translation
  // (1, 2, 3) does not apply to a force.
  ForceInBase r = force_in_base(wrench_in("sensor", 10.5, 1.0, 2.0, 3.0), frames, +1, ros::Time(20.0));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.base_force_n[0], 3.0, 1e-12);
  EXPECT_NEAR(r.base_force_n[1], 1.0, 1e-12);
  EXPECT_NEAR(r.base_force_n[2], 2.0, 1e-12);
  EXPECT_EQ(r.stamp, ros::Time(10.5));
  // franka_ros' convention (the force the robot exerts): negated.
  r = force_in_base(wrench_in("sensor", 10.5, 1.0, 2.0, 3.0), frames, -1, ros::Time(20.0));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.base_force_n[0], -3.0, 1e-12);
  EXPECT_NEAR(r.base_force_n[1], -1.0, 1e-12);
  EXPECT_NEAR(r.base_force_n[2], -2.0, 1e-12);
  // The camera frame (90° about z): (fx, fy, fz) -> (-fy, fx, fz); the base frame: as given.
  r = force_in_base(wrench_in("camera", 10.5, 1.0, 2.0, 3.0), frames, +1, ros::Time(20.0));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.base_force_n[0], -2.0, 1e-12);
  EXPECT_NEAR(r.base_force_n[1], 1.0, 1e-12);
  r = force_in_base(wrench_in("base", 15.0, 1.0, 2.0, 3.0), frames, -1, ros::Time(20.0));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.base_force_n[0], -1.0);
  EXPECT_EQ(r.base_force_n[2], -3.0);
  // Stamps as for targets: zero or from the future means "now".
  EXPECT_EQ(force_in_base(wrench_in("base", 0.0, 1, 0, 0), frames, 1, ros::Time(20.0)).stamp, ros::Time(20.0));
  EXPECT_EQ(force_in_base(wrench_in("base", 25.0, 1, 0, 0), frames, 1, ros::Time(20.0)).stamp, ros::Time(20.0));
  EXPECT_EQ(stamp_or_now(ros::Time(19.0), ros::Time(20.0)), ros::Time(19.0));
}

TEST(ForceInBase, UnknownFramesBadForcesAndBadSignsAreRefusedWithTheReason) {
  Frames f;
  const FrameResolver frames(f.buffer, "base", 0.0, 0.5);
  ForceInBase r = force_in_base(wrench_in("nowhere", 10.5, 1, 2, 3), frames, -1, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("no transform base <- nowhere"), std::string::npos) << r.error;
  r = force_in_base(wrench_in("", 10.5, 1, 2, 3), frames, -1, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("frame_id is empty"), std::string::npos) << r.error;
  r = force_in_base(wrench_in("base", 10.5, 1, std::numeric_limits<double>::quiet_NaN(), 3), frames, 1,
                    ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "force is not finite");
  // The magnitude bound is the core's alone (test_grasp_session: refused at the hand-over).
  r = force_in_base(wrench_in("camera", 10.5, 2e4, 0, 0), frames, 1, ros::Time(20.0));
  EXPECT_TRUE(r.ok) << r.error;
  r = force_in_base(wrench_in("base", 10.5, 1, 2, 3), frames, 0, ros::Time(20.0));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "sign 0 is neither +1 nor -1");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::Time::init();  // tf2_ros::Buffer's lookups read the clock; no master is needed
  return RUN_ALL_TESTS();
}
