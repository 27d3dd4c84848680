# reactive_grasp_ros: the catkin package of the ROS 1 wrapper.
#
# The Rust core is built by cargo through the repository's own cmake/ReactiveGraspCargo.cmake
# (the same logic as the top-level CMakeLists.txt, included, not copied): this package must stay
# inside the repository (ros1_wrapper/), or RG_REPO_ROOT must point at a checkout. In a catkin
# workspace the package is usually a symbolic link src/reactive_grasp_ros -> <repo>/ros1_wrapper;
# the link is resolved to find the repository.
cmake_minimum_required(VERSION 3.16)
project(reactive_grasp_ros LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---------------------------------------------------------------------------------------
# The repository and its Rust core.
get_filename_component(rg_package_dir "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(rg_default_root "${rg_package_dir}/.." ABSOLUTE)
set(RG_REPO_ROOT "${rg_default_root}" CACHE PATH "reactive_grasp repository root (with cmake/ReactiveGraspCargo.cmake)")
if(NOT EXISTS "${RG_REPO_ROOT}/cmake/ReactiveGraspCargo.cmake")
  message(FATAL_ERROR "reactive_grasp_ros: ${RG_REPO_ROOT}/cmake/ReactiveGraspCargo.cmake not found: "
                      "build the package from the repository (ros1_wrapper/) or set -DRG_REPO_ROOT=<checkout>")
endif()
include("${RG_REPO_ROOT}/cmake/ReactiveGraspCargo.cmake")
set(RG_CARGO_TARGET_DIR "" CACHE PATH "CARGO_TARGET_DIR for the Rust core (empty: $CARGO_TARGET_DIR, else the repository's target/)")
if(RG_CARGO_TARGET_DIR)
  reactive_grasp_cargo_build(ROOT "${RG_REPO_ROOT}" TARGET_DIR "${RG_CARGO_TARGET_DIR}")
else()
  reactive_grasp_cargo_build(ROOT "${RG_REPO_ROOT}")
endif()
message(STATUS "reactive_grasp_ros: core ${REACTIVE_GRASP_VERSION} (ABI ${REACTIVE_GRASP_ABI_VERSION}) from ${RG_REPO_ROOT}")

# ---------------------------------------------------------------------------------------
# ROS.
set(rg_catkin_components
  roscpp std_msgs sensor_msgs geometry_msgs visualization_msgs std_srvs trajectory_msgs
  tf2 tf2_ros tf2_geometry_msgs urdf dynamic_reconfigure message_generation actionlib actionlib_msgs)
find_package(catkin REQUIRED COMPONENTS ${rg_catkin_components})
find_package(octomap REQUIRED)
find_package(dynamicEDT3D QUIET)
find_package(Threads REQUIRED)

# ros_control (Noetic: ros-noetic-controller-interface, -hardware-interface, pluginlib; Debian 12:
# the vendored release sources built as an underlay by scripts/ros_control_underlay.sh). Without
# it the plugin is skipped; its logic (GraspSession, RealtimeStream, ...) is still built and tested.
# RG_REQUIRE_ROS_CONTROL=ON (what scripts/ros_test.sh passes when it found ros_control) makes a
# missing piece an error instead of a silent skip.
option(RG_REQUIRE_ROS_CONTROL "fail when ros_control is not found" OFF)
find_package(controller_interface QUIET)
find_package(hardware_interface QUIET)
find_package(controller_manager QUIET)
find_package(pluginlib QUIET)
if(controller_interface_FOUND AND hardware_interface_FOUND AND controller_manager_FOUND AND pluginlib_FOUND)
  set(RG_BUILD_ROS_CONTROL_PLUGIN ON)
  message(STATUS "reactive_grasp_ros: ros_control found: building the JointVelocityController plugin")
elseif(RG_REQUIRE_ROS_CONTROL)
  message(FATAL_ERROR "reactive_grasp_ros: RG_REQUIRE_ROS_CONTROL is set but controller_interface/"
                      "hardware_interface/controller_manager/pluginlib are not all found")
else()
  set(RG_BUILD_ROS_CONTROL_PLUGIN OFF)
  message(STATUS "reactive_grasp_ros: controller_interface/hardware_interface/controller_manager/pluginlib "
                 "not all found: the ros_control plugin is not built")
endif()

# franka_gripper (franka_ros; not packaged in Debian): where its actions are found, the bridge
# franka_gripper_bridge maps ~gripper_command to its Move/Grasp actions and publishes
# GripperState; otherwise it is skipped with the reason printed (the node and the simulated hand
# do not need it). RG_REQUIRE_FRANKA_GRIPPER=ON makes a missing piece an error.
option(RG_REQUIRE_FRANKA_GRIPPER "fail when franka_gripper's messages or actionlib are not found" OFF)
find_package(franka_gripper QUIET)
find_package(actionlib QUIET)
find_package(actionlib_msgs QUIET)
if(franka_gripper_FOUND AND actionlib_FOUND AND actionlib_msgs_FOUND)
  set(RG_BUILD_FRANKA_GRIPPER_BRIDGE ON)
  message(STATUS "reactive_grasp_ros: franka_gripper found: building franka_gripper_bridge")
elseif(RG_REQUIRE_FRANKA_GRIPPER)
  message(FATAL_ERROR "reactive_grasp_ros: RG_REQUIRE_FRANKA_GRIPPER is set but franka_gripper/actionlib/"
                      "actionlib_msgs are not all found")
else()
  set(RG_BUILD_FRANKA_GRIPPER_BRIDGE OFF)
  set(rg_missing "")
  foreach(p franka_gripper actionlib actionlib_msgs)
    if(NOT ${p}_FOUND)
      list(APPEND rg_missing ${p})
    endif()
  endforeach()
  string(REPLACE ";" ", " rg_missing "${rg_missing}")
  message(STATUS "reactive_grasp_ros: ${rg_missing} not found (franka_gripper is franka_ros', not in Debian): "
                 "franka_gripper_bridge is not built")
endif()

# franka_hw (franka_ros) and libfranka: where found, the plugin also takes franka_hw's
# FrankaStateInterface (the robot's external force estimate and error state in update(), at 1 kHz);
# otherwise it is built without (the force from external_force/topic). RG_REQUIRE_FRANKA_HW=ON makes
# a missing piece an error.
option(RG_REQUIRE_FRANKA_HW "fail when franka_hw or libfranka is not found" OFF)
find_package(franka_hw QUIET)
find_package(Franka 0.9.0 QUIET)
if(franka_hw_FOUND AND Franka_FOUND)
  set(RG_BUILD_FRANKA_HW ON)
  message(STATUS "reactive_grasp_ros: franka_hw and libfranka ${Franka_VERSION} found: the plugin reads FrankaStateInterface")
elseif(RG_REQUIRE_FRANKA_HW)
  message(FATAL_ERROR "reactive_grasp_ros: RG_REQUIRE_FRANKA_HW is set but franka_hw/libfranka are not both found")
else()
  set(RG_BUILD_FRANKA_HW OFF)
  message(STATUS "reactive_grasp_ros: franka_hw/libfranka not found (franka_ros', not in Debian): the plugin "
                 "takes the external force from its topic only")
endif()

# control_msgs (Noetic: ros-noetic-control-msgs; Debian 12: the ros_control underlay): where found,
# the gripper command is also published as a control_msgs/GripperCommand (gripper_link.h).
find_package(control_msgs QUIET)
if(control_msgs_FOUND)
  message(STATUS "reactive_grasp_ros: control_msgs found: ~gripper_command_position (control_msgs/GripperCommand)")
else()
  message(STATUS "reactive_grasp_ros: control_msgs not found: the gripper command is reactive_grasp_ros/GripperCommand only")
endif()

add_message_files(FILES Status.msg StreamSample.msg GripperCommand.msg GripperState.msg)
# The ~pick action (reactive_grasp_ros/Pick: goal, feedback, result; src/pick_action.cpp).
add_action_files(DIRECTORY action FILES Pick.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)
generate_dynamic_reconfigure_options(cfg/ReactiveGrasp.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES reactive_grasp_ros_core
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs geometry_msgs visualization_msgs std_srvs trajectory_msgs tf2 tf2_ros
                 tf2_geometry_msgs urdf dynamic_reconfigure message_runtime actionlib actionlib_msgs
  DEPENDS OCTOMAP)

include_directories(include ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${OCTOMAP_INCLUDE_DIRS})
set(rg_warnings -Wall -Wextra)

# ---------------------------------------------------------------------------------------
# The package's library: everything the node and the plugin share, so that they cannot drift.
# URDF chain walker, JointState mapping, the 1 kHz stream with its lock-free hand-over, the
# OctoMap clearance; the parameters (the core's table through the ABI, the wrapper's own table),
# message conversions and tf, the start/stop/abort state machine and planner cycle, ~status, the
# gripper of the pick phases (its rule, its command and state topics), the external force report.
add_library(reactive_grasp_ros_core
  src/urdf_chain.cpp
  src/joint_state_mapper.cpp
  src/realtime_stream.cpp
  src/trajectory_command.cpp
  src/octomap_clearance.cpp
  src/parameters.cpp
  src/clearance_setup.cpp
  src/conversions.cpp
  src/status.cpp
  src/grasp_session.cpp
  src/session_services.cpp
  src/interaction.cpp
  src/gripper.cpp
  src/gripper_link.cpp
  src/force_link.cpp
  src/pick_action.cpp)
target_compile_options(reactive_grasp_ros_core PRIVATE ${rg_warnings})
target_link_libraries(reactive_grasp_ros_core PUBLIC reactive_grasp::reactive_grasp ${catkin_LIBRARIES}
                      ${OCTOMAP_LIBRARIES} Threads::Threads)
if(dynamicEDT3D_FOUND OR DYNAMICEDT3D_LIBRARIES)
  target_compile_definitions(reactive_grasp_ros_core PUBLIC REACTIVE_GRASP_ROS_HAVE_EDT=1)
  target_include_directories(reactive_grasp_ros_core SYSTEM PUBLIC ${DYNAMICEDT3D_INCLUDE_DIRS})
  target_link_libraries(reactive_grasp_ros_core PUBLIC ${DYNAMICEDT3D_LIBRARIES})
  message(STATUS "reactive_grasp_ros: DynamicEDT3D found (EdtClearance)")
endif()
add_dependencies(reactive_grasp_ros_core ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
if(control_msgs_FOUND)
  # Only where the control_msgs form is made and checked (gripper_link.h declares it under the macro).
  set_source_files_properties(src/gripper_link.cpp PROPERTIES COMPILE_DEFINITIONS REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS=1)
  target_include_directories(reactive_grasp_ros_core SYSTEM PUBLIC ${control_msgs_INCLUDE_DIRS})
  add_dependencies(reactive_grasp_ros_core ${control_msgs_EXPORTED_TARGETS})
endif()

# The files generated from the parameter tables (config/controller.yaml, cfg/core_params.py):
# `rg_param_table --write <package dir>` rewrites them; test_parameters checks them.
add_executable(rg_param_table src/rg_param_table.cpp)
target_compile_options(rg_param_table PRIVATE ${rg_warnings})
target_link_libraries(rg_param_table reactive_grasp_ros_core)

add_executable(reactive_grasp_node src/reactive_grasp_node.cpp)
target_compile_options(reactive_grasp_node PRIVATE ${rg_warnings})
target_link_libraries(reactive_grasp_node reactive_grasp_ros_core ${catkin_LIBRARIES})
add_dependencies(reactive_grasp_node ${PROJECT_NAME}_gencfg ${PROJECT_NAME}_generate_messages_cpp
                 ${catkin_EXPORTED_TARGETS})

# Simulation without a robot.
add_executable(sim_robot_node src/sim_robot_node.cpp)
target_compile_options(sim_robot_node PRIVATE ${rg_warnings})
target_link_libraries(sim_robot_node ${catkin_LIBRARIES})
add_dependencies(sim_robot_node ${PROJECT_NAME}_generate_messages_cpp)
add_executable(conveyor_target_node src/conveyor_target_node.cpp)
target_compile_options(conveyor_target_node PRIVATE ${rg_warnings})
target_link_libraries(conveyor_target_node ${catkin_LIBRARIES})
add_dependencies(conveyor_target_node ${PROJECT_NAME}_generate_messages_cpp)  # Status (the pick's end)
add_executable(static_frame_publisher src/static_frame_publisher.cpp)
target_compile_options(static_frame_publisher PRIVATE ${rg_warnings})
target_link_libraries(static_frame_publisher ${catkin_LIBRARIES})

# The franka_gripper bridge (only where franka_gripper's actions are found).
if(RG_BUILD_FRANKA_GRIPPER_BRIDGE)
  add_executable(franka_gripper_bridge src/franka_gripper_bridge.cpp)
  target_compile_options(franka_gripper_bridge PRIVATE ${rg_warnings})
  target_include_directories(franka_gripper_bridge SYSTEM PRIVATE ${franka_gripper_INCLUDE_DIRS}
                             ${actionlib_INCLUDE_DIRS} ${actionlib_msgs_INCLUDE_DIRS})
  target_link_libraries(franka_gripper_bridge reactive_grasp_ros_core ${actionlib_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(franka_gripper_bridge ${PROJECT_NAME}_generate_messages_cpp ${franka_gripper_EXPORTED_TARGETS})
  install(TARGETS franka_gripper_bridge RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

# ros_control plugin (only where ros_control is installed).
if(RG_BUILD_ROS_CONTROL_PLUGIN)
  add_library(reactive_grasp_ros_plugins src/joint_velocity_controller.cpp)
  target_compile_options(reactive_grasp_ros_plugins PRIVATE ${rg_warnings})
  target_include_directories(reactive_grasp_ros_plugins SYSTEM PRIVATE ${controller_interface_INCLUDE_DIRS}
                             ${hardware_interface_INCLUDE_DIRS} ${pluginlib_INCLUDE_DIRS})
  add_dependencies(reactive_grasp_ros_plugins ${PROJECT_NAME}_generate_messages_cpp)
  target_link_libraries(reactive_grasp_ros_plugins reactive_grasp_ros_core ${controller_interface_LIBRARIES}
                        ${hardware_interface_LIBRARIES} ${pluginlib_LIBRARIES} ${catkin_LIBRARIES})
  if(RG_BUILD_FRANKA_HW)
    target_compile_definitions(reactive_grasp_ros_plugins PRIVATE REACTIVE_GRASP_ROS_HAVE_FRANKA_HW=1)
    target_include_directories(reactive_grasp_ros_plugins SYSTEM PRIVATE ${franka_hw_INCLUDE_DIRS})
    target_link_libraries(reactive_grasp_ros_plugins ${franka_hw_LIBRARIES} Franka::Franka)
  endif()
  install(TARGETS reactive_grasp_ros_plugins
          LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  # The simulated Panda as a RobotHW with a controller_manager at 1 kHz (launch/sim_ros_control.launch).
  add_executable(sim_hw_node src/sim_hw_node.cpp)
  target_compile_options(sim_hw_node PRIVATE ${rg_warnings})
  target_include_directories(sim_hw_node SYSTEM PRIVATE ${controller_manager_INCLUDE_DIRS}
                             ${hardware_interface_INCLUDE_DIRS})
  target_link_libraries(sim_hw_node reactive_grasp_ros_core ${controller_manager_LIBRARIES}
                        ${hardware_interface_LIBRARIES} ${catkin_LIBRARIES})
  install(TARGETS sim_hw_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

# ---------------------------------------------------------------------------------------
# Install (catkin install space). The core's shared library goes next to the package's
# libraries (lib/, on LD_LIBRARY_PATH once setup.bash is sourced).
install(TARGETS reactive_grasp_ros_core
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS reactive_grasp_node sim_robot_node conveyor_target_node static_frame_publisher rg_param_table
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES "${REACTIVE_GRASP_STAGING_DIR}/${REACTIVE_GRASP_SHARED_REALNAME}"
              "${REACTIVE_GRASP_STAGING_DIR}/${REACTIVE_GRASP_SONAME}"
              "${REACTIVE_GRASP_STAGING_DIR}/libreactive_grasp.so"
        DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION})
install(DIRECTORY include/reactive_grasp_ros DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(FILES "${REACTIVE_GRASP_INCLUDE_DIR}/reactive_grasp.h" "${REACTIVE_GRASP_INCLUDE_DIR}/reactive_grasp.hpp"
        DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY launch config rviz urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES controller_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Benchmark tool: what a robot sampling the command topic at 1 kHz receives (never a test;
# launch/bench_topic_path.launch, docs/PERFORMANCE.md).
add_executable(topic_jitter bench/topic_jitter.cpp)
target_compile_options(topic_jitter PRIVATE ${rg_warnings})
target_link_libraries(topic_jitter reactive_grasp_ros_core ${catkin_LIBRARIES})

# ---------------------------------------------------------------------------------------
# Benchmark: the clearance query, OcTree neighbourhood search vs DynamicEDT3D (not run by the
# tests; see PERFORMANCE_NOTES.md).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_clearance bench/bench_clearance.cpp)
  target_link_libraries(bench_clearance reactive_grasp_ros_core benchmark::benchmark)
endif()

# ---------------------------------------------------------------------------------------
# Tests.
if(CATKIN_ENABLE_TESTING)
  set(RG_PANDA_URDF "${CMAKE_CURRENT_SOURCE_DIR}/urdf/panda.urdf" CACHE FILEPATH
      "panda.urdf used by the tests (the package's own urdf/panda.urdf)")
  message(STATUS "reactive_grasp_ros: tests use ${RG_PANDA_URDF}")

  catkin_add_gtest(test_urdf_chain test/test_urdf_chain.cpp)
  target_link_libraries(test_urdf_chain reactive_grasp_ros_core)
  target_compile_definitions(test_urdf_chain PRIVATE "RG_PANDA_URDF=\"${RG_PANDA_URDF}\"")
  # The simulated Franka Hand (sim_hand.h) and the URDF forward kinematics the sim uses with it.
  catkin_add_gtest(test_sim_hand test/test_sim_hand.cpp)
  target_link_libraries(test_sim_hand reactive_grasp::reactive_grasp ${catkin_LIBRARIES})
  target_compile_definitions(test_sim_hand PRIVATE "RG_PANDA_URDF=\"${RG_PANDA_URDF}\"")

  # The map, the joint-state mapping, the 1 kHz stream, and the units the node and the plugin
  # share (parameters, conversions, the session with its state machine and status).
  foreach(t test_octomap_clearance test_joint_state_mapper test_realtime_stream test_parameters test_conversions
            test_grasp_session test_interaction test_gripper test_trajectory_command)
    catkin_add_gtest(${t} test/${t}.cpp)
    target_link_libraries(${t} reactive_grasp_ros_core)
  endforeach()
  target_compile_definitions(test_parameters PRIVATE "RG_PACKAGE_DIR=\"${rg_package_dir}\"")
  add_dependencies(test_grasp_session ${PROJECT_NAME}_gencfg)  # ReactiveGraspConfig.h

  find_package(rostest REQUIRED)
  # One test binary (add_rostest_gtest cannot pass launch arguments), one .test file per
  # scenario: each starts sim.launch afresh under its own master (rostest's). The URDF path is
  # passed to the launch files as an argument.
  if(GTEST_FOUND)
    add_executable(test_sim_loop EXCLUDE_FROM_ALL test/test_sim_loop.cpp)
    target_include_directories(test_sim_loop SYSTEM PRIVATE ${GTEST_INCLUDE_DIRS})
    target_link_libraries(test_sim_loop reactive_grasp_ros_core ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
    add_dependencies(test_sim_loop reactive_grasp_node sim_robot_node conveyor_target_node static_frame_publisher
                     ${PROJECT_NAME}_generate_messages_cpp)
    if(TARGET tests)
      add_dependencies(tests test_sim_loop)
    endif()
    foreach(scenario sim_grasp sim_grasp_60hz sim_pick sim_pick_empty sim_grasp_5hz_bad_targets sim_obstacle
                     sim_obstacle_edt sim_soak sim_joint_state_loss sim_interaction startup_errors
                     sim_external_force sim_grasp_sim_time)
      add_rostest(test/${scenario}.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_sim_loop)
    endforeach()
    # The ~pick action (reactive_grasp_ros/Pick) on the same simulated loop.
    add_executable(test_pick_action EXCLUDE_FROM_ALL test/test_pick_action.cpp)
    target_include_directories(test_pick_action SYSTEM PRIVATE ${GTEST_INCLUDE_DIRS})
    target_link_libraries(test_pick_action reactive_grasp_ros_core ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
    if(control_msgs_FOUND)
      target_compile_definitions(test_pick_action PRIVATE REACTIVE_GRASP_ROS_HAVE_CONTROL_MSGS=1)
    endif()
    add_dependencies(test_pick_action reactive_grasp_node sim_robot_node conveyor_target_node static_frame_publisher
                     ${PROJECT_NAME}_generate_messages_cpp)
    if(TARGET tests)
      add_dependencies(tests test_pick_action)
    endif()
    foreach(scenario sim_pick_action sim_pick_action_empty)
      add_rostest(test/${scenario}.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_pick_action)
    endforeach()
    # The shipped RViz configuration opened in RViz on a virtual X server, judged by a screenshot
    # (Debian packages rviz, xvfb, x11-apps for xwd, x11-utils for xwininfo).
    find_program(RG_RVIZ rviz)
    find_program(RG_XVFB Xvfb)
    find_program(RG_XWD xwd)
    find_program(RG_XWININFO xwininfo)
    if(RG_RVIZ AND RG_XVFB AND RG_XWD AND RG_XWININFO)
      add_rostest(test/sim_rviz.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES reactive_grasp_node sim_robot_node
                  conveyor_target_node static_frame_publisher)
    else()
      message(STATUS "reactive_grasp_ros: rviz, Xvfb, xwd or xwininfo not found: the RViz screenshot test is not run")
    endif()
    if(RG_BUILD_ROS_CONTROL_PLUGIN)
      # The plugin in a real controller_manager (sim_hw_node): load, start, grasp, switch, unload;
      # the pick with sim_hw_node's simulated hand.
      add_executable(test_ros_control EXCLUDE_FROM_ALL test/test_ros_control.cpp)
      target_include_directories(test_ros_control SYSTEM PRIVATE ${GTEST_INCLUDE_DIRS}
                                 ${controller_manager_INCLUDE_DIRS})
      target_link_libraries(test_ros_control reactive_grasp_ros_core ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
      add_dependencies(test_ros_control sim_hw_node reactive_grasp_ros_plugins conveyor_target_node
                       ${PROJECT_NAME}_generate_messages_cpp)
      if(TARGET tests)
        add_dependencies(tests test_ros_control)
      endif()
      add_rostest(test/sim_ros_control.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_ros_control)
      add_rostest(test/sim_ros_control_pick.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_ros_control)
      add_rostest(test/sim_ros_control_sim_time.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_ros_control)
      add_rostest(test/sim_ros_control_force.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_ros_control)
      add_rostest(test/sim_topic_path.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_ros_control
                  reactive_grasp_node)
      # The node's trajectory command path into a real joint_trajectory_controller, under a CPU hog.
      find_package(joint_trajectory_controller QUIET)
      if(joint_trajectory_controller_FOUND)
        add_executable(cpu_hog EXCLUDE_FROM_ALL test/cpu_hog.cpp)
        target_link_libraries(cpu_hog Threads::Threads)
        add_rostest(test/sim_trajectory_path.test ARGS "urdf:=${RG_PANDA_URDF}" DEPENDENCIES test_ros_control
                    reactive_grasp_node cpu_hog)
      else()
        message(STATUS "reactive_grasp_ros: joint_trajectory_controller not found: sim_trajectory_path is not built")
      endif()
    endif()
  endif()
endif()
