// The configuration table through the C ABI (rg_config_param_*) and the C++ wrapper
// (reactive_grasp::Config): every row against the compiler's layout of rg_config and against
// rg_config_init, setting by name, and the errors that name the parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <set>
#include <string>

#include "reactive_grasp.hpp"

namespace {

namespace rg = reactive_grasp;

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The field of row `info` in `c`, read through the offset the library reports.
double field_at(const rg_config &c, const rg_param_info &info) {
  const auto *base = reinterpret_cast<const unsigned char *>(&c) + info.offset;
  switch (info.kind) {
    case RG_PARAM_REAL: {
      double v;
      std::memcpy(&v, base, sizeof v);
      return v;
    }
    case RG_PARAM_INTEGER: {
      size_t v;
      std::memcpy(&v, base, sizeof v);
      return static_cast<double>(v);
    }
    case RG_PARAM_ENUM: {
      int32_t v;
      std::memcpy(&v, base, sizeof v);
      return static_cast<double>(v);
    }
    default: {  // a C-safe boolean: uint8_t 0 or 1
      uint8_t v;
      std::memcpy(&v, base, sizeof v);
      return static_cast<double>(v);
    }
  }
}

/// A value inside the range of `info` other than its default.
double other_valid_value(const rg_param_info &info) {
  if (info.kind == RG_PARAM_BOOL) return info.default_value == 0.0 ? 1.0 : 0.0;
  if (info.kind == RG_PARAM_INTEGER || info.kind == RG_PARAM_ENUM) {
    return info.default_value == info.max_value ? info.min_value : info.max_value;
  }
  if (std::isfinite(info.max_value) && !info.max_exclusive) return info.max_value;
  return info.default_value * 1.5 + 0.25;
}

TEST(ConfigTable, EveryRowMatchesTheCompiledLayoutAndRgConfigInit) {
  rg_config init{};
  ASSERT_EQ(rg_config_init(&init), RG_OK);
  ASSERT_EQ(init.struct_size, sizeof(rg_config));
  std::size_t k = 0;
  std::set<std::string> names;
  // The X-macro lists the fields in table order: name, offset, size and kind agree.
#define RG_ROW(field, ctype, pkind)                                           \
  {                                                                           \
    rg_param_info info{};                                                     \
    ASSERT_EQ(rg_config_param_info(k, &info), RG_OK) << k;                    \
    EXPECT_STREQ(info.name, #field);                                          \
    EXPECT_EQ(info.offset, offsetof(rg_config, field)) << #field;             \
    EXPECT_EQ(info.kind, static_cast<int32_t>(pkind)) << #field;              \
    EXPECT_EQ(sizeof(ctype), sizeof init.field) << #field;                    \
    EXPECT_EQ(static_cast<double>(init.field), info.default_value) << #field; \
    ++k;                                                                      \
  }
  RG_CONFIG_PARAMS(RG_ROW)
#undef RG_ROW
  EXPECT_EQ(k, rg_config_param_count());
  for (const rg_param_info &info : rg::Config::params()) {
    ASSERT_NE(info.name, nullptr);
    ASSERT_NE(info.unit, nullptr);
    ASSERT_NE(info.doc, nullptr);
    EXPECT_TRUE(names.insert(info.name).second) << "duplicate " << info.name;
    EXPECT_GT(std::strlen(info.doc), 10u) << info.name;
    EXPECT_EQ(field_at(init, info), info.default_value) << info.name;
    EXPECT_LE(info.min_value, info.max_value) << info.name;
    EXPECT_TRUE(info.kind == RG_PARAM_REAL || info.kind == RG_PARAM_INTEGER || info.kind == RG_PARAM_BOOL ||
                info.kind == RG_PARAM_ENUM);
  }
  EXPECT_EQ(names.size(), rg_config_param_count());
  EXPECT_EQ(names.count("struct_size"), 0u);
  rg_param_info untouched{};
  untouched.offset = 12345;
  EXPECT_EQ(rg_config_param_info(rg_config_param_count(), &untouched), RG_ERR_OUT_OF_RANGE);
  EXPECT_EQ(untouched.offset, 12345u);
  EXPECT_EQ(rg_config_param_info(0, nullptr), RG_ERR_NULL_POINTER);
}

TEST(ConfigTable, EveryParameterSetByNameLandsInItsFieldAndValidates) {
  for (const rg_param_info &info : rg::Config::params()) {
    rg::Config c;
    const double v = other_valid_value(info);
    ASSERT_TRUE(c.try_set(info.name, v).ok()) << info.name << " = " << v << ": " << c.try_set(info.name, v).message();
    EXPECT_EQ(field_at(c, info), v) << info.name;
    EXPECT_EQ(c.get(info.name), v) << info.name;
    // Only that field changed.
    const rg::Config d;
    for (const rg_param_info &other : rg::Config::params()) {
      if (std::strcmp(other.name, info.name) != 0) {
        EXPECT_EQ(field_at(c, other), field_at(d, other)) << other.name;
      }
    }
  }
  rg::Config c;
  c.set("alpha_max_m_s", 0.2);
  EXPECT_EQ(c.alpha_max_m_s, 0.2);
  c.set("window_half_size", 7);
  EXPECT_EQ(c.window_half_size, 7u);
  c.set("virtual_orientation", 1.0);
  EXPECT_TRUE(c.virtual_orientation);
  EXPECT_TRUE(c.try_validate().ok());
  // The control law, an enum parameter: by name or by field; another value is refused by name.
  EXPECT_EQ(rg::Config().law, RG_LAW_OURS);
  c.set("law", RG_LAW_PIJ);
  EXPECT_EQ(c.law, RG_LAW_PIJ);
  EXPECT_NE(std::string(c.try_set("law", 1.5).message()).find("law = 1.5 is not an integer in [0, 3]"),
            std::string::npos);
  c.law = static_cast<rg::ControlLaw>(5);
  EXPECT_NE(std::string(c.try_validate().message()).find("law = 5 is out of range [0, 3]"), std::string::npos);
  c.law = RG_LAW_VS;
  c.obstacle_distance = RG_OBSTACLE_DISTANCE_FREE_ARC;
  EXPECT_TRUE(c.try_validate().ok());
  auto row = rg::Config::try_param_info("d_max_m");
  ASSERT_TRUE(row.ok());
  EXPECT_STREQ(row->unit, "m");
  EXPECT_EQ(row->default_value, 0.25);
}

TEST(ConfigTable, InvalidValuesAreRefusedByNameAndLeaveTheStructUnchanged) {
  struct Case {
    const char *name;
    double value;
    rg_status status;
    const char *message;
  };
  const Case cases[] = {
      {"alpha_max_m_s", -1.0, RG_ERR_INVALID_CONFIG, "alpha_max_m_s = -1 is out of range (0, inf) m/s"},
      {"alpha_max_m_s", 0.0, RG_ERR_INVALID_CONFIG, "alpha_max_m_s = 0 is out of range (0, inf) m/s"},
      {"rise_fraction", 1.5, RG_ERR_INVALID_CONFIG, "rise_fraction = 1.5 is out of range (0, 1]"},
      {"trace_gain_per_s", kNaN, RG_ERR_NON_FINITE, "trace_gain_per_s = NaN is out of range [0, inf) 1/s"},
      {"d_max_m", kInf, RG_ERR_NON_FINITE, "d_max_m = inf is out of range (0, inf) m"},
      {"window_half_size", 2.5, RG_ERR_INVALID_CONFIG, "window_half_size = 2.5 is not an integer in [1, 16]"},
      {"window_half_size", 17.0, RG_ERR_INVALID_CONFIG, "window_half_size = 17 is out of range [1, 16]"},
      {"polynomial_degree", 0.0, RG_ERR_INVALID_CONFIG, "polynomial_degree = 0 is out of range [1, 4]"},
      {"virtual_orientation", 0.5, RG_ERR_INVALID_CONFIG, "virtual_orientation = 0.5 is not a bool (0 or 1)"},
      {"virtual_orientation", 2.0, RG_ERR_INVALID_CONFIG, "virtual_orientation = 2 is not a bool (0 or 1)"},
      {"position_margin_rad", -1e-300, RG_ERR_INVALID_CONFIG,
       "position_margin_rad = -1e-300 is out of range [0, inf) rad"},
  };
  for (const Case &cs : cases) {
    rg::Config c;
    const rg::Config before = c;
    const rg::Status s = c.try_set(cs.name, cs.value);
    EXPECT_EQ(s.code(), cs.status) << cs.name;
    EXPECT_STREQ(s.message(), cs.message);
    EXPECT_STREQ(rg_last_error(), cs.message);
    EXPECT_EQ(std::memcmp(&c, &before, sizeof c), 0) << cs.name << ": a refused value changed the struct";
  }
  rg::Config c;
  EXPECT_THROW(c.set("alpha_max_m_s", -1.0), rg::Error);
  try {
    c.set("limit_margin", 0.0);
  } catch (const rg::Error &e) {
    EXPECT_NE(std::string(e.what()).find("limit_margin = 0 is out of range (0, 1]"), std::string::npos) << e.what();
  }
  // The checks between parameters are rg_config_validate's (and rg_controller_new's).
  c.set("d_min_m", 0.3);
  const rg::Status s = c.try_validate();
  EXPECT_EQ(s.code(), RG_ERR_INVALID_CONFIG);
  EXPECT_NE(std::string(s.message()).find("d_min_m must be < d_max_m"), std::string::npos) << s.message();
  rg::Config p;
  p.stale_after_s = 1e-3;
  EXPECT_NE(std::string(p.try_validate().message()).find("stale_after_s"), std::string::npos);
  p = rg::Config();
  p.alpha_max_m_s = -2.0;
  EXPECT_STREQ(p.try_validate().message(), "alpha_max_m_s = -2 is out of range (0, inf) m/s");
}

TEST(ConfigTable, UnknownNamesNullAndWrongStructSizeAreRefused) {
  rg::Config c;
  const rg::Config before = c;
  const rg::Status s = c.try_set("alpha_max", 0.1);
  EXPECT_EQ(s.code(), RG_ERR_UNKNOWN_PARAMETER);
  EXPECT_STREQ(s.message(), "unknown configuration parameter \"alpha_max\"");
  EXPECT_EQ(c.try_get("struct_size").code(), RG_ERR_UNKNOWN_PARAMETER);
  std::size_t index = 77;
  EXPECT_EQ(rg_config_param_index("nope", &index), RG_ERR_UNKNOWN_PARAMETER);
  EXPECT_EQ(index, 77u);
  EXPECT_NE(std::string(rg_last_error()).find("nope"), std::string::npos);
  EXPECT_EQ(rg_config_param_index(nullptr, &index), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_config_param_index("alpha_max_m_s", nullptr), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_config_param_index("\xff\xfe", &index), RG_ERR_INVALID_UTF8);
  double v = 5.0;
  EXPECT_EQ(rg_config_get_param(nullptr, "alpha_max_m_s", &v), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_config_get_param(&c, "alpha_max_m_s", nullptr), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_config_set_param(nullptr, "alpha_max_m_s", 0.1), RG_ERR_NULL_POINTER);
  EXPECT_EQ(rg_config_validate(nullptr), RG_ERR_NULL_POINTER);
  EXPECT_EQ(v, 5.0);
  // A very long unknown name is reported, truncated, without overflowing anything.
  const std::string long_name(1000, 'x');
  EXPECT_EQ(c.try_set(long_name.c_str(), 1.0).code(), RG_ERR_UNKNOWN_PARAMETER);
  EXPECT_LT(std::strlen(rg_last_error()), static_cast<std::size_t>(RG_ERROR_CAPACITY));
  EXPECT_EQ(std::memcmp(&c, &before, sizeof c), 0);
  rg_config wrong = c;
  wrong.struct_size = sizeof(rg_config) + 8;
  EXPECT_EQ(rg_config_set_param(&wrong, "alpha_max_m_s", 0.1), RG_ERR_INCOMPATIBLE_STRUCT);
  EXPECT_EQ(rg_config_get_param(&wrong, "alpha_max_m_s", &v), RG_ERR_INCOMPATIBLE_STRUCT);
  EXPECT_EQ(rg_config_validate(&wrong), RG_ERR_INCOMPATIBLE_STRUCT);
  EXPECT_EQ(wrong.alpha_max_m_s, c.alpha_max_m_s);
}

TEST(ConfigTable, AConfigSetByNameDrivesAController) {
  auto model = rg::Model::panda();
  rg::Config c;
  c.set("alpha_max_m_s", 0.15);
  c.set("d_min_m", 0.02);
  rg::Controller controller(model, c);
  const rg::Config got = controller.config();
  EXPECT_EQ(got.get("alpha_max_m_s"), 0.15);
  EXPECT_EQ(got.get("d_min_m"), 0.02);
}

}  // namespace
