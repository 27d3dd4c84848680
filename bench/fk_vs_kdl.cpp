// Forward kinematics + 6x7 geometric Jacobian of panda_hand_tcp: reactive_grasp through its
// C ABI beside KDL (orocos_kdl, chain panda_link0 -> panda_hand_tcp from the same URDF via
// kdl_parser), and the cost of one ABI crossing. Before timing, both are checked to agree.
#include <benchmark/benchmark.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "reactive_grasp.h"

namespace {

constexpr std::array<double, 7> kQ{0.3, -0.4, 0.2, -2.0, 0.5, 1.9, -0.6};

struct Kdl {
  KDL::Chain chain;
  KDL::JntArray q{7};
  KDL::Frame frame;
  KDL::Jacobian jac{7};
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> jj;

  Kdl() {
    KDL::Tree tree;
    if (!kdl_parser::treeFromFile(RG_PANDA_URDF, tree) || !tree.getChain("panda_link0", "panda_hand_tcp", chain)) {
      std::fprintf(stderr, "cannot build the KDL chain from %s\n", RG_PANDA_URDF);
      std::exit(2);
    }
    for (unsigned i = 0; i < 7; ++i) q(i) = kQ[i];
    fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain);
    jj = std::make_unique<KDL::ChainJntToJacSolver>(chain);
  }
};

Kdl& kdl() {
  static Kdl k;
  return k;
}

rg_model* model() {
  static rg_model* m = [] {
    rg_model* p = nullptr;
    if (rg_model_new_panda(&p) != RG_OK) std::exit(2);
    return p;
  }();
  return m;
}

// Both libraries must compute the same thing before their speed is compared.
void check_agreement() {
  std::array<double, 3> pos{};
  std::array<double, 4> quat{};
  std::array<double, 42> jac{};
  if (rg_model_forward_kinematics(model(), kQ.data(), 7, pos.data(), quat.data(), nullptr, jac.data(), 42) != RG_OK)
    std::exit(2);
  Kdl& k = kdl();
  k.fk->JntToCart(k.q, k.frame);
  k.jj->JntToJac(k.q, k.jac);
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) worst = std::fmax(worst, std::fabs(pos[a] - k.frame.p(a)));
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) worst = std::fmax(worst, std::fabs(jac[7 * r + c] - k.jac(r, c)));
  std::printf("reactive_grasp vs KDL: largest difference %.3g (position and Jacobian)\n", worst);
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

void BM_KDL_FK_Jacobian(benchmark::State& state) {
  Kdl& k = kdl();
  for (auto _ : state) {
    k.fk->JntToCart(k.q, k.frame);
    k.jj->JntToJac(k.q, k.jac);
    benchmark::DoNotOptimize(k.frame);
    benchmark::DoNotOptimize(k.jac.data.data());
  }
}
BENCHMARK(BM_KDL_FK_Jacobian);

// The crossing itself: the cheapest exported function.
void BM_ABI_Call(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(rg_abi_version());
}
BENCHMARK(BM_ABI_Call);

// One 1 kHz sample through the ABI (guard, checks, copy of 7 values).
void BM_ABI_InterpolatorSample(benchmark::State& state) {
  rg_interpolator* it = nullptr;
  std::array<double, 7> q{0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398};
  if (rg_interpolator_new(model(), nullptr, q.data(), 7, &it) != RG_OK) std::exit(2);
  std::array<double, 7> sp{};
  sp.fill(0.1);
  rg_interpolator_set_setpoint(it, sp.data(), 7, nullptr, 0);
  std::array<double, 7> y{};
  for (auto _ : state) {
    rg_status s = rg_interpolator_sample(it, y.data(), 7, nullptr);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(y.data());
  }
  rg_interpolator_free(it);
}
BENCHMARK(BM_ABI_InterpolatorSample);

}  // namespace

int main(int argc, char** argv) {
  check_agreement();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
