// bench/planning_bench: the game's fixed planning problems (bench/planning_problems.h)
// solved by our RRT-Connect (planners/rrt_connect.h) and by OMPL's RRTConnect,
// all with our configuration check (OMPL StateValidityChecker wrapping
// ArmChecker), the same sampling box and the same range. Each problem is run
// with kRuns seeds. Planners:
//   ours               RRT-Connect, direct segment first, hierarchical motion check
//   ours_discrete      the same, every motion sample checked (identical plans)
//   ours_no_direct     pure RRT-Connect, hierarchical motion check
//   ompl_discrete      OMPL RRTConnect with its own DiscreteMotionValidator at
//                      the uniform resolution that gives our guarantee
//                      (equivalent_resolution): OMPL's normal setup, the anchor
//   ompl_our_samples   OMPL RRTConnect with our motion validator, discrete mode
//                      (exactly our samples, each checked)
//   ompl_hierarchical  OMPL RRTConnect with our hierarchical motion validator
// Reports success rate, median and 95th percentile planning time, and
// configuration checks per second, per planner, the configuration check cost
// on the game scene on both of ArmChecker's paths (scalar, AVX2: check/*/scalar
// and check/*/avx2, and check/paths alternating the two block by block, so a
// change of load on the shared machine hits both alike), and a closing table
// with the ratios to the anchor.
// `--benchmark_format=json` works (the machine is in the context). Times are
// the planning thread's CPU time (the machine is shared).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <random>
#include <cmath>
#include <sys/utsname.h>
#include <time.h>
#include <thread>

#include "bench/planning_problems.h"
#include "planners/motion_validator.h"
#include "planners/rrt_connect.h"
#include "robots/model_io.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace jenga::bench {
namespace {

constexpr int kRuns = 20;               // seeds per problem and planner
constexpr double kMargin = planners::kDefaultMargin;
constexpr int kIterationBudget = 20000;  // ours: RRT-Connect iterations
constexpr double kOmplTimeLimit = 2.0;   // s; OMPL counts no iterations, so a time limit stands in

std::string machine() {
  std::ifstream f("/proc/cpuinfo");
  std::string line, model;
  int cpus = 0;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0 && model.empty()) model = line.substr(line.find(':') + 2);
    if (line.rfind("processor", 0) == 0) ++cpus;
  }
  utsname u{};
  uname(&u);
  return model + " x " + std::to_string(cpus) + " logical cpus, " + u.sysname + " " + u.release;
}

struct Setup {
  GameArms arms{default_arm_model()};
  std::vector<ObstacleBox> boxes = planners::scene_boxes();
  std::vector<Problem> problems;
  Setup() { problems = game_problems(arms, boxes, 0.5 * kMargin); }
};
Setup& setup() {
  static Setup s;
  return s;
}

// one problem's world, checker and validator, built once per problem
struct Instance {
  CollisionWorld world;
  ArmChecker checker;
  planners::SphereMotionValidator motion;           // hierarchical
  planners::SphereMotionValidator motion_discrete;  // the same samples, each checked
  Instance(const Setup& s, const Problem& p)
      : world(problem_world(s.arms, s.boxes, p)),
        checker(s.arms.spheres(p.arm), GameArms::base(p.arm), world, 0.5 * kMargin),
        motion(checker, kMargin, planners::MotionCheck::kHierarchical),
        motion_discrete(checker, kMargin, planners::MotionCheck::kDiscrete) {}
};

// this thread's CPU time (s): the machine is shared, and wall time counts the
// other processes' slices; both planners are timed the same way
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Run {
  bool solved = false;
  double seconds = 0.0;
  uint64_t checks = 0;
};
std::map<std::string, std::vector<Run>> g_runs;  // planner -> runs

planners::RrtOptions our_options(bool direct) {
  planners::RrtOptions o;
  o.max_iterations = kIterationBudget;
  o.try_direct = direct;
  return o;
}

// --- OMPL adapters: our checks behind OMPL's interfaces ---------------------
JointVector to_q(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = v->values[i];
  return q;
}

class OmplChecker : public ob::StateValidityChecker {
 public:
  OmplChecker(const ob::SpaceInformationPtr& si, const ArmChecker& c) : ob::StateValidityChecker(si), c_(c) {}
  bool isValid(const ob::State* s) const override { return c_.is_valid(to_q(s)); }

 private:
  const ArmChecker& c_;
};

class OmplMotion : public ob::MotionValidator {
 public:
  OmplMotion(const ob::SpaceInformationPtr& si, const planners::SphereMotionValidator& m) : ob::MotionValidator(si), m_(m) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = m_.check_motion(to_q(a), to_q(b));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    // RRTConnect does not use the last valid state; report none
    last.second = 0.0;
    return checkMotion(a, b);
  }

 private:
  const planners::SphereMotionValidator& m_;
};

// OMPL's own DiscreteMotionValidator at the resolution that gives our
// guarantee for every segment: sphere travel <= sum |dq_i| lever_i <=
// |dq|_2 |lever|_2 (Cauchy-Schwarz), so samples margin / |lever|_2 rad apart
// keep every sphere within the margin between checks
double equivalent_resolution(const ArmSpheres& arm, double max_extent) {
  double l2 = 0.0;
  for (double l : arm.lever) l2 += l * l;
  return kMargin / std::sqrt(l2) / max_extent;
}

// OMPL's motion validator: its own discrete one, or ours (one of two modes)
enum class OmplMotionCheck { kOmplDiscrete, kOurSamples, kOurHierarchical };

Run run_ompl(const Problem& p, Instance& inst, OmplMotionCheck mode) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(kNumJoints);
  const planners::RrtOptions o = our_options(true);
  ob::RealVectorBounds bounds(kNumJoints);
  for (int i = 0; i < kNumJoints; ++i) {
    bounds.setLow(i, o.lower[i]);
    bounds.setHigh(i, o.upper[i]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<OmplChecker>(si, inst.checker));
  if (mode == OmplMotionCheck::kOmplDiscrete) {
    si->setStateValidityCheckingResolution(equivalent_resolution(inst.checker.arm(), space->getMaximumExtent()));
  } else {
    si->setMotionValidator(
        std::make_shared<OmplMotion>(si, mode == OmplMotionCheck::kOurSamples ? inst.motion_discrete : inst.motion));
  }
  si->setup();
  ob::ScopedState<> start(space), goal(space);
  for (int i = 0; i < kNumJoints; ++i) {
    start[i] = p.start[i];
    goal[i] = p.goal[i];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setRange(o.range);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const uint64_t c0 = inst.checker.checks();
  const double t0 = cpu_seconds();
  const ob::PlannerStatus st = planner->solve(ob::timedPlannerTerminationCondition(kOmplTimeLimit));
  Run r;
  r.seconds = cpu_seconds() - t0;
  r.solved = st == ob::PlannerStatus::EXACT_SOLUTION;
  r.checks = inst.checker.checks() - c0;
  return r;
}

Run run_ours(const Problem& p, Instance& inst, uint64_t seed, bool direct, bool discrete) {
  std::mt19937_64 rng(seed);
  const double t0 = cpu_seconds();
  const planners::RrtResult r = planners::rrt_connect(p.start, p.goal, inst.checker,
                                                      discrete ? inst.motion_discrete : inst.motion, our_options(direct), rng);
  return {r.status == planners::RrtStatus::kSolved, cpu_seconds() - t0, r.stats.checks};
}

void BM_Plan(benchmark::State& state, const std::string& planner, int index) {
  const Problem& p = setup().problems[index];
  Instance inst(setup(), p);
  int k = 0, solved = 0;
  uint64_t checks = 0;
  for (auto _ : state) {
    const uint64_t seed = 1000 + k++;
    Run r;
    if (planner == "ompl_discrete") {
      r = run_ompl(p, inst, OmplMotionCheck::kOmplDiscrete);
    } else if (planner == "ompl_our_samples") {
      r = run_ompl(p, inst, OmplMotionCheck::kOurSamples);
    } else if (planner == "ompl_hierarchical") {
      r = run_ompl(p, inst, OmplMotionCheck::kOurHierarchical);
    } else {
      r = run_ours(p, inst, seed, planner != "ours_no_direct", planner == "ours_discrete");
    }
    state.SetIterationTime(r.seconds);
    g_runs[planner].push_back(r);
    solved += r.solved;
    checks += r.checks;
  }
  state.counters["success"] = static_cast<double>(solved) / k;
  state.counters["checks"] = static_cast<double>(checks) / k;
  state.SetLabel(p.name);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

// the aggregate over all problems and seeds; failures count at their time
struct Summary {
  size_t runs = 0;
  double success = 0.0, median_ms = 0.0, p95_ms = 0.0, checks_per_s = 0.0, median_checks = 0.0,
         p95_checks = 0.0, us_per_check = 0.0;
};
Summary summarize(const std::vector<Run>& runs) {
  std::vector<double> t, c;
  double total = 0.0, checks = 0.0;
  int solved = 0;
  for (const Run& r : runs) {
    t.push_back(r.seconds);
    c.push_back(static_cast<double>(r.checks));
    total += r.seconds;
    checks += static_cast<double>(r.checks);
    solved += r.solved;
  }
  Summary s;
  s.runs = runs.size();
  s.success = runs.empty() ? 0.0 : static_cast<double>(solved) / runs.size();
  s.median_ms = 1e3 * percentile(t, 0.5);
  s.p95_ms = 1e3 * percentile(t, 0.95);
  s.checks_per_s = total > 0 ? checks / total : 0.0;
  // configuration checks per run: the machine-independent cost
  s.median_checks = percentile(c, 0.5);
  s.p95_checks = percentile(c, 0.95);
  s.us_per_check = checks > 0 ? 1e6 * total / checks : 0.0;
  return s;
}

void BM_Summary(benchmark::State& state, const std::string& planner) {
  const Summary s = summarize(g_runs[planner]);
  for (auto _ : state) benchmark::DoNotOptimize(s);
  state.counters["runs"] = static_cast<double>(s.runs);
  state.counters["success_rate"] = s.success;
  state.counters["median_ms"] = s.median_ms;
  state.counters["p95_ms"] = s.p95_ms;
  state.counters["checks_per_s"] = s.checks_per_s;
  state.counters["median_checks"] = s.median_checks;
  state.counters["p95_checks"] = s.p95_checks;
  state.counters["us_per_check"] = s.us_per_check;
}

// the closing table: every planner that ran, its median against the anchor's
void print_table(const std::vector<std::string>& planners, const std::string& anchor) {
  const Summary a = summarize(g_runs[anchor]);
  if (a.runs == 0) return;
  std::printf("\n%-18s %7s %9s %9s %11s %9s %9s %13s\n", "planner", "success", "median_ms", "p95_ms", "checks/s",
              "med_chk", "us/check", "median/anchor");
  for (const std::string& p : planners) {
    const Summary s = summarize(g_runs[p]);
    if (s.runs == 0) continue;
    std::printf("%-18s %6.1f%% %9.3f %9.3f %11.3g %9.0f %9.3f %13.3f\n", p.c_str(), 100.0 * s.success, s.median_ms,
                s.p95_ms, s.checks_per_s, s.median_checks, s.us_per_check, s.median_ms / a.median_ms);
  }
  std::printf("anchor: %s; machine: %s\n", anchor.c_str(), machine().c_str());
}

// the configuration check alone on the game scene: configurations drawn from
// the problems' straight start-goal segments and from uniform samples, fixed seed
void BM_ConfigurationCheck(benchmark::State& state, bool uniform, planners::CheckPath path) {
  const Setup& s = setup();
  std::vector<std::unique_ptr<Instance>> inst;
  for (const Problem& p : s.problems) {
    inst.push_back(std::make_unique<Instance>(s, p));
    inst.back()->checker.set_path(path);
  }
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), unit(0.0, 1.0);
  std::vector<std::pair<int, JointVector>> qs;
  for (int k = 0; k < 4096; ++k) {
    const int i = static_cast<int>(k % s.problems.size());
    JointVector q;
    if (uniform) {
      for (int j = 0; j < kNumJoints; ++j) q[j] = u(rng);
    } else {
      q = s.problems[i].start + unit(rng) * (s.problems[i].goal - s.problems[i].start);
    }
    qs.push_back({i, q});
  }
  size_t k = 0;
  int valid = 0;
  for (auto _ : state) {
    const auto& [i, q] = qs[k++ & 4095];
    valid += inst[i]->checker.is_valid(q);
  }
  state.counters["valid_fraction"] = static_cast<double>(valid) / std::max<size_t>(k, 1);
}

// both paths in one run, alternating blocks of the segment configurations:
// per path the median block's CPU time per check, and the ratio
void BM_CheckPaths(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<std::unique_ptr<Instance>> inst;
  for (const Problem& p : s.problems) inst.push_back(std::make_unique<Instance>(s, p));
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::pair<int, JointVector>> qs;
  for (int k = 0; k < 1024; ++k) {
    const int i = static_cast<int>(k % s.problems.size());
    qs.push_back({i, s.problems[i].start + unit(rng) * (s.problems[i].goal - s.problems[i].start)});
  }
  const std::vector<planners::CheckPath> paths = planners::cpu_has_avx2()
                                                     ? std::vector<planners::CheckPath>{planners::CheckPath::kScalar, planners::CheckPath::kAvx2}
                                                     : std::vector<planners::CheckPath>{planners::CheckPath::kScalar};
  std::vector<std::vector<double>> ns(paths.size());
  int valid[2] = {0, 0};
  for (auto _ : state) {
    for (size_t p = 0; p < paths.size(); ++p) {
      for (auto& in : inst) in->checker.set_path(paths[p]);
      const double t0 = cpu_seconds();
      for (const auto& [i, q] : qs) valid[p] += inst[i]->checker.is_valid(q);
      ns[p].push_back(1e9 * (cpu_seconds() - t0) / qs.size());
    }
  }
  for (auto& in : inst) in->checker.set_path(planners::best_check_path());
  state.counters["scalar_ns"] = percentile(ns[0], 0.5);
  if (paths.size() > 1) {
    state.counters["avx2_ns"] = percentile(ns[1], 0.5);
    state.counters["avx2_over_scalar"] = percentile(ns[1], 0.5) / percentile(ns[0], 0.5);
    state.counters["same_answers"] = valid[0] == valid[1];
  }
}

}  // namespace
}  // namespace jenga::bench

int main(int argc, char** argv) {
  using namespace jenga::bench;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("machine", machine());
  benchmark::AddCustomContext("problems", std::to_string(setup().problems.size()));
  benchmark::AddCustomContext("motion_margin_m", std::to_string(kMargin));
  // the configuration check on both paths side by side: the scalar one is the anchor
  for (const bool uniform : {false, true}) {
    const std::string set = uniform ? "check/uniform_configs" : "check/segment_configs";
    benchmark::RegisterBenchmark((set + "/scalar").c_str(), BM_ConfigurationCheck, uniform, jenga::planners::CheckPath::kScalar);
    if (jenga::planners::cpu_has_avx2())
      benchmark::RegisterBenchmark((set + "/avx2").c_str(), BM_ConfigurationCheck, uniform, jenga::planners::CheckPath::kAvx2);
  }
  benchmark::RegisterBenchmark("check/paths", BM_CheckPaths)->Iterations(400);
  const std::vector<std::string> planners = {"ours",          "ours_discrete",    "ours_no_direct",
                                             "ompl_discrete", "ompl_our_samples", "ompl_hierarchical"};
  for (const std::string& planner : planners) {
    for (size_t i = 0; i < setup().problems.size(); ++i)
      benchmark::RegisterBenchmark(("plan/" + planner + "/" + std::to_string(i)).c_str(), BM_Plan, planner, static_cast<int>(i))
          ->Iterations(kRuns)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("summary/" + planner).c_str(), BM_Summary, planner)->Iterations(1);
  }
  benchmark::RunSpecifiedBenchmarks();
  print_table(planners, "ompl_discrete");
  benchmark::Shutdown();
  return 0;
}
