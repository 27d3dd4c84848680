# What the reactive grasp node wants of the gripper (~gripper_command, latched): the core's
# rg_planner_output gripper fields, published when they change (a level, not an edge: the last
# message is the gripper's desired state). The constants are the core's rg_gripper_command
# (checked at compile time in src/gripper.cpp). A gripper driver (sim_robot_node's hand, the
# franka_gripper bridge) executes it: OPEN = move to width_m at speed_m_s; CLOSE = grasp at
# speed_m_s with force_n (width_m: the expected object width, a hint).
std_msgs/Header header
uint8 NONE=0
uint8 OPEN=1
uint8 CLOSE=2
uint8 command
float64 width_m                 # [m] OPEN: target opening; CLOSE: expected object width
float64 speed_m_s               # [m/s] speed of the opening between the fingers
float64 force_n                 # [N] CLOSE: grasp force
uint32 attempt                  # 1-based attempt of the current pick (0: no target yet)
