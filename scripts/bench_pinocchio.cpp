// Times Pinocchio (C++, the headers and libraries of the `pin` wheel) on the
// Allegro hand for the calls benches/benches/kinematics.rs times in Rust, so
// BENCHMARKS.md compares like with like without Python's call overhead.
// Built and run by scripts/bench_pinocchio.sh. The wheel ships no urdfdom
// headers, so the Python side parses the URDF and hands the model over in
// Pinocchio's own binary serialisation.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using Clock = std::chrono::steady_clock;

template <class F>
double median_ns(F&& f, int iters = 20000, int reps = 15) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    auto t0 = Clock::now();
    for (int i = 0; i < iters; ++i) f();
    auto t1 = Clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / iters);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

int main(int argc, char** argv) {
  pinocchio::Model model;
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_pinocchio MODEL.bin\n");
    return 2;
  }
  model.loadFromBinary(argv[1]);
  pinocchio::Data data(model);
  Eigen::VectorXd q = 0.5 * (model.lowerPositionLimit + model.upperPositionLimit);
  Eigen::VectorXd v(model.nv), a(model.nv);
  for (int i = 0; i < model.nv; ++i) {
    v[i] = 0.1 * i - 0.5;
    a[i] = 0.3 - 0.05 * i;
  }
  const char* tips[] = {"index_tip", "middle_tip", "ring_tip", "thumb_tip"};
  std::vector<pinocchio::FrameIndex> ids;
  for (auto t : tips) ids.push_back(model.getFrameId(t));
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.nv);
  volatile double sink = 0;

  std::printf("fk_all_frames %.1f\n", median_ns([&] {
                pinocchio::forwardKinematics(model, data, q);
                pinocchio::updateFramePlacements(model, data);
                sink = data.oMf[1].translation()[0];
              }));
  std::printf("fk_joints %.1f\n", median_ns([&] {
                pinocchio::forwardKinematics(model, data, q);
                sink = data.oMi[1].translation()[0];
              }));
  std::printf("fk_plus_4_tip_jacobians %.1f\n", median_ns([&] {
                pinocchio::computeJointJacobians(model, data, q);
                for (auto id : ids) {
                  J.setZero();
                  pinocchio::getFrameJacobian(model, data, id, pinocchio::LOCAL_WORLD_ALIGNED, J);
                }
                sink = J(0, 0);
              }));
  std::printf("rnea %.1f\n", median_ns([&] { sink = pinocchio::rnea(model, data, q, v, a)[0]; }));
  std::printf("crba %.1f\n", median_ns([&] { sink = pinocchio::crba(model, data, q)(0, 0); }));
  std::printf("forward_dynamics %.1f\n", median_ns([&] { sink = pinocchio::aba(model, data, q, v, a)[0]; }));
  (void)sink;
  return 0;
}
