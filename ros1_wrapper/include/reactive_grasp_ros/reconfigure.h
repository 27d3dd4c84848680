// dynamic_reconfigure for the core's configuration, generic over the generated config type: the
// .cfg declares the core's parameters from its table (cfg/core_params.py, generated), and this
// applies whatever the generated type holds, by name, through rg_config_set_param. Nothing here
// names a parameter.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/config_tools.h>
#include <boost/any.hpp>

#include "reactive_grasp_ros/grasp_session.h"
#include "reactive_grasp_ros/parameters.h"

namespace reactive_grasp_ros {

/// Applies `c` (a generated dynamic_reconfigure config) to the session's controller. All or
/// nothing: if a value is refused (by its range or a cross-field check of the core), the
/// controller keeps its configuration, `c` is set back to it (what dynamic_reconfigure then
/// reports to the client) and the reason, naming the parameter, is returned; "" on success.
template <class ConfigT>
std::string apply_reconfigure(GraspSession& session, ConfigT& c) {
  const rg_config current = session.config();
  rg_config next = current;
  std::string error;
  try {
    for (const auto& d : ConfigT::__getParamDescriptions__()) {
      boost::any v;
      d->getValue(c, v);
      double x = std::numeric_limits<double>::quiet_NaN();
      if (d->type == "double") x = boost::any_cast<double>(v);
      if (d->type == "int") x = boost::any_cast<int>(v);
      if (d->type == "bool") x = boost::any_cast<bool>(v) ? 1.0 : 0.0;
      set_core_parameter(next, d->name, x, "~");
    }
    const reactive_grasp::Status s = session.set_config(next);
    if (!s.ok()) error = s.message();
  } catch (const ParamError& e) {
    error = e.what();
  }
  if (!error.empty()) {
    dynamic_reconfigure::Config msg;
    for (const auto& d : ConfigT::__getParamDescriptions__()) {
      double x = 0.0;
      if (rg_config_get_param(&current, d->name.c_str(), &x) != RG_OK) continue;
      if (d->type == "double") dynamic_reconfigure::ConfigTools::appendParameter(msg, d->name, x);
      if (d->type == "int")
        dynamic_reconfigure::ConfigTools::appendParameter(msg, d->name, static_cast<int>(std::lround(x)));
      if (d->type == "bool") dynamic_reconfigure::ConfigTools::appendParameter(msg, d->name, x != 0.0);
    }
    c.__fromMessage__(msg);
  }
  return error;
}

}  // namespace reactive_grasp_ros
