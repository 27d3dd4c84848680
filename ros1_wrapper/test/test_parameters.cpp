// The parameters of the node and the plugin (parameters.h): the core's part is read row by row
// from the library's table (every row by its name, every refusal naming it), the wrapper's part
// from its own table; the generated config/controller.yaml and cfg/core_params.py are the ones
// the tables give (regenerate with rg_param_table --write when this fails).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/parameters.h"
#include "test_files.h"

using namespace reactive_grasp_ros;
using reactive_grasp_ros::test::read_file;

namespace {

XmlRpc::XmlRpcValue ns_with(const std::string& name, XmlRpc::XmlRpcValue value) {
  XmlRpc::XmlRpcValue ns;
  ns[name] = value;
  return ns;
}

std::string error_of(const XmlRpc::XmlRpcValue& ns) {
  try {
    load_parameters(ns, "~");
  } catch (const ParamError& e) {
    return e.what();
  }
  return "";
}

rg_param_info info(std::size_t i) {
  rg_param_info r{};
  EXPECT_EQ(rg_config_param_info(i, &r), RG_OK);
  return r;
}

double get(const rg_config& c, const char* name) {
  double v = std::nan("");
  EXPECT_EQ(rg_config_get_param(&c, name, &v), RG_OK) << name;
  return v;
}

/// A valid value of the row other than its default (inside the range, integral for integers).
double other_valid_value(const rg_param_info& r) {
  if (r.kind == RG_PARAM_BOOL) return r.default_value != 0.0 ? 0.0 : 1.0;
  const double step =
      r.kind == RG_PARAM_INTEGER || r.kind == RG_PARAM_ENUM ? 1.0 : std::max(1e-3, 0.01 * std::fabs(r.default_value));
  const double up = r.default_value + step, down = r.default_value - step;
  const bool up_ok = r.max_exclusive ? up < r.max_value : up <= r.max_value;
  return up_ok ? up : down;
}

}  // namespace

TEST(Parameters, AnEmptyNamespaceGivesBothTablesDefaults) {
  const Parameters p = load_parameters(XmlRpc::XmlRpcValue(), "~");
  const reactive_grasp::Config core;  // rg_config_init
  for (std::size_t i = 0; i < rg_config_param_count(); ++i) {
    const rg_param_info r = info(i);
    EXPECT_EQ(get(p.core, r.name), get(core, r.name)) << r.name;
    EXPECT_EQ(get(p.core, r.name), r.default_value) << r.name;
  }
  EXPECT_EQ(p.wrapper.joint_state_timeout_s, 0.1);
  EXPECT_EQ(p.wrapper.tf_timeout_s, 0.05);
  EXPECT_EQ(p.wrapper.tf_tolerance_s, 0.5);
  EXPECT_EQ(p.wrapper.base_link, "panda_link0");
  EXPECT_EQ(p.wrapper.map_backend, "octree");
  EXPECT_EQ(p.wrapper.map_edt_max_m[2], 1.3);
  EXPECT_EQ(p.wrapper.joint_limits.at("panda_joint2").qdd_max, 7.5);
  EXPECT_TRUE(p.warnings.empty());
}

TEST(Parameters, EveryCoreParameterIsReadByItsName) {
  ASSERT_GT(rg_config_param_count(), 20u);
  for (std::size_t i = 0; i < rg_config_param_count(); ++i) {
    const rg_param_info r = info(i);
    const double v = other_valid_value(r);
    XmlRpc::XmlRpcValue x;
    if (r.kind == RG_PARAM_BOOL) {
      x = XmlRpc::XmlRpcValue(v != 0.0);
    } else if (r.kind == RG_PARAM_INTEGER || r.kind == RG_PARAM_ENUM) {
      x = XmlRpc::XmlRpcValue(static_cast<int>(v));
    } else {
      x = XmlRpc::XmlRpcValue(v);
    }
    try {
      const Parameters p = load_parameters(ns_with(r.name, x), "~");
      EXPECT_EQ(get(p.core, r.name), v) << r.name;
    } catch (const ParamError& e) {
      // A value valid alone may break a cross-field rule (d_min_m < d_max_m): named, too.
      EXPECT_NE(std::string(e.what()).find("invalid configuration"), std::string::npos) << r.name << ": " << e.what();
    }
  }
}

TEST(Parameters, OutOfRangeCoreValuesAreRefusedByName) {
  int checked = 0;
  for (std::size_t i = 0; i < rg_config_param_count(); ++i) {
    const rg_param_info r = info(i);
    if (r.kind == RG_PARAM_BOOL || !std::isfinite(r.min_value)) continue;
    const double below = r.min_exclusive ? r.min_value : r.min_value - 1.0;
    const std::string e = error_of(ns_with(r.name, r.kind == RG_PARAM_INTEGER || r.kind == RG_PARAM_ENUM
                                                       ? XmlRpc::XmlRpcValue(static_cast<int>(below))
                                                       : XmlRpc::XmlRpcValue(below)));
    EXPECT_EQ(e.rfind(std::string("~") + r.name, 0), 0u) << r.name << ": '" << e << "'";
    ++checked;
  }
  EXPECT_GT(checked, 10);
  const std::string e = error_of(ns_with("alpha_max_m_s", XmlRpc::XmlRpcValue(-1.0)));
  EXPECT_NE(e.find("~alpha_max_m_s = -1"), std::string::npos) << e;
  EXPECT_NE(e.find("m/s"), std::string::npos) << e;
  // Types: a string for a number, a number for a bool.
  EXPECT_NE(error_of(ns_with("alpha_max_m_s", XmlRpc::XmlRpcValue("fast"))).find("~alpha_max_m_s must be a number"),
            std::string::npos);
  EXPECT_NE(error_of(ns_with("virtual_orientation", XmlRpc::XmlRpcValue(1))).find("~virtual_orientation must be true"),
            std::string::npos);
  // Cross-field checks name the parameters.
  XmlRpc::XmlRpcValue ns;
  ns["d_min_m"] = 0.5;
  ns["d_max_m"] = 0.2;
  const std::string cross = error_of(ns);
  EXPECT_NE(cross.find("d_min_m"), std::string::npos) << cross;
}

TEST(Parameters, WrapperValuesAreCheckedAgainstTheirTable) {
  EXPECT_EQ(error_of(ns_with("joint_state_timeout", XmlRpc::XmlRpcValue(-1.0))),
            "~joint_state_timeout = -1 is out of range (0, inf) s");
  EXPECT_EQ(error_of(ns_with("tf_tolerance", XmlRpc::XmlRpcValue("x"))),
            "~tf_tolerance must be a number [s], not a string");
  EXPECT_EQ(error_of(ns_with("max_catch_up", XmlRpc::XmlRpcValue(2.5))), "~max_catch_up = 2.5 must be an integer");
  EXPECT_EQ(error_of(ns_with("autostart", XmlRpc::XmlRpcValue(1))), "~autostart must be true or false, not an integer");
  XmlRpc::XmlRpcValue map;
  map["backend"] = "voxels";
  EXPECT_EQ(error_of(ns_with("map", map)), "~map/backend must be one of octree|edt, not 'voxels'");
  XmlRpc::XmlRpcValue box;
  box[0] = 1.0;
  box[1] = 2.0;
  map = XmlRpc::XmlRpcValue();
  map["edt_min"] = box;
  EXPECT_EQ(error_of(ns_with("map", map)), "~map/edt_min must be a list [x, y, z] [m]");
  EXPECT_NE(error_of(ns_with("planner_rate", XmlRpc::XmlRpcValue(60.0))).find("~setpoint_period_s"), std::string::npos);

  // Nested values, integers for doubles, and the per-joint limits.
  XmlRpc::XmlRpcValue ns;
  ns["tf_tolerance"] = 2;  // an integer where a double is expected: YAML writes "2"
  ns["map"]["resolution"] = 0.05;
  ns["interaction"]["center"][0] = 1.0;
  ns["interaction"]["center"][1] = 2.0;
  ns["interaction"]["center"][2] = 0.5;
  ns["joint_limits"]["panda_joint2"]["max_acceleration"] = 5.0;
  ns["joint_limits"]["my_joint"]["max_jerk"] = 100;
  const Parameters p = load_parameters(ns, "~");
  EXPECT_EQ(p.wrapper.tf_tolerance_s, 2.0);
  EXPECT_EQ(p.wrapper.map_resolution_m, 0.05);
  EXPECT_EQ(p.wrapper.interaction_center_m[1], 2.0);
  EXPECT_EQ(p.wrapper.joint_limits.at("panda_joint2").qdd_max, 5.0);
  EXPECT_EQ(p.wrapper.joint_limits.at("panda_joint2").qddd_max, 3750.0) << "the other limit keeps its default";
  EXPECT_EQ(p.wrapper.joint_limits.at("my_joint").qddd_max, 100.0);
  ns = XmlRpc::XmlRpcValue();
  ns["joint_limits"]["panda_joint2"]["max_acc"] = 5.0;
  EXPECT_NE(error_of(ns).find("~joint_limits/panda_joint2/max_acc is unknown"), std::string::npos);
}

TEST(Parameters, TheExternalForceSignIsPlusOrMinusOne) {
  const Parameters defaults = load_parameters(XmlRpc::XmlRpcValue(), "~");
  EXPECT_EQ(defaults.wrapper.external_force_topic, "") << "no force reports unless configured";
  EXPECT_EQ(defaults.wrapper.external_force_sign, 1) << "the core's convention: the force on the robot";
  XmlRpc::XmlRpcValue force;
  force["topic"] = "/franka_state_controller/F_ext";
  force["sign"] = -1;
  const Parameters franka = load_parameters(ns_with("external_force", force), "~");
  EXPECT_EQ(franka.wrapper.external_force_topic, "/franka_state_controller/F_ext");
  EXPECT_EQ(franka.wrapper.external_force_sign, -1);
  EXPECT_TRUE(franka.warnings.empty());
  force["sign"] = 0;
  EXPECT_EQ(error_of(ns_with("external_force", force)),
            "~external_force/sign = 0 must be +1 (the force on the robot) or -1 (the force the robot exerts: "
            "franka_ros' F_ext)");
  force["sign"] = 2;
  EXPECT_EQ(error_of(ns_with("external_force", force)), "~external_force/sign = 2 is out of range [-1, 1]");
  force["sign"] = -0.5;
  EXPECT_EQ(error_of(ns_with("external_force", force)), "~external_force/sign = -0.5 must be an integer");
  force = XmlRpc::XmlRpcValue();
  force["topik"] = "/f";
  ASSERT_EQ(load_parameters(ns_with("external_force", force), "~").warnings.size(), 1u);
}

// A trajectory message starts trajectory/overlap before its newest sample, which is stamped
// trajectory/lead ahead: an overlap of the lead or more would start it in the controller's past.
TEST(Parameters, TheTrajectoryOverlapMustStayBelowTheLead) {
  XmlRpc::XmlRpcValue ns;
  ns["command_mode"] = "trajectory";
  ns["trajectory"]["lead"] = 0.1;
  ns["trajectory"]["overlap"] = 0.05;
  const Parameters p = load_parameters(ns, "~");
  EXPECT_EQ(p.wrapper.trajectory_overlap_s, 0.05);
  ns["trajectory"]["overlap"] = 0.1;
  EXPECT_EQ(error_of(ns),
            "~trajectory/overlap = 0.1 must be below trajectory/lead = 0.1 (a message would start in the "
            "controller's past)");
  // Only the trajectory mode reads them.
  ns["command_mode"] = "velocity";
  EXPECT_EQ(error_of(ns), "");
  // The defaults (lead 0.1 s, overlap 0.05 s) are accepted.
  EXPECT_EQ(
      load_parameters(ns_with("command_mode", XmlRpc::XmlRpcValue("trajectory")), "~").wrapper.trajectory_overlap_s,
      0.05);
}

TEST(Parameters, UnknownNamesAreWarnedAboutNotIgnoredSilently) {
  XmlRpc::XmlRpcValue ns;
  ns["alpha_max"] = 0.2;  // a typo of alpha_max_m_s
  ns["map"]["resolutoin"] = 0.2;
  ns["type"] = "reactive_grasp_ros/JointVelocityController";  // ros_control's own key
  const Parameters p = load_parameters(ns, "/controller/");
  ASSERT_EQ(p.warnings.size(), 2u);
  EXPECT_EQ(p.warnings[0], "/controller/alpha_max is not a parameter (ignored)");
  EXPECT_EQ(p.warnings[1], "/controller/map/resolutoin is not a parameter (ignored)");
}

TEST(Parameters, CommittedGeneratedFilesAreWhatTheTablesGive) {
  const std::string dir = RG_PACKAGE_DIR;
  EXPECT_EQ(read_file(dir + "/config/controller.yaml"), generate_controller_yaml())
      << "config/controller.yaml is stale: run rg_param_table --write " << dir;
  EXPECT_EQ(read_file(dir + "/cfg/core_params.py"), generate_core_params_py())
      << "cfg/core_params.py is stale: run rg_param_table --write " << dir;
  // Every parameter of both tables is in the YAML, at the start of a line.
  const std::string yaml = generate_controller_yaml();
  for (std::size_t i = 0; i < rg_config_param_count(); ++i) {
    EXPECT_NE(yaml.find(std::string("\n") + info(i).name + ": "), std::string::npos) << info(i).name;
  }
  for (const WrapperParamInfo& row : wrapper_parameter_table()) {
    const std::string name = row.name;
    const std::string leaf = name.substr(name.find('/') + 1);
    EXPECT_NE(yaml.find((name.find('/') == std::string::npos ? "\n" : "\n  ") + leaf + ": "), std::string::npos)
        << name;
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
