// Benchmarks of the simulation step and the analytic dynamics, for both arms.

#include <benchmark/benchmark.h>

#include <memory>

#include "common/build_info.h"
#include "common/rng.h"
#include "sim/bullet_plant.h"
#include "sim/dynamics.h"
#include "sim/urdf_loader.h"

namespace adb::sim {
namespace {

ArmModel LoadArm(int dof) {
  return LoadArmModel(std::string(build::SourceDir()) +
                      (dof == 3 ? "/assets/robots/arm3.urdf" : "/assets/robots/iiwa14.urdf"));
}

class SimFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State& state) override {
    arm = std::make_unique<ArmModel>(LoadArm(static_cast<int>(state.range(0))));
    PlantOptions opt;
    opt.payload_links = {arm->nq - 1};
    plant = std::make_unique<BulletPlant>(*arm, opt);
    dyn = std::make_unique<DynamicsData>(*arm);
    Payload p;
    p.link = arm->nq - 1;
    p.inertia.mass = 1.0;
    p.inertia.inertia = Eigen::Matrix3d::Identity() * 1e-3;
    plant->SetPayloads({p});
    SetPayloads(*arm, dyn.get(), {p});
    Rng rng(1);
    q = Eigen::VectorXd(arm->nq);
    qd = Eigen::VectorXd(arm->nq);
    qdd = Eigen::VectorXd(arm->nq);
    tau = Eigen::VectorXd(arm->nq);
    for (int i = 0; i < arm->nq; ++i) {
      q[i] = rng.Uniform(-1, 1);
      qd[i] = rng.Uniform(-1, 1);
      qdd[i] = rng.Uniform(-1, 1);
    }
  }
  void TearDown(const benchmark::State&) override {
    plant.reset();
    dyn.reset();
    arm.reset();
  }
  std::unique_ptr<ArmModel> arm;
  std::unique_ptr<BulletPlant> plant;
  std::unique_ptr<DynamicsData> dyn;
  Eigen::VectorXd q, qd, qdd, tau;
};

// one Bullet step with gravity-compensating torques, reset every batch of 1000 steps
BENCHMARK_DEFINE_F(SimFixture, BM_SimStep)(benchmark::State& st) {
  constexpr int kSteps = 1000;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm->nq);
  InverseDynamics(*arm, dyn.get(), q, zero, zero, tau);
  while (st.KeepRunningBatch(kSteps)) {
    plant->Reset(q, zero);
    for (int k = 0; k < kSteps; ++k) plant->Step(tau);
    benchmark::DoNotOptimize(plant->q().data());
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["dof"] = arm->nq;
}
BENCHMARK_REGISTER_F(SimFixture, BM_SimStep)->Arg(3)->Arg(7);

BENCHMARK_DEFINE_F(SimFixture, BM_SimInverseDynamics)(benchmark::State& st) {
  for (auto _ : st) {
    InverseDynamics(*arm, dyn.get(), q, qd, qdd, tau);
    benchmark::DoNotOptimize(tau.data());
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK_REGISTER_F(SimFixture, BM_SimInverseDynamics)->Arg(3)->Arg(7);

BENCHMARK_DEFINE_F(SimFixture, BM_SimLinkRegressor)(benchmark::State& st) {
  MatrixUpTo7x10d Y;
  for (auto _ : st) {
    LinkRegressor(*arm, dyn.get(), arm->nq - 1, q, qd, qdd, &Y);
    benchmark::DoNotOptimize(Y.data());
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK_REGISTER_F(SimFixture, BM_SimLinkRegressor)->Arg(3)->Arg(7);

BENCHMARK_DEFINE_F(SimFixture, BM_SimForwardKinematics)(benchmark::State& st) {
  for (auto _ : st) {
    const Isometry3d X = EndEffectorPose(*arm, dyn.get(), q);
    benchmark::DoNotOptimize(X.data());
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK_REGISTER_F(SimFixture, BM_SimForwardKinematics)->Arg(3)->Arg(7);

}  // namespace
}  // namespace adb::sim

BENCHMARK_MAIN();
