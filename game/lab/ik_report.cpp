#include "game/lab/ik_report.h"

#include <chrono>
#include <cmath>
#include <random>

#include "robots/kinematics.h"

namespace jenga::game {

namespace {
using Clock = std::chrono::steady_clock;
// two unwrapped solutions this close (rad) are the same one
constexpr double kSameSolution = 1e-9;
}  // namespace

IkReport ik_report(const ArmModel& model, const planners::ArmChecker& checker,
                   const IkReportInput& in) {
  IkReport report;

  // the time shown is the closed form's own (all solutions, each verified by
  // FK); the Jacobian SVD per solution for the table comes after
  const AnalyticIk ik(model);
  const auto t0 = Clock::now();
  AnalyticIkResult sols = ik.solve(in.X_BT, in.X_FT);
  report.closed_form_microseconds =
      std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  for (IkSolution& sol : sols.solutions)
    sol.sigma_min = min_singular_value(jacobian_space(model, sol.q));

  std::mt19937_64 rng(in.newton_seed);
  const auto t1 = Clock::now();
  const NewtonIkResult nr = ik_newton(model, in.X_BT, in.X_FT, in.q_seed, rng);
  NewtonReport& newton = report.newton;
  newton.microseconds = std::chrono::duration<double, std::micro>(Clock::now() - t1).count();
  newton.status = nr.status;
  newton.iterations = nr.iterations;
  newton.restarts = nr.restarts;
  newton.error = nr.status == IkStatus::kOk ? pose_error(in.X_BT, fk(model, nr.solution.q, in.X_FT))
                                            : nr.solution.residual;
  newton.start = in.q_seed;
  newton.message = nr.message;
  if (nr.status == IkStatus::kOk) {
    newton.q = nr.solution.q;
    newton.singular = nr.solution.singular;
  }

  report.status = sols.status;
  report.message = sols.message;
  report.distance_outside = sols.distance_outside;
  report.only_singular = sols.only_singular;
  if (sols.status == IkStatus::kInvalidInput || sols.status == IkStatus::kUnreachable)
    return report;

  for (IkSolution& s : sols.solutions) s.q = unwrap_near(model, s.q, in.q_current);
  // nearest_solution may shift its copy once more; the row is found by its joints
  std::vector<IkSolution> ordered = sols.solutions;
  const auto nearest = nearest_solution(model, ordered, in.q_current);
  for (size_t k = 0; k < sols.solutions.size(); ++k) {
    const IkSolution& s = sols.solutions[k];
    IkReportSolution row;
    row.q = s.q;
    row.singular = s.singular;
    row.singularity = s.singularity;
    row.sigma_min = s.sigma_min;
    row.residual = s.residual;
    row.in_limits = model.within_limits(s.q);
    const planners::CollisionReport hit = checker.first_collision(s.q);
    row.collision_free = !hit.collision();
    if (hit.collision()) row.collision = planners::describe(hit, model, checker.world());
    row.distance_from_current = (s.q - in.q_current).norm();
    report.solutions.push_back(std::move(row));
    if (nearest && (s.q - ordered[*nearest].q).norm() < kSameSolution) report.nearest = k;
  }
  return report;
}

}  // namespace jenga::game
