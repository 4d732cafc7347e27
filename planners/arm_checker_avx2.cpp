// The SIMD path of ArmChecker's world test: four of a body's spheres at once
// (AVX2 lanes), against the big boxes, down the box tree as one packet (a lane
// leaves the packet where its own sphere misses a node, as the scalar descent
// would skip it) and against the other arms' spheres. Each lane does the
// scalar path's arithmetic operation for operation and in the same order
// (Eigen's order: a Matrix3d * Vector3d sums rows 0 and 1 left to right and
// row 2 as a0 + (a1 + a2); a squaredNorm is (x x + y y) + z z), with no fused
// multiply-add (this file is built with -ffp-contract=off, and the target is
// avx2 alone), so every sphere-box and sphere-sphere test gives the scalar
// answer bit for bit. Only the order in which hits are found differs, which a
// yes/no does not see. Selected at run time (cpu_has_avx2); nothing else in
// the build assumes AVX2.
#include "planners/arm_checker_detail.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define JENGA_AVX2 __attribute__((target("avx2")))
#define JENGA_AVX2_INLINE __attribute__((target("avx2"), always_inline)) inline
#endif

namespace jenga::planners {

#if defined(JENGA_AVX2)

namespace {

using detail::kPartsPad;

// four spheres, one per lane
struct Lanes4 {
  __m256d x, y, z, r2;
};

JENGA_AVX2_INLINE __m256d squared_norm(__m256d x, __m256d y, __m256d z) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y)),
                       _mm256_mul_pd(z, z));
}

JENGA_AVX2_INLINE __m256d bcast(double v) {
  return _mm256_set1_pd(v);
}

// per lane, collision_world.cpp's aabb_distance2(lo, hi, c)
JENGA_AVX2_INLINE __m256d aabb_distance2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                         const Lanes4& s) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d dx = _mm256_max_pd(
      _mm256_max_pd(_mm256_sub_pd(bcast(lo.x()), s.x), _mm256_sub_pd(s.x, bcast(hi.x()))), zero);
  const __m256d dy = _mm256_max_pd(
      _mm256_max_pd(_mm256_sub_pd(bcast(lo.y()), s.y), _mm256_sub_pd(s.y, bcast(hi.y()))), zero);
  const __m256d dz = _mm256_max_pd(
      _mm256_max_pd(_mm256_sub_pd(bcast(lo.z()), s.z), _mm256_sub_pd(s.z, bcast(hi.z()))), zero);
  return squared_norm(dx, dy, dz);
}

// bit k set where lane k's a < b, as the scalar `<` (false on NaN)
JENGA_AVX2_INLINE int less(__m256d a, __m256d b) {
  return _mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_LT_OQ));
}
// bit k set where !(a >= b), as the scalar `continue` on `>=` (true on NaN)
JENGA_AVX2_INLINE int not_ge(__m256d a, __m256d b) {
  return _mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_NGE_UQ));
}

}  // namespace

struct ArmCheckerAvx2 {
  using FlatBox = CollisionWorld::FlatBox;
  using Node = CollisionWorld::Node;

  // lanes whose sphere overlaps the box: CollisionWorld::sphere_box
  JENGA_AVX2_INLINE static int sphere_box(const FlatBox& b, const Lanes4& s) {
    if (b.aligned) return less(aabb_distance2(b.lo, b.hi, s), s.r2);
    // p = R_OW (c - centre), Eigen's row order; then (|p| - h) clamped at 0
    const Eigen::Matrix3d& R = b.R_OW;
    const __m256d dx = _mm256_sub_pd(s.x, bcast(b.c.x()));
    const __m256d dy = _mm256_sub_pd(s.y, bcast(b.c.y()));
    const __m256d dz = _mm256_sub_pd(s.z, bcast(b.c.z()));
    const __m256d px = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(bcast(R(0, 0)), dx), _mm256_mul_pd(bcast(R(0, 1)), dy)),
        _mm256_mul_pd(bcast(R(0, 2)), dz));
    const __m256d py = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(bcast(R(1, 0)), dx), _mm256_mul_pd(bcast(R(1, 1)), dy)),
        _mm256_mul_pd(bcast(R(1, 2)), dz));
    const __m256d pz = _mm256_add_pd(
        _mm256_mul_pd(bcast(R(2, 0)), dx),
        _mm256_add_pd(_mm256_mul_pd(bcast(R(2, 1)), dy), _mm256_mul_pd(bcast(R(2, 2)), dz)));
    const __m256d sign = bcast(-0.0), zero = _mm256_setzero_pd();
    const __m256d qx =
        _mm256_max_pd(_mm256_sub_pd(_mm256_andnot_pd(sign, px), bcast(b.h.x())), zero);
    const __m256d qy =
        _mm256_max_pd(_mm256_sub_pd(_mm256_andnot_pd(sign, py), bcast(b.h.y())), zero);
    const __m256d qz =
        _mm256_max_pd(_mm256_sub_pd(_mm256_andnot_pd(sign, pz), bcast(b.h.z())), zero);
    return less(squared_norm(qx, qy, qz), s.r2);
  }

  // the lanes of `live` whose sphere overlaps a box of the tree: the scalar
  // descent per lane, run as a packet (each entry carries the lanes still
  // inside its node); stops at the first hit if `any`, else once every lane has hit
  JENGA_AVX2_INLINE static int tree_hits(const CollisionWorld& w, const Lanes4& s, int live_in,
                                         bool any) {
    int hits = 0;
    if (!live_in) return 0;
    int node[64], live[64];
    int top = 0;
    node[top] = 0;
    live[top++] = live_in;
    while (top > 0) {
      --top;
      const Node& n = w.nodes_[node[top]];
      const int m = live[top] & ~hits & not_ge(aabb_distance2(n.lo, n.hi, s), s.r2);
      if (!m) continue;
      if (n.count > 0) {
        for (int i = n.first; i < n.first + n.count; ++i)
          hits |= sphere_box(w.flat_[w.order_[i]], s) & m;
        if (hits == live_in || (any && hits)) return hits;
      } else {
        node[top] = n.left;
        live[top++] = m;
        node[top] = n.right;
        live[top++] = m;
      }
    }
    return hits;
  }

  // the per-body broadphase of world_scalar for four bodies at once (lane l
  // holds the bound of body first + l), each answer as lane bits: the box
  // parts (box_parts, the bound grown by kPartsPad): big box i when i >= 31
  // or big[i], the tree when tree; whether the bound itself meets a box of
  // its parts (first_box_hit): boxes; the other arms' groups it meets
  // (may_touch_arm, then arm_groups): groups[gi], any of them: arms
  static constexpr int kBigBits = 31;
  struct Broad {
    int big[kBigBits];
    int tree = 0, boxes = 0, arms = 0;
    int groups[64];
  };
  JENGA_AVX2_INLINE static void broadphase(const CollisionWorld& w,
                                           const std::array<Ball, kNumBodies>& bound, int first,
                                           Broad& out) {
    const Ball& b0 = bound[first];
    const Ball& b1 = bound[first + 1];
    const Ball& b2 = bound[first + 2];
    const Ball& b3 = bound[first + 3];
    Lanes4 s;
    s.x = _mm256_setr_pd(b0.c.x(), b1.c.x(), b2.c.x(), b3.c.x());
    s.y = _mm256_setr_pd(b0.c.y(), b1.c.y(), b2.c.y(), b3.c.y());
    s.z = _mm256_setr_pd(b0.c.z(), b1.c.z(), b2.c.z(), b3.c.z());
    const __m256d r = _mm256_setr_pd(b0.r, b1.r, b2.r, b3.r);
    s.r2 = _mm256_mul_pd(r, r);
    // box parts; none for the base (body 0), which stands on the table
    const int movable = first == 0 ? 0xE : 0xF;
    const size_t nbig = w.big_.size();
    if (nbig >= static_cast<size_t>(kBigBits)) {
      for (int i = 0; i < kBigBits; ++i) out.big[i] = movable;
      out.tree = movable;
    } else {
      Lanes4 padded = s;
      const __m256d rp = _mm256_add_pd(r, bcast(kPartsPad));
      padded.r2 = _mm256_mul_pd(rp, rp);
      for (size_t i = 0; i < nbig; ++i)
        out.big[i] = sphere_box(w.flat_[w.big_[i]], padded) & movable;
      out.tree =
          w.nodes_.empty()
              ? 0
              : less(aabb_distance2(w.nodes_[0].lo, w.nodes_[0].hi, padded), padded.r2) & movable;
    }
    // does the bound itself meet a box of its parts?
    out.boxes = 0;
    for (size_t i = 0; i < nbig; ++i) {
      const int want = (i >= static_cast<size_t>(kBigBits) ? movable : out.big[i]) & ~out.boxes;
      if (want) out.boxes |= sphere_box(w.flat_[w.big_[i]], s) & want;
    }
    if (out.tree & ~out.boxes) out.boxes |= tree_hits(w, s, out.tree & ~out.boxes, false);
    // the other arms
    out.arms = 0;
    if (w.groups_.empty()) return;
    const __m256d sa = _mm256_add_pd(r, bcast(w.arms_bound_.r));
    const int near = less(squared_norm(_mm256_sub_pd(s.x, bcast(w.arms_bound_.c.x())),
                                       _mm256_sub_pd(s.y, bcast(w.arms_bound_.c.y())),
                                       _mm256_sub_pd(s.z, bcast(w.arms_bound_.c.z()))),
                          _mm256_mul_pd(sa, sa));
    if (!near) return;
    if (w.groups_.size() > 64) {
      out.arms = near;  // every group, as arm_groups answers ~0
      return;
    }
    for (size_t gi = 0; gi < w.groups_.size(); ++gi) {
      const CollisionWorld::ArmGroup& g = w.groups_[gi];
      const __m256d sg = _mm256_add_pd(r, bcast(g.bound.r));
      out.groups[gi] = near & less(squared_norm(_mm256_sub_pd(s.x, bcast(g.bound.c.x())),
                                                _mm256_sub_pd(s.y, bcast(g.bound.c.y())),
                                                _mm256_sub_pd(s.z, bcast(g.bound.c.z()))),
                                   _mm256_mul_pd(sg, sg));
      out.arms |= out.groups[gi];
    }
  }

  // does any lane's sphere overlap a box of body lane l's parts? first_box_hit per lane
  JENGA_AVX2_INLINE static bool box_hit(const CollisionWorld& w, const Lanes4& s, const Broad& bp,
                                        int l) {
    for (size_t i = 0; i < w.big_.size(); ++i)
      if ((i >= static_cast<size_t>(kBigBits) || (bp.big[i] >> l & 1)) &&
          sphere_box(w.flat_[w.big_[i]], s))
        return true;
    if (w.nodes_.empty() || !(bp.tree >> l & 1)) return false;
    return tree_hits(w, s, 0xF, true) != 0;
  }

  // does any lane's sphere (radius r) overlap another arm's sphere of the
  // groups body lane l meets? first_arm_hit per lane
  JENGA_AVX2_INLINE static bool arm_hit(const CollisionWorld& w, const Lanes4& s, __m256d r,
                                        const Broad& bp, int l) {
    const bool all = w.groups_.size() > 64;
    for (size_t gi = 0; gi < w.groups_.size(); ++gi) {
      if (!all && !(bp.groups[gi] >> l & 1)) continue;
      const CollisionWorld::ArmGroup& g = w.groups_[gi];
      const __m256d sb = _mm256_add_pd(r, bcast(g.bound.r));
      const int m = not_ge(squared_norm(_mm256_sub_pd(s.x, bcast(g.bound.c.x())),
                                        _mm256_sub_pd(s.y, bcast(g.bound.c.y())),
                                        _mm256_sub_pd(s.z, bcast(g.bound.c.z()))),
                           _mm256_mul_pd(sb, sb));
      if (!m) continue;
      for (int i = g.first; i < g.first + g.count; ++i) {
        const Ball& b = w.arm_balls_[i];
        const __m256d t = _mm256_add_pd(r, bcast(b.r));
        const __m256d d2 =
            squared_norm(_mm256_sub_pd(s.x, bcast(b.c.x())), _mm256_sub_pd(s.y, bcast(b.c.y())),
                         _mm256_sub_pd(s.z, bcast(b.c.z())));
        if (less(d2, _mm256_mul_pd(t, t)) & m) return true;
      }
    }
    return false;
  }

  // ArmChecker::world_scalar's yes/no: the bodies' broadphase four at a
  // time, then four spheres at a time for the bodies it lets through
  JENGA_AVX2 static bool world(const ArmChecker& c, const detail::Posed& posed) {
    const CollisionWorld& world = c.world_;
    const ArmSpheres& arm = c.arm_;
    const detail::SphereLanes& lanes = c.lanes_;
    static_assert(kNumBodies == 8, "two groups of four bodies");
    Broad broad[2];
    broadphase(world, posed.bound, 0, broad[0]);
    broadphase(world, posed.bound, 4, broad[1]);
    // the bodies the broadphase lets through, distal first
    const int active = (broad[1].boxes | broad[1].arms) << 4 | (broad[0].boxes | broad[0].arms);
    for (int b = kToolBody; b >= 0; --b) {
      if (!(active >> b & 1)) continue;
      const Broad& bp = broad[b / 4];
      const int l = b % 4;
      const bool boxes = bp.boxes >> l & 1;
      const bool arms = bp.arms >> l & 1;
      const int joints = arm.bodies[b].joints;
      const Eigen::Matrix3d& R = posed.f.R[joints];
      const Eigen::Vector3d& p = posed.f.p[joints];
      const __m256d g = bcast(c.inflation_ + posed.grow[b]);
      for (int k = lanes.first_group[b]; k < lanes.first_group[b + 1]; ++k) {
        const double* h =
            lanes.data.data() + static_cast<size_t>(k) * detail::SphereLanes::kGroupDoubles;
        const __m256d hx = _mm256_loadu_pd(h), hy = _mm256_loadu_pd(h + 4),
                      hz = _mm256_loadu_pd(h + 8);
        // R c + p in Eigen's order (rows 0, 1 left to right; row 2 as a0 + (a1 + a2))
        Lanes4 s;
        s.x = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(bcast(R(0, 0)), hx),
                                                        _mm256_mul_pd(bcast(R(0, 1)), hy)),
                                          _mm256_mul_pd(bcast(R(0, 2)), hz)),
                            bcast(p.x()));
        s.y = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(bcast(R(1, 0)), hx),
                                                        _mm256_mul_pd(bcast(R(1, 1)), hy)),
                                          _mm256_mul_pd(bcast(R(1, 2)), hz)),
                            bcast(p.y()));
        s.z = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(bcast(R(2, 0)), hx),
                                          _mm256_add_pd(_mm256_mul_pd(bcast(R(2, 1)), hy),
                                                        _mm256_mul_pd(bcast(R(2, 2)), hz))),
                            bcast(p.z()));
        const __m256d r = _mm256_add_pd(_mm256_loadu_pd(h + 12), g);
        s.r2 = _mm256_mul_pd(r, r);
        if (boxes && box_hit(world, s, bp, l)) return true;
        if (arms && arm_hit(world, s, r, bp, l)) return true;
      }
    }
    return false;
  }
};

bool ArmChecker::world_avx2(const detail::Posed& posed) const {
  return ArmCheckerAvx2::world(*this, posed);
}

#else

// no AVX2 here: set_path never selects this path (cpu_has_avx2 is false)
bool ArmChecker::world_avx2(const detail::Posed& posed) const {
  return world_scalar(posed).collision();
}

#endif

}  // namespace jenga::planners
