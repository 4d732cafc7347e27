// The planner's view of the world, after OMPL's StateValidityChecker and
// MotionValidator: planners/ algorithms see these interfaces only, never the
// collision model or the physics behind them (STYLE.md, DESIGN.md "Layers").
#pragma once

#include <cstdint>

#include "robots/types.h"

namespace jenga::planners {

// is one configuration admissible (in limits, free of collision)?
class ValidityChecker {
 public:
  virtual ~ValidityChecker() = default;
  virtual bool is_valid(const JointVector& q) const = 0;
  // number of configuration checks answered so far (a statistic)
  uint64_t checks() const { return checks_; }
  void reset_checks() const { checks_ = 0; }

 protected:
  void count_check() const { ++checks_; }

 private:
  mutable uint64_t checks_ = 0;
};

// is the straight joint-space segment a -> b admissible? As in OMPL, `a` is
// assumed valid already (it is a tree node); `b` is checked.
class MotionValidator {
 public:
  virtual ~MotionValidator() = default;
  virtual bool check_motion(const JointVector& a, const JointVector& b) const = 0;
  // number of segments answered so far (a statistic)
  uint64_t motions() const { return motions_; }
  void reset_motions() const { motions_ = 0; }

 protected:
  void count_motion() const { ++motions_; }

 private:
  mutable uint64_t motions_ = 0;
};

// everything is valid: for tests of the algorithms without any geometry
class AllValidChecker final : public ValidityChecker {
 public:
  bool is_valid(const JointVector&) const override {
    count_check();
    return true;
  }
};

class AllValidMotion final : public MotionValidator {
 public:
  bool check_motion(const JointVector&, const JointVector&) const override {
    count_motion();
    return true;
  }
};

}  // namespace jenga::planners
