// Forward kinematics + 6x7 geometric Jacobian of panda_hand_tcp: reactive_grasp through its C
// ABI beside Pinocchio (the model built from the same panda.urdf with pinocchio::urdf), in one
// process. Before timing, both are checked to agree. Pinocchio comes from PyPI's `pin` wheel
// (its headers and libraries live in the wheel's cmeel.prefix), see bench/CMakeLists.txt.
#include <benchmark/benchmark.h>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "reactive_grasp.h"

namespace {

constexpr std::array<double, 7> kQ{0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6};

struct Pin {
  pinocchio::Model model;
  pinocchio::Data data;
  pinocchio::FrameIndex tcp = 0;
  Eigen::VectorXd q;
  pinocchio::Data::Matrix6x jac;

  Pin() {
    pinocchio::urdf::buildModel(RG_PANDA_URDF, model);
    if (!model.existFrame("panda_hand_tcp")) {
      std::fprintf(stderr, "no frame panda_hand_tcp in %s\n", RG_PANDA_URDF);
      std::exit(2);
    }
    tcp = model.getFrameId("panda_hand_tcp");
    data = pinocchio::Data(model);
    // The URDF's fingers are joints too: the arm's seven come first in Pinocchio's order.
    q = pinocchio::neutral(model);
    for (int i = 0; i < 7; ++i) q[i] = kQ[i];
    jac = pinocchio::Data::Matrix6x::Zero(6, model.nv);
  }

  // The work being compared: the frame's placement and its world-aligned Jacobian at q.
  void compute() {
    pinocchio::computeFrameJacobian(model, data, q, tcp, pinocchio::LOCAL_WORLD_ALIGNED, jac);
    pinocchio::updateFramePlacement(model, data, tcp);
  }
};

Pin& pin() {
  static Pin p;
  return p;
}

rg_model* model() {
  static rg_model* m = [] {
    rg_model* p = nullptr;
    if (rg_model_new_panda(&p) != RG_OK) std::exit(2);
    return p;
  }();
  return m;
}

void check_agreement() {
  std::array<double, 3> pos{};
  std::array<double, 4> quat{};
  std::array<double, 42> jac{};
  if (rg_model_forward_kinematics(model(), kQ.data(), 7, pos.data(), quat.data(), nullptr, jac.data(), 42) != RG_OK)
    std::exit(2);
  Pin& p = pin();
  p.compute();
  const auto& oMf = p.data.oMf[p.tcp];
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) worst = std::fmax(worst, std::fabs(pos[a] - oMf.translation()[a]));
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) worst = std::fmax(worst, std::fabs(jac[7 * r + c] - p.jac(r, c)));
  std::printf("reactive_grasp vs Pinocchio %d.%d.%d: largest difference %.3g (position and Jacobian)\n",
              PINOCCHIO_MAJOR_VERSION, PINOCCHIO_MINOR_VERSION, PINOCCHIO_PATCH_VERSION, worst);
  if (worst > 1e-9) std::exit(1);
}

void BM_ReactiveGrasp_FK_Jacobian(benchmark::State& state) {
  std::array<double, 3> pos{};
  std::array<double, 4> quat{};
  std::array<double, 42> jac{};
  for (auto _ : state) {
    rg_status s = rg_model_forward_kinematics(model(), kQ.data(), 7, pos.data(), quat.data(), nullptr, jac.data(), 42);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(jac.data());
  }
}
BENCHMARK(BM_ReactiveGrasp_FK_Jacobian);

void BM_Pinocchio_FK_Jacobian(benchmark::State& state) {
  Pin& p = pin();
  for (auto _ : state) {
    p.compute();
    benchmark::DoNotOptimize(p.data.oMf[p.tcp]);
    benchmark::DoNotOptimize(p.jac.data());
  }
}
BENCHMARK(BM_Pinocchio_FK_Jacobian);

}  // namespace

int main(int argc, char** argv) {
  check_agreement();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
