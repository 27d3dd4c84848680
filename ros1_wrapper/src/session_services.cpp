#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include "reactive_grasp_ros/grasp_session.h"

namespace reactive_grasp_ros {

std::vector<ros::ServiceServer> advertise_session_services(ros::NodeHandle& nh, GraspSession& session) {
  using Call = std::string (GraspSession::*)();
  std::vector<ros::ServiceServer> servers;
  for (const auto& service :
       {std::make_pair("start", Call(&GraspSession::start)), std::make_pair("stop", Call(&GraspSession::stop)),
        std::make_pair("abort", Call(&GraspSession::abort)),
        std::make_pair("clear_target", Call(&GraspSession::clear_target))}) {
    const Call call = service.second;
    servers.push_back(nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        service.first, [&session, call](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          res.message = (session.*call)();
          res.success = true;
          return true;
        }));
  }
  return servers;
}

}  // namespace reactive_grasp_ros
