// Compile-check stand-in for ros_control's hardware_interface (see ../README.md). Declarations
// only, as in hardware_interface/joint_state_interface.h and joint_command_interface.h.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hardware_interface {

class HardwareInterfaceException : public std::exception {
 public:
  explicit HardwareInterfaceException(const std::string& message) : msg(message) {}
  const char* what() const noexcept override { return msg.c_str(); }

 private:
  std::string msg;
};

class JointStateHandle {
 public:
  JointStateHandle() = default;
  JointStateHandle(const std::string& name, const double* pos, const double* vel, const double* eff);
  std::string getName() const;
  double getPosition() const;
  double getVelocity() const;
  double getEffort() const;
};

class JointHandle : public JointStateHandle {
 public:
  JointHandle() = default;
  JointHandle(const JointStateHandle& js, double* cmd);
  void setCommand(double command);
  double getCommand() const;
};

class HardwareInterface {
 public:
  virtual ~HardwareInterface() = default;
};

class JointCommandInterface : public HardwareInterface {
 public:
  std::vector<std::string> getNames() const;
  JointHandle getHandle(const std::string& name);  // throws HardwareInterfaceException
};

class VelocityJointInterface : public JointCommandInterface {};

}  // namespace hardware_interface
