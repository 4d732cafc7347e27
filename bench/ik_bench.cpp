// IK benchmark: the same 10,000 seeded reachable poses solved by
//  - our closed form (all solutions, each verified by FK; and unverified),
//  - the seed's Newton-Raphson with restarts (robots/ik_newton.cpp),
//  - KDL's ChainIkSolverPos_NR_JL and ChainIkSolverPos_LMA on a KDL chain
//    built from the same ur3.json,
// all from the same start (the middle of the joint range, q = 0).
// Each benchmark reports success_rate (0..1), mean/median/p95 time per solve.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <numbers>
#include <random>

#include "machine.h"
#include "robots/ik.h"
#include "robots/kinematics.h"
#include "robots/lie.h"
#include "robots/model_io.h"

namespace {

using namespace jenga;
using Clock = std::chrono::steady_clock;

constexpr int kPoses = 10000;
constexpr uint64_t kPoseSeed = 20261212;
// a solve counts as a success when FK of its answer is this close (rad + m):
// 0.1 mm / 0.1 mrad, looser than every solver's own stopping tolerance except
// LMA's, whose default weights (1, 1, 1, 0.01, 0.01, 0.01) and eps 1e-5 stop
// with orientation errors up to about 3e-3 rad (see success_rate_1e-2)
constexpr double kSuccessTol = 1e-4;
constexpr double kLooseTol = 1e-2;

struct Problem {
  JointVector q;
  Eigen::Isometry3d X_BF;
};

const std::vector<Problem>& problems() {
  static const std::vector<Problem> p = [] {
    const ArmModel& m = default_arm_model();
    std::mt19937_64 rng(kPoseSeed);
    std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
    std::vector<Problem> out(kPoses);
    for (Problem& pr : out) {
      for (int i = 0; i < kNumJoints; ++i) pr.q[i] = u(rng);
      pr.X_BF = fk_flange(m, pr.q);
    }
    return out;
  }();
  return p;
}

// KDL chain from the screw model: segment i's tip frame sits on joint i's point
// with the base orientation (rotated by the joints), so joint i+1's origin is
// p_{i+1} - p_i in that frame; a last fixed segment carries the flange M.
KDL::Chain kdl_chain(const ArmModel& m) {
  KDL::Chain chain;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumJoints; ++i) {
    const Eigen::Vector3d o = m.joint_point[i] - prev;
    const Eigen::Vector3d a = m.joint_axis[i];
    KDL::Joint joint(m.joint_name[i], KDL::Vector(o.x(), o.y(), o.z()), KDL::Vector(a.x(), a.y(), a.z()),
                     KDL::Joint::RotAxis);
    chain.addSegment(KDL::Segment(joint, KDL::Frame(KDL::Vector(o.x(), o.y(), o.z()))));
    prev = m.joint_point[i];
  }
  const Eigen::Matrix3d R = m.M_flange.linear();
  const Eigen::Vector3d t = m.M_flange.translation() - prev;
  chain.addSegment(KDL::Segment(
      KDL::Joint(KDL::Joint::None),
      KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                 KDL::Vector(t.x(), t.y(), t.z()))));
  return chain;
}

KDL::Frame to_kdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d t = X.translation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(t.x(), t.y(), t.z()));
}

// times every solve; `solve(i)` returns an answer, `answer_q(i, answer)` (untimed)
// the joint configuration to check or nullopt
template <typename Solve, typename AnswerQ>
void run(benchmark::State& state, Solve solve, AnswerQ answer_q) {
  const ArmModel& m = default_arm_model();
  const auto& P = problems();
  std::vector<double> us;
  us.reserve(kPoses);
  int ok = 0, ok_loose = 0;
  for (auto _ : state) {
    us.clear();
    ok = 0;
    ok_loose = 0;
    for (int i = 0; i < kPoses; ++i) {
      const auto t0 = Clock::now();
      const auto& answer = solve(i);  // a reference: no copy inside the timing
      const auto t1 = Clock::now();
      const std::optional<JointVector> q = answer_q(i, answer);
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      const double err = q ? pose_error(P[i].X_BF, fk_flange(m, *q)) : 1e9;
      ok += err < kSuccessTol;
      ok_loose += err < kLooseTol;
    }
  }
  std::sort(us.begin(), us.end());
  double sum = 0;
  for (double u : us) sum += u;
  state.counters["success_rate"] = double(ok) / kPoses;
  state.counters["success_rate_1e-2"] = double(ok_loose) / kPoses;
  state.counters["mean_us"] = sum / kPoses;
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p95_us"] = us[us.size() * 95 / 100];
  state.counters["poses"] = kPoses;
}

void BM_ClosedFormAllSolutions(benchmark::State& state) {
  const ArmModel& m = default_arm_model();
  const AnalyticIk ik(m);
  const bool verify = state.range(0) != 0;
  AnalyticIkOptions opt;
  opt.verify_fk = verify;
  const auto& P = problems();
  // one result reused across poses, as a planner's inner loop would
  AnalyticIkResult result;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto solve = [&](int i) -> const AnalyticIkResult& {
    ik.solve_into(P[i].X_BF, I, opt, result);
    return result;
  };
  run(state, solve, [&](int i, const AnalyticIkResult& r) -> std::optional<JointVector> {
    // success means the original configuration is among the solutions
    for (const IkSolution& s : r.solutions) {
      bool same = true;
      for (int k = 0; k < kNumJoints; ++k) same = same && std::abs(wrap_to_pi(s.q[k] - P[i].q[k])) < 1e-6;
      if (same) return s.q;
    }
    return std::nullopt;
  });
  state.SetLabel(verify ? "all solutions, each verified by FK" : "all solutions, no FK check");
}
BENCHMARK(BM_ClosedFormAllSolutions)->Arg(1)->Arg(0)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_SeedNewtonRaphsonWithRestarts(benchmark::State& state) {
  const ArmModel& m = default_arm_model();
  const auto& P = problems();
  std::mt19937_64 rng(1);
  NewtonIkOptions opt;
  opt.tolerance = 1e-6;  // the same stopping tolerance as KDL's solvers below
  auto solve = [&](int i) {
    return ik_newton(m, P[i].X_BF, Eigen::Isometry3d::Identity(), JointVector::Zero(), rng, opt);
  };
  run(state, solve, [](int, const NewtonIkResult& r) -> std::optional<JointVector> {
    if (r.status != IkStatus::kOk) return std::nullopt;
    return r.solution.q;
  });
  state.SetLabel("tolerance 1e-6, 60 iterations x up to 31 attempts");
}
BENCHMARK(BM_SeedNewtonRaphsonWithRestarts)->Iterations(1)->Unit(benchmark::kMillisecond);

std::optional<JointVector> from_kdl(int rc, const KDL::JntArray& out) {
  if (rc < 0) return std::nullopt;
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) q[k] = out(k);
  return q;
}

void BM_KdlNrJl(benchmark::State& state) {
  const ArmModel& m = default_arm_model();
  const KDL::Chain chain = kdl_chain(m);
  KDL::JntArray qmin(kNumJoints), qmax(kNumJoints), q0(kNumJoints), out(kNumJoints);
  for (int k = 0; k < kNumJoints; ++k) {
    qmin(k) = m.limits[k].lower;
    qmax(k) = m.limits[k].upper;
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL solver(chain, qmin, qmax, fk, vel, 100, 1e-6);
  const auto& P = problems();
  run(state, [&](int i) { return solver.CartToJnt(q0, to_kdl(P[i].X_BF), out); },
      [&](int, int rc) { return from_kdl(rc, out); });
  state.SetLabel("KDL defaults: 100 iterations, eps 1e-6");
}
BENCHMARK(BM_KdlNrJl)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_KdlLma(benchmark::State& state) {
  const ArmModel& m = default_arm_model();
  const KDL::Chain chain = kdl_chain(m);
  KDL::JntArray q0(kNumJoints), out(kNumJoints);
  KDL::ChainIkSolverPos_LMA solver(chain);
  const auto& P = problems();
  run(state, [&](int i) { return solver.CartToJnt(q0, to_kdl(P[i].X_BF), out); },
      [&](int, int rc) { return from_kdl(rc, out); });
  state.SetLabel("KDL defaults: eps 1e-5, 500 iterations");
}
BENCHMARK(BM_KdlLma)->Iterations(1)->Unit(benchmark::kMillisecond);

// checks that the KDL chain agrees with our FK before anything is timed
bool kdl_chain_matches() {
  const ArmModel& m = default_arm_model();
  const KDL::Chain chain = kdl_chain(m);
  KDL::ChainFkSolverPos_recursive fk(chain);
  for (int i = 0; i < 100; ++i) {
    const Problem& p = problems()[i];
    KDL::JntArray q(kNumJoints);
    for (int k = 0; k < kNumJoints; ++k) q(k) = p.q[k];
    KDL::Frame f;
    fk.JntToCart(q, f);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) X.linear()(r, c) = f.M(r, c);
      X.translation()(r) = f.p(r);
    }
    if (pose_error(X, p.X_BF) > 1e-12) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::cerr << "ik_bench on " << jenga::bench::machine_description() << "\n";
  if (!kdl_chain_matches()) {
    std::cerr << "ik_bench: the KDL chain does not reproduce our FK; refusing to compare\n";
    return 1;
  }
  benchmark::AddCustomContext("machine", jenga::bench::machine_description());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
