// Compile-check stand-in for ros_control's controller_interface (see ../README.md). Declarations
// as in controller_interface/controller_base.h and controller.h.
#pragma once

#include <ros/node_handle.h>
#include <ros/time.h>

namespace controller_interface {

class ControllerBase {
 public:
  ControllerBase() = default;
  virtual ~ControllerBase() = default;
  virtual void starting(const ros::Time& /*time*/) {}
  virtual void update(const ros::Time& time, const ros::Duration& period) = 0;
  virtual void stopping(const ros::Time& /*time*/) {}
};

template <class T>
class Controller : public ControllerBase {
 public:
  Controller() = default;
  ~Controller() override = default;
  virtual bool init(T* /*hw*/, ros::NodeHandle& /*controller_nh*/) { return true; }
  virtual bool init(T* /*hw*/, ros::NodeHandle& /*root_nh*/, ros::NodeHandle& /*controller_nh*/) { return true; }
};

}  // namespace controller_interface
