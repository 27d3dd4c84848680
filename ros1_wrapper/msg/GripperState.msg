# A gripper's state as its driver knows it (the node's ~gripper_state input when
# gripper/state_source is "topic"; the franka_gripper bridge publishes it). With
# gripper/state_source "joint_states" the node derives the same from the finger joints instead
# (README: the holding rule).
std_msgs/Header header          # stamp: when the state was measured
float64 width_m                 # [m] opening between the fingers
bool moving                     # the fingers are still moving (a move or grasp not finished)
bool holding                    # an object is between the fingers under force (franka_gripper: the
                                # grasp action succeeded within its epsilon); false: empty or lost
