// Contacts and sleeping. Candidate pairs from the space are sorted by the
// geoms' creation order before contacts are made, so the solver sees the same
// constraints in the same order whatever the space's internal lists look like
// (they change with every dGeomMoved): that is what makes restore exact.
// Sleeping is per island (Box2D's rule): blocks connected by contacts fall
// asleep together once all of them have been still for `sleep_steps` steps.
// Where an arm acts, the blocks within `wake_ring` contacts of it stay awake
// (their load reaches the block pushed) and the farther ones may sleep one by
// one. A sleeping block touched by an arm, or by a block faster than
// `wake_speed`, wakes (ODE enables every body joined to an awake one); touched
// by a slower block it stays asleep and is ground for it (a one-sided
// contact), so the solver's slow creep of an awake tower does not spread.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "engine/physics/world_impl.h"

namespace jenga::physics_detail {

namespace {

const GeomTag& tag(dGeomID g) {
  return *static_cast<const GeomTag*>(dGeomGetData(g));
}

bool is_static(const GeomTag& t) {
  return t.kind == GeomKind::kTable || t.kind == GeomKind::kPedestal ||
         t.kind == GeomKind::kArmBase;
}
bool is_arm(const GeomTag& t) {
  return t.kind == GeomKind::kArmBase || t.kind == GeomKind::kArmLink || t.kind == GeomKind::kTool;
}

// may these two geoms touch at all this step?
bool wanted(const World::Impl& w, dGeomID a, dGeomID b) {
  const GeomTag& ta = tag(a);
  const GeomTag& tb = tag(b);
  if (is_static(ta) && is_static(tb)) return false;
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (ba && ba == bb) return false;
  if (is_arm(ta) && is_arm(tb) && ta.arm == tb.arm) {
    return !w.arms[static_cast<size_t>(ta.arm)]
                .self_skip[static_cast<size_t>(ta.link)][static_cast<size_t>(tb.link)];
  }
  // a held block does not collide with the arm holding it
  auto held_by = [&](const GeomTag& arm_tag, const GeomTag& block_tag) {
    return is_arm(arm_tag) && block_tag.kind == GeomKind::kBlock &&
           w.arms[static_cast<size_t>(arm_tag.arm)].held == block_tag.block;
  };
  if (held_by(ta, tb) || held_by(tb, ta)) return false;
  // nothing to do between sleeping blocks, or a sleeping block and the ground
  const bool awake_a = ba && dBodyIsEnabled(ba);
  const bool awake_b = bb && dBodyIsEnabled(bb);
  return awake_a || awake_b;
}

void add_pair(World::Impl& w, dGeomID a, dGeomID b) {
  if (!wanted(w, a, b)) return;
  if (tag(a).order > tag(b).order) std::swap(a, b);
  w.pairs.emplace_back(a, b);
}

// The candidate pairs of this step, as ODE's simple space finds them (every
// pair of geoms whose boxes overlap, not both on one body) less those that are
// never wanted, found without testing the pairs that cannot be: only a pair
// with a geom on an awake body is wanted (two sleeping blocks, or a sleeping
// block and the ground, are not collided), so each such geom is tested
// against every geom, and the ~1,500 sleeping pairs of a resting tower are not
// looked at. The same set as dSpaceCollide's (the pairs are sorted after), so
// the same contacts, step for step. (No geom here sets ODE's category or
// collide bits, nor is disabled: the simple space would let every pair
// through those tests.)
void candidate_pairs(World::Impl& w) {
  // (every geom is made with the world and none is removed: the list is
  // read once; a world that replaced a geom would have to clear it)
  const int n = dSpaceGetNumGeoms(w.space);
  if (static_cast<int>(w.geoms.size()) != n) {
    w.geoms.clear();
    for (int i = 0; i < n; ++i) w.geoms.push_back(dSpaceGetGeom(w.space, i));
    std::sort(w.geoms.begin(), w.geoms.end(), [](dGeomID a, dGeomID b) { return tag(a).order < tag(b).order; });
  }
  const auto count = static_cast<size_t>(n);
  w.geom_aabbs.resize(6 * count);
  w.geom_bodies.resize(count);
  w.geom_awake.resize(count);
  for (size_t i = 0; i < count; ++i) {
    dGeomGetAABB(w.geoms[i], &w.geom_aabbs[6 * i]);  // (ODE recomputes a moved geom's box)
    w.geom_bodies[i] = dGeomGetBody(w.geoms[i]);
    w.geom_awake[i] = w.geom_bodies[i] && dBodyIsEnabled(w.geom_bodies[i]);
  }
  for (size_t i = 0; i < count; ++i) {
    if (!w.geom_awake[i]) continue;
    const double* a = &w.geom_aabbs[6 * i];
    for (size_t j = 0; j < count; ++j) {
      if (j == i || (w.geom_awake[j] && j < i)) continue;  // (an awake pair once)
      const double* b = &w.geom_aabbs[6 * j];
      if (a[0] > b[1] || a[1] < b[0] || a[2] > b[3] || a[3] < b[2] || a[4] > b[5] || a[5] < b[4]) continue;
      if (w.geom_bodies[j] == w.geom_bodies[i]) continue;
      add_pair(w, w.geoms[i], w.geoms[j]);
    }
  }
}

const ContactDef& surface_for(const PhysicsDef& p, const GeomTag& a, const GeomTag& b) {
  const bool block_a = a.kind == GeomKind::kBlock, block_b = b.kind == GeomKind::kBlock;
  if (block_a && block_b) return p.block_block;
  if ((a.kind == GeomKind::kTool && block_b) || (b.kind == GeomKind::kTool && block_a))
    return p.tool_block;
  if (is_arm(a) || is_arm(b)) return p.arm_any;
  return p.block_table;
}

TouchKind touch_kind(const GeomTag& t) {
  switch (t.kind) {
    case GeomKind::kTable:
      return TouchKind::kTable;
    case GeomKind::kPedestal:
      return TouchKind::kPedestal;
    case GeomKind::kBlock:
      return TouchKind::kBlock;
    case GeomKind::kTool:
      return TouchKind::kTool;
    default:
      return TouchKind::kArmLink;
  }
}

double speed(dBodyID b) {
  const dReal* v = dBodyGetLinearVel(b);
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

void record_touch(World::Impl& w, const GeomTag& block, const GeomTag& other) {
  Touch t;
  t.block = BlockId{static_cast<uint32_t>(block.block)};
  t.other = touch_kind(other);
  if (other.kind == GeomKind::kBlock) t.other_block = BlockId{static_cast<uint32_t>(other.block)};
  t.arm = other.arm;
  t.link = other.link;
  w.touches.push_back(t);
}

}  // namespace

void collide(World::Impl& w) {
  const PhysicsDef& p = w.scene.physics;
  w.pairs.clear();
  w.tool_contacts.clear();
  w.touches.clear();
  candidate_pairs(w);
  std::sort(w.pairs.begin(), w.pairs.end(), [](const auto& x, const auto& y) {
    const int xa = tag(x.first).order, ya = tag(y.first).order;
    return xa != ya ? xa < ya : tag(x.second).order < tag(y.second).order;
  });
  std::vector<dContact> contacts(static_cast<size_t>(p.max_contacts));
  for (const auto& [a, b] : w.pairs) {
    const int n = dCollide(a, b, p.max_contacts, &contacts[0].geom, sizeof(dContact));
    if (n <= 0) continue;

    const GeomTag& ta = tag(a);
    const GeomTag& tb = tag(b);
    const ContactDef& s = surface_for(p, ta, tb);
    if (ta.kind == GeomKind::kBlock) record_touch(w, ta, tb);
    if (tb.kind == GeomKind::kBlock) record_touch(w, tb, ta);
    // a sleeping block touched by a slow awake block stays asleep and acts as
    // ground for it; a fast one (or an arm) wakes it through the joint
    dBodyID body_a = dGeomGetBody(a), body_b = dGeomGetBody(b);
    if (ta.kind == GeomKind::kBlock && tb.kind == GeomKind::kBlock) {
      const bool awake_a = dBodyIsEnabled(body_a), awake_b = dBodyIsEnabled(body_b);
      if (awake_a != awake_b && speed(awake_a ? body_a : body_b) < p.wake_speed) {
        if (awake_a)
          body_b = nullptr;
        else
          body_a = nullptr;
      }
    }
    const bool tool_block = (ta.kind == GeomKind::kTool && tb.kind == GeomKind::kBlock) ||
                            (tb.kind == GeomKind::kTool && ta.kind == GeomKind::kBlock);
    for (int i = 0; i < n; ++i) {
      dContact& c = contacts[static_cast<size_t>(i)];
      c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      if (s.bounce > 0.0) c.surface.mode |= dContactBounce;
      c.surface.mu = s.mu;
      c.surface.bounce = s.bounce;
      c.surface.bounce_vel = 0.01;
      c.surface.soft_erp = s.soft_erp;
      c.surface.soft_cfm = s.soft_cfm;
      dJointID j = dJointCreateContact(w.world, w.contact_group, &c);
      dJointAttach(j, body_a, body_b);
      if (tool_block) {
        // the tool's "feel": keep the force of every tool-block contact
        w.tool_contacts.push_back({});
        ToolContact& tc = w.tool_contacts.back();
        tc.tool_is_body1 = ta.kind == GeomKind::kTool;
        tc.arm = tc.tool_is_body1 ? ta.arm : tb.arm;
        dJointSetFeedback(j, &tc.fb);
      }
    }
  }
}

void read_contacts_after_step(World::Impl& w) {
  for (Arm& arm : w.arms) arm.tool_force_W.setZero();
  for (const ToolContact& tc : w.tool_contacts) {
    const dReal* f = tc.tool_is_body1 ? tc.fb.f1 : tc.fb.f2;
    w.arms[static_cast<size_t>(tc.arm)].tool_force_W += Eigen::Vector3d(f[0], f[1], f[2]);
  }
}

void update_sleep(World::Impl& w) {
  const PhysicsDef& p = w.scene.physics;
  const size_t n = w.blocks.size();
  // islands of blocks through the contacts of this step (union-find)
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), size_t{0});
  auto find = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<bool> pinned(n, false);  // touched or held by an arm: never sleeps
  for (const Touch& t : w.touches) {
    if (t.other == TouchKind::kBlock) parent[find(t.block.index)] = find(t.other_block.index);
    if (t.other == TouchKind::kArmLink || t.other == TouchKind::kTool) pinned[t.block.index] = true;
  }
  for (const Arm& arm : w.arms)
    if (arm.held >= 0) pinned[static_cast<size_t>(arm.held)] = true;

  // contact distance from the blocks an arm acts on (breadth first)
  constexpr int kFar = 1 << 20;
  std::vector<int> dist(n, kFar);
  std::vector<std::vector<size_t>> next(n);
  for (const Touch& t : w.touches)
    if (t.other == TouchKind::kBlock) {
      next[t.block.index].push_back(t.other_block.index);
      next[t.other_block.index].push_back(t.block.index);
    }
  std::queue<size_t> open;
  for (size_t i = 0; i < n; ++i)
    if (pinned[i]) {
      dist[i] = 0;
      open.push(i);
    }
  while (!open.empty()) {
    const size_t i = open.front();
    open.pop();
    for (size_t j : next[i])
      if (dist[j] == kFar) {
        dist[j] = dist[i] + 1;
        open.push(j);
      }
  }

  // a sleeping block does not feel its support go: it would stay where it
  // was, in the air, until something woke it, and then the whole column
  // above would drop at once. So a sleeping block wakes when a block that
  // touched it in the last step is still awake but touches it no more (the
  // support that slid or sank away; sleeping pairs are not collided, so a
  // toucher that fell asleep is no loss)
  std::vector<std::vector<uint32_t>> touchers(n);
  for (const Touch& t : w.touches)
    if (t.other == TouchKind::kBlock && !dBodyIsEnabled(w.blocks[t.block.index].body) &&
        dBodyIsEnabled(w.blocks[t.other_block.index].body))
      touchers[t.block.index].push_back(t.other_block.index);
  for (size_t i = 0; i < n; ++i) {
    Block& b = w.blocks[i];
    std::vector<uint32_t>& now = touchers[i];
    std::sort(now.begin(), now.end());
    now.erase(std::unique(now.begin(), now.end()), now.end());
    if (!dBodyIsEnabled(b.body)) {
      for (uint32_t j : b.awake_touchers)
        if (dBodyIsEnabled(w.blocks[j].body) && !std::binary_search(now.begin(), now.end(), j)) {
          dBodyEnable(b.body);
          b.idle_steps = 0;
          break;
        }
    }
    b.awake_touchers = dBodyIsEnabled(b.body) ? std::vector<uint32_t>{} : std::move(now);
  }

  // the ring around an arm's contact is awake, so that the load of the
  // levels above it reaches the block being pushed (a tight block feels it)
  for (size_t i = 0; i < n; ++i)
    if (dist[i] <= p.wake_ring && !dBodyIsEnabled(w.blocks[i].body)) {
      dBodyEnable(w.blocks[i].body);
      w.blocks[i].idle_steps = 0;
    }

  // an island may sleep when every awake block in it has been slow long enough
  std::vector<bool> island_ready(n, true);
  for (size_t i = 0; i < n; ++i) {
    Block& b = w.blocks[i];
    if (!dBodyIsEnabled(b.body)) continue;
    const dReal* v = dBodyGetLinearVel(b.body);
    const dReal* a = dBodyGetAngularVel(b.body);
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const double a2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    const dReal* pos = dBodyGetPosition(b.body);
    const dReal* q = dBodyGetQuaternion(b.body);
    const Eigen::Vector3d p_now(pos[0], pos[1], pos[2]);
    const Eigen::Quaterniond q_now(q[0], q[1], q[2], q[3]);
    const bool still = (p_now - b.anchor_pos).norm() <= p.sleep_distance &&
                       b.anchor_quat.angularDistance(q_now) <= p.sleep_angle;
    const bool slow =
        v2 <= p.sleep_linear * p.sleep_linear && a2 <= p.sleep_angular * p.sleep_angular;
    if (still && slow && b.idle_steps > 0) {
      ++b.idle_steps;
    } else {
      // a new window starts here
      b.idle_steps = 1;
      b.anchor_pos = p_now;
      b.anchor_quat = q_now;
    }
    if (b.idle_steps < p.sleep_steps || pinned[i]) island_ready[find(i)] = false;
  }
  for (size_t i = 0; i < n; ++i) {
    Block& b = w.blocks[i];
    if (!dBodyIsEnabled(b.body)) continue;
    // where an arm acts, blocks beyond the wake ring may sleep one by one
    // (they then act as ground for slow neighbours, see collide): a push
    // does not keep the whole tower awake, where the solver would let it creep
    const bool far_and_still =
        dist[i] != kFar && dist[i] > p.wake_ring && b.idle_steps >= p.sleep_steps;
    if (!island_ready[find(i)] && !far_and_still) continue;
    // asleep at rest: the small residual velocity would kick it on waking
    dBodySetLinearVel(b.body, 0, 0, 0);
    dBodySetAngularVel(b.body, 0, 0, 0);
    dBodyDisable(b.body);
    b.idle_steps = 0;  // a woken block starts a new window
  }
}

}  // namespace jenga::physics_detail
