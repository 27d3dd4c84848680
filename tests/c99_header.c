/*
 * The C ABI from strict C99 (-std=c99 -Wall -Wextra -Werror -pedantic): the header is
 * included twice (its include guard must hold) and every exported function is called at
 * least once on its happy path, with every status checked. Exit status 0 on success.
 */
#include "reactive_grasp.h"
#include "reactive_grasp.h" /* twice on purpose: the include guard */

#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond)                                                            \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                              \
    }                                                                          \
  } while (0)

#define CHECK_OK(call)                                                                                          \
  do {                                                                                                          \
    rg_status st_ = (call);                                                                                     \
    if (st_ != RG_OK) {                                                                                         \
      fprintf(stderr, "%s:%d: %s returned %d (%s)\n", __FILE__, __LINE__, #call, (int)st_, rg_status_str(st_)); \
      ++failures;                                                                                               \
    }                                                                                                           \
  } while (0)

/* A clearance query: no obstacle anywhere (a large, finite clearance). */
static int32_t far_away(void *user, const double *points_xyz_m, size_t n, double *clearance_m) {
  size_t k;
  int *calls = (int *)user;
  ++*calls;
  for (k = 0; k < n; ++k) {
    CHECK(isfinite(points_xyz_m[3 * k]) && isfinite(points_xyz_m[3 * k + 1]) && isfinite(points_xyz_m[3 * k + 2]));
    clearance_m[k] = 10.0;
  }
  return 0;
}

static const double Q_READY[RG_MAX_DOF] = {
    0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483};

/* The Panda from panda.urdf, as joint descriptions (7 revolute + 3 fixed). */
static size_t panda_joints(rg_joint_desc *j) {
  static const double xyz[7][3] = {{0, 0, 0.333},       {0, 0, 0}, {0, -0.316, 0}, {0.0825, 0, 0},
                                   {-0.0825, 0.384, 0}, {0, 0, 0}, {0.088, 0, 0}};
  static const double rpy[7] = {0,
                                -1.5707963267948966,
                                1.5707963267948966,
                                1.5707963267948966,
                                -1.5707963267948966,
                                1.5707963267948966,
                                1.5707963267948966};
  static const double qmin[7] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  static const double qmax[7] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  static const double qd[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  static const double qdd[7] = {15, 7.5, 10, 12.5, 15, 20, 20};
  static const double qddd[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  size_t i;
  memset(j, 0, 10 * sizeof *j);
  for (i = 0; i < 7; ++i) {
    j[i].kind = RG_JOINT_REVOLUTE;
    memcpy(j[i].origin_xyz_m, xyz[i], sizeof xyz[i]);
    j[i].origin_rpy_rad[0] = rpy[i];
    j[i].axis[2] = 1.0;
    j[i].q_min = qmin[i];
    j[i].q_max = qmax[i];
    j[i].qd_max = qd[i];
    j[i].qdd_max = qdd[i];
    j[i].qddd_max = qddd[i];
  }
  for (i = 7; i < 10; ++i) {
    j[i].kind = RG_JOINT_FIXED;
    j[i].axis[2] = 1.0;
  }
  j[7].origin_xyz_m[2] = 0.107;                 /* panda_joint8: the flange */
  j[8].origin_rpy_rad[2] = -0.7853981633974483; /* panda_hand_joint */
  j[9].origin_xyz_m[2] = 0.1034;                /* panda_hand_tcp_joint */
  return 10;
}

/* The configuration table against the compiler's layout of rg_config: RG_CONFIG_PARAMS and the
 * struct come from the same table as the library's, so a difference means that the header and
 * the library disagree. Calls every rg_config_param_* function. */
static void check_config_table(void) {
  rg_config cfg;
  rg_param_info info;
  size_t index = 0, expected = 0;
  double v = -1.0;
  CHECK_OK(rg_config_init(&cfg));
  CHECK(cfg.struct_size == sizeof(rg_config));
#define RG_CHECK_FIELD(field, ctype, pkind)                 \
  CHECK_OK(rg_config_param_index(#field, &index));          \
  CHECK(index == expected);                                 \
  CHECK_OK(rg_config_param_info(index, &info));             \
  CHECK(strcmp(info.name, #field) == 0);                    \
  CHECK(info.offset == offsetof(rg_config, field));         \
  CHECK(info.kind == (int32_t)(pkind));                     \
  CHECK(sizeof(ctype) == sizeof cfg.field);                 \
  CHECK_OK(rg_config_get_param(&cfg, #field, &v));          \
  CHECK(v == (double)cfg.field && v == info.default_value); \
  ++expected;
  RG_CONFIG_PARAMS(RG_CHECK_FIELD)
#undef RG_CHECK_FIELD
  CHECK(expected == rg_config_param_count());
  CHECK(rg_config_param_info(expected, &info) == RG_ERR_OUT_OF_RANGE);
  CHECK_OK(rg_config_set_param(&cfg, "alpha_max_m_s", 0.25));
  CHECK(cfg.alpha_max_m_s == 0.25);
  CHECK(rg_config_set_param(&cfg, "alpha_max_m_s", -1.0) == RG_ERR_INVALID_CONFIG);
  CHECK(strstr(rg_last_error(), "alpha_max_m_s") != NULL);
  CHECK(cfg.alpha_max_m_s == 0.25);
  CHECK_OK(rg_config_validate(&cfg));
  /* An enum parameter: by name or by field; a value that is none of the enum's is refused. */
  CHECK(cfg.law == RG_LAW_OURS && cfg.obstacle_distance == RG_OBSTACLE_DISTANCE_WAYPOINT);
  CHECK_OK(rg_config_set_param(&cfg, "law", (double)RG_LAW_VS));
  CHECK(cfg.law == RG_LAW_VS);
  CHECK_OK(rg_config_set_param(&cfg, "law", (double)RG_LAW_PIJ_OPEN_LOOP));
  CHECK(cfg.law == RG_LAW_PIJ_OPEN_LOOP);
  CHECK(rg_config_set_param(&cfg, "law", 4.0) == RG_ERR_INVALID_CONFIG);
  cfg.obstacle_distance = RG_OBSTACLE_DISTANCE_FREE_ARC;
  CHECK_OK(rg_config_validate(&cfg));
  cfg.law = (rg_control_law)7;
  CHECK(rg_config_validate(&cfg) == RG_ERR_INVALID_CONFIG);
  CHECK(strstr(rg_last_error(), "law = 7") != NULL);
}

int main(void) {
  rg_config cfg;
  rg_model *panda = NULL;
  rg_model *custom = NULL;
  rg_controller *ctl = NULL;
  rg_interpolator *it = NULL;
  rg_joint_desc joints[10];
  rg_joint_limits limits;
  rg_planner_output out;
  rg_stream_state state = RG_STREAM_STOPPED;
  rg_interaction_cylinder cyl;
  size_t dof = 0, n, frame = 99, frame2 = 99, n_points = 0;
  double pos[3], quat[4], rot[9], jac[6 * RG_MAX_DOF], pos2[3], quat2[4];
  double qd[RG_MAX_DOF], q_est[RG_MAX_DOF], q[RG_MAX_DOF], path[3 * 1024];
  const double tool_p[3] = {0.0, 0.0, 0.0};
  const double tool_q[4] = {0.0, 0.0, 0.0, 1.0};
  const double camera_p[3] = {1.0, 0.0, 0.5};
  const double camera_q[4] = {0.0, 0.0, 0.0, 1.0};
  const double down_q[4] = {1.0, 0.0, 0.0, 0.0}; /* tool z down: Rx(pi) */
  const double p_near[3] = {0.5, 0.0, 0.3};
  double goal[3];
  double scale = -1.0;
  int calls = 0, k, moved = 0;
  const char *s;

  /* Version and strings. */
  CHECK(rg_abi_version() == RG_ABI_VERSION);
  s = rg_status_str(RG_OK);
  CHECK(s != NULL && strcmp(s, "ok") == 0);
  s = rg_status_str(RG_ERR_PANIC);
  CHECK(s != NULL && strlen(s) > 0);

  /* Configuration. */
  memset(&cfg, 0, sizeof cfg);
  CHECK(rg_config_init(NULL) == RG_ERR_NULL_POINTER);
  CHECK(rg_last_error() != NULL && strlen(rg_last_error()) > 0);
  CHECK_OK(rg_config_init(&cfg));
  CHECK(rg_last_error()[0] == '\0');
  check_config_table();
  CHECK_OK(rg_panda_q_ready(q, 7));
  CHECK(q[3] == Q_READY[3]);
  CHECK(cfg.struct_size == sizeof(rg_config));
  CHECK(cfg.sample_period_s == 1e-3);
  CHECK(fabs(cfg.setpoint_period_s - 1.0 / 60.0) < 1e-15);

  /* Models. */
  CHECK_OK(rg_model_new_panda(&panda));
  CHECK(panda != NULL);
  CHECK_OK(rg_model_dof(panda, &dof));
  CHECK(dof == 7);
  CHECK(rg_model_last_error(panda) != NULL && rg_model_last_error(panda)[0] == '\0');
  CHECK_OK(rg_model_limits(panda, &limits));
  CHECK(limits.dof == 7 && limits.qd_max_rad_s[0] == 2.175 && limits.qddd_max_rad_s3[6] == 10000.0);
  CHECK_OK(rg_model_forward_kinematics(panda, Q_READY, 7, pos, quat, rot, jac, 6 * 7));
  /* panda_hand_tcp at the ready pose (the Pinocchio reference): about (0.307, 0, 0.487), z down. */
  CHECK(fabs(pos[0] - 0.30689) < 1e-4 && fabs(pos[1]) < 1e-9 && fabs(pos[2] - 0.48688) < 1e-4);
  CHECK(fabs(rot[8] + 1.0) < 1e-6);
  CHECK_OK(rg_rotation_to_quaternion(rot, quat2));
  CHECK(fabs(fabs(quat2[0] * quat[0] + quat2[1] * quat[1] + quat2[2] * quat[2] + quat2[3] * quat[3]) - 1.0) < 1e-9);
  CHECK_OK(rg_model_set_tool(panda, tool_p, tool_q));
  CHECK_OK(rg_model_forward_kinematics(panda, Q_READY, 7, pos2, quat2, NULL, NULL, 0));
  CHECK(fabs(pos2[0] - pos[0]) < 1e-15 && fabs(pos2[2] - pos[2]) < 1e-15);

  n = panda_joints(joints);
  CHECK_OK(rg_model_new_from_joints(joints, n, &custom));
  CHECK_OK(rg_model_forward_kinematics(custom, Q_READY, 7, pos2, quat2, NULL, NULL, 0));
  CHECK(fabs(pos2[0] - pos[0]) < 1e-12 && fabs(pos2[1] - pos[1]) < 1e-12 && fabs(pos2[2] - pos[2]) < 1e-12);

  /* Controller. */
  CHECK_OK(rg_controller_new(panda, &cfg, &ctl));
  dof = 0;
  CHECK_OK(rg_controller_dof(ctl, &dof));
  CHECK(dof == 7);
  CHECK(ctl != NULL);
  CHECK(rg_controller_last_error(ctl) != NULL && rg_controller_last_error(ctl)[0] == '\0');
  cfg.alpha_max_m_s = 0.2;
  CHECK_OK(rg_controller_set_config(ctl, &cfg));
  memset(&cfg, 0, sizeof cfg);
  CHECK_OK(rg_controller_get_config(ctl, &cfg));
  CHECK(cfg.alpha_max_m_s == 0.2 && cfg.struct_size == sizeof(rg_config));
  CHECK_OK(rg_controller_set_base_frame_name(ctl, "panda_link0"));
  CHECK_OK(rg_controller_add_frame(ctl, "camera", camera_p, camera_q, &frame));
  CHECK(frame == 1);
  CHECK_OK(rg_controller_frame_id(ctl, "panda_link0", &frame2));
  CHECK(frame2 == 0);
  CHECK_OK(rg_controller_frame_id(ctl, "camera", &frame2));
  CHECK(frame2 == 1);
  CHECK_OK(rg_controller_set_clearance_callback(ctl, far_away, &calls));
  CHECK_OK(rg_controller_set_speed_scale(ctl, 1.0));
  /* A target 15 cm ahead of the tool, in the camera frame (base = camera + (1, 0, 0.5)). */
  goal[0] = pos[0] + 0.15 - camera_p[0];
  goal[1] = pos[1] - camera_p[1];
  goal[2] = pos[2] - 0.05 - camera_p[2];
  CHECK_OK(rg_controller_set_target(ctl, 0.0, frame, goal, down_q));

  /* Interpolator. */
  CHECK_OK(rg_interpolator_new(panda, &cfg, Q_READY, 7, &it));
  dof = 0;
  CHECK_OK(rg_interpolator_dof(it, &dof));
  CHECK(dof == 7);
  CHECK(it != NULL);
  CHECK(rg_interpolator_last_error(it) != NULL && rg_interpolator_last_error(it)[0] == '\0');

  /* A few planner cycles, each followed by 16-17 samples, integrating the command. */
  memcpy(q, Q_READY, sizeof q);
  for (k = 0; k < 20; ++k) {
    int j, i;
    CHECK_OK(rg_controller_update(ctl, k / 60.0, q, 7, NULL, 0, &out));
    CHECK(out.dof == 7);
    CHECK(out.stop_reason == RG_STOP_NONE);
    CHECK(out.phase == RG_PHASE_APPROACHING || out.phase == RG_PHASE_DESCENDING);
    CHECK_OK(rg_interpolator_set_setpoint(it, out.qd_setpoint_rad_s, 7, q, 7));
    for (j = 0; j < 17; ++j) {
      CHECK_OK(rg_interpolator_sample(it, qd, 7, &state));
      for (i = 0; i < 7; ++i) {
        q[i] += qd[i] * 1e-3;
        moved |= qd[i] != 0.0;
      }
    }
  }
  CHECK(moved);
  CHECK(calls == 20);
  CHECK(state == RG_STREAM_TRACKING);
  CHECK_OK(rg_interpolator_position_estimate(it, q_est, 7));
  CHECK(fabs(q_est[0] - q[0]) < 1e-2);

  CHECK_OK(rg_controller_path_plus(ctl, path, 1024, &n_points));
  CHECK(n_points >= 1);
  CHECK_OK(rg_controller_path_minus(ctl, path, 1024, &n_points));
  CHECK(n_points >= 1);

  CHECK_OK(rg_controller_request_stop(ctl));
  CHECK_OK(rg_controller_update(ctl, 20 / 60.0, q, 7, NULL, 0, &out));
  CHECK(out.stop_reason == RG_STOP_REQUESTED && out.phase == RG_PHASE_STOPPING);
  CHECK_OK(rg_controller_resume(ctl));
  /* The pick phases' gripper feedback (a report of an open hand) and its validation. */
  {
    rg_gripper_state grip;
    grip.stamp_s = 20 / 60.0;
    grip.width_m = 0.08;
    grip.moving = 0;
    grip.holding = 0;
    CHECK_OK(rg_controller_set_gripper_state(ctl, &grip));
    grip.width_m = -1.0;
    CHECK(rg_controller_set_gripper_state(ctl, &grip) == RG_ERR_OUT_OF_RANGE);
    CHECK(offsetof(rg_gripper_state, width_m) == sizeof(double));
    {
      /* The external force on the tool (the compliant closure's input) and its validation. */
      rg_external_force force;
      force.stamp_s = 20 / 60.0;
      force.base_force_n[0] = 0.0;
      force.base_force_n[1] = 0.0;
      force.base_force_n[2] = 4.0;
      CHECK_OK(rg_controller_set_external_force(ctl, &force));
      force.base_force_n[2] = 1e5;
      CHECK(rg_controller_set_external_force(ctl, &force) == RG_ERR_OUT_OF_RANGE);
      CHECK(offsetof(rg_external_force, base_force_n) == sizeof(double));
    }
    CHECK(offsetof(rg_planner_output, gripper_command) > offsetof(rg_planner_output, target_velocity_m_s));
    CHECK(offsetof(rg_planner_output, attempt) > offsetof(rg_planner_output, gripper_force_n));
    CHECK(out.gripper_command == RG_GRIPPER_OPEN && out.attempt == 1);
  }
  CHECK_OK(rg_controller_clear_target(ctl));
  CHECK_OK(rg_controller_update(ctl, 21 / 60.0, q, 7, qd, 7, &out));
  CHECK(out.phase == RG_PHASE_IDLE && out.stop_reason == RG_STOP_NO_TARGET);
  {
    /* The per-cycle call: the joints and a new target in one input. */
    rg_cycle_input input;
    CHECK_OK(rg_cycle_input_init(&input));
    CHECK(input.struct_size == sizeof input && input.has_target == 0 && input.q_rad == NULL);
    input.t_s = 22 / 60.0;
    input.q_rad = q;
    input.n_q = 7;
    input.has_target = 1;
    input.target_stamp_s = 22 / 60.0;
    input.target_frame_id = frame;
    memcpy(input.target_frame_T_goal_position_m, goal, sizeof goal);
    memcpy(input.target_frame_T_goal_quat_xyzw, down_q, sizeof input.target_frame_T_goal_quat_xyzw);
    CHECK_OK(rg_controller_step(ctl, &input, &out));
    CHECK(out.phase != RG_PHASE_IDLE && out.stop_reason == RG_STOP_NONE);
    input.has_speed_scale = 2;
    CHECK(rg_controller_step(ctl, &input, &out) == RG_ERR_OUT_OF_RANGE);
    CHECK(strstr(rg_controller_last_error(ctl), "has_speed_scale") != NULL);
  }

  CHECK_OK(rg_interpolator_request_stop(it));
  for (k = 0; k < 500; ++k) {
    CHECK_OK(rg_interpolator_sample(it, qd, 7, &state));
  }
  CHECK(state == RG_STREAM_STOPPED);
  for (k = 0; k < 7; ++k) {
    CHECK(qd[k] == 0.0);
  }

  /* A controller taking over a moving robot: the stream restarts at its velocity and ramps down. */
  {
    double qd_moving[7] = {0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    static double future[7 * 2000];
    size_t n_future = 0;
    CHECK_OK(rg_interpolator_restart(it, q, 7, qd_moving, 7));
    /* Its future without a command: ramps to rest; the stream itself unchanged. */
    CHECK_OK(rg_interpolator_preview(it, future, 2000, &n_future, &state));
    CHECK(state == RG_STREAM_STOPPED && n_future > 1 && n_future < 2000);
    CHECK(future[7 * (n_future - 1)] == 0.0);
    CHECK_OK(rg_interpolator_sample(it, qd, 7, &state));
    CHECK(qd[0] == future[0]);
    CHECK(fabs(qd[0] - 0.1) < 0.01);
    for (k = 0; k < 1000; ++k) {
      CHECK_OK(rg_interpolator_sample(it, qd, 7, &state));
    }
    CHECK(state == RG_STREAM_STOPPED && qd[0] == 0.0);
  }

  /* Helpers. */
  cyl.base_center_m[0] = 0.5;
  cyl.base_center_m[1] = 0.0;
  cyl.base_center_m[2] = 0.0;
  cyl.radius_m = 0.1;
  cyl.height_m = 1.0;
  CHECK_OK(rg_interaction_cylinder_speed_scale(&cyl, p_near, 0.3, 0.5, &scale));
  CHECK(scale == 0.5); /* inside the area: the minimum scale */

  rg_interpolator_free(it);
  rg_controller_free(ctl);
  rg_model_free(custom);
  rg_model_free(panda);
  rg_model_free(NULL);
  rg_controller_free(NULL);
  rg_interpolator_free(NULL);

  if (failures != 0) {
    fprintf(stderr, "c99_header: %d check(s) failed\n", failures);
    return 1;
  }
  printf("c99_header: every exported function called, all statuses RG_OK\n");
  return 0;
}
