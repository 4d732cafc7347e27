// API tests of lab mode (issue 9) and of /api/ik and /api/plan (issue 7): a
// real runtime (physics, renderer, planner worker) on a small tower, the
// server bound to any free port, an httplib client. The simulation runs as
// fast as it can (no wall-clock pacing); waits poll the state with a bound.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "robots/kinematics.h"
#include "robots/model_io.h"
#include "web/server.h"
// after Eigen: glibc's resolv.h (through httplib) defines _res, a name Eigen uses
#include <httplib.h>

namespace jenga::web {
namespace {

using nlohmann::json;

// the servo holds a reference at rest to a fraction of a milliradian
constexpr double kServoTolerance = 1e-3;  // rad
// FK of a closed-form solution reproduces the target to rounding (ik.h verifies at 1e-9)
constexpr double kFkTolerance = 1e-7;  // m
// how long a wait may poll before the test gives up (a bound, never an assertion on speed)
constexpr auto kPatience = std::chrono::seconds(60);

class LabTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        std::filesystem::temp_directory_path() / ("jenga_lab_test_" + std::to_string(::getpid()));
    RuntimeOptions ro;
    ro.levels = 4;
    ro.sessions_dir = dir_.string();
    ro.stream_width = 320;
    ro.stream_height = 240;
    ro.real_time = false;
    runtime_ = new GameRuntime(default_arm_model(), default_scene_def(), ro);
    ServerOptions so;
    so.port = 0;
    server_ = new Server(*runtime_, so);
    ASSERT_GT(server_->bind(), 0);
    runtime_->start();
    thread_ = new std::thread([] { server_->listen(); });
    httplib::Client c("127.0.0.1", server_->port());
    for (int i = 0; i < 200 && !c.Get("/api/state"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  static void TearDownTestSuite() {
    server_->stop();
    thread_->join();
    runtime_->stop();
    delete thread_;
    delete server_;
    delete runtime_;
    std::filesystem::remove_all(dir_);
  }

  static httplib::Client client() {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(20, 0);
    return c;
  }
  static httplib::Result post(const std::string& path, const json& body) {
    return client().Post(path.c_str(), body.dump(), "application/json");
  }
  static std::string code_of(const httplib::Result& r) {
    if (!r) return "no answer";
    const json j = json::parse(r->body, nullptr, false);
    if (j.is_discarded() || !j.contains("error"))
      return "not a JSON error: " + r->body.substr(0, 80);
    return j["error"]["code"];
  }
  static std::string message_of(const httplib::Result& r) {
    const json j = json::parse(r->body, nullptr, false);
    return j.is_discarded() ? "" : j["error"].value("message", "");
  }
  static json get(const std::string& path) {
    auto r = client().Get(path.c_str());
    EXPECT_TRUE(r);
    return r ? json::parse(r->body) : json();
  }
  static JointVector joints(const json& j) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = j[i].get<double>();
    return q;
  }
  static JointVector arm_q(int arm) { return joints(get("/api/state")["arms"][arm]["joints"]); }
  // polls until `done` holds, at most kPatience
  template <class F>
  static bool wait_for(F done) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < kPatience) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  static bool arm_at(int arm, const JointVector& q) {
    const json s = get("/api/state");
    return (joints(s["arms"][arm]["joints"]) - q).cwiseAbs().maxCoeff() < kServoTolerance &&
           s["arms"][arm]["phase"] == "idle";
  }
  static json wait_plan(uint64_t id, bool execution) {
    json j;
    wait_for([&] {
      j = get("/api/plans/" + std::to_string(id));
      return j["status"] == "done" && (!execution || j["execution"] != "pending");
    });
    return j;
  }
  static json to_json(const JointVector& q) {
    return std::vector<double>(q.data(), q.data() + kNumJoints);
  }
  // a pose of the wrist joints only: clear of the tower and the table
  static JointVector wrist_move(JointVector q, double d) {
    q[4] += 0.5 * d;
    q[5] -= d;
    return q;
  }

  static inline std::filesystem::path dir_;
  static inline GameRuntime* runtime_ = nullptr;
  static inline Server* server_ = nullptr;
  static inline std::thread* thread_ = nullptr;
};

TEST_F(LabTest, JogValidatesItsInputNamingTheField) {
  auto r = post("/api/lab/jog", {{"arm", "elbow"}, {"joints", {0, 0, 0, 0, 0, 0}}});
  EXPECT_EQ(code_of(r), "unknown_arm");
  EXPECT_NE(message_of(r).find("arm"), std::string::npos);
  EXPECT_EQ(code_of(post("/api/lab/jog", {{"joints", {0, 0, 0, 0, 0, 0}}})), "bad_request");
  r = post("/api/lab/jog", {{"arm", "pusher"}, {"joints", {0, 0, 0, 0, 0}}});
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(message_of(r).find("joints: expected 6 numbers, got 5"), std::string::npos)
      << message_of(r);
  r = post("/api/lab/jog", {{"arm", "pusher"}, {"joints", {0, 0, "x", 0, 0, 0}}});
  EXPECT_NE(message_of(r).find("joints[2]"), std::string::npos) << message_of(r);
  // NaN is no JSON; a number too large for a double is not finite
  EXPECT_EQ(
      client()
          .Post("/api/lab/jog", R"({"arm":"pusher","joints":[NaN,0,0,0,0,0]})", "application/json")
          ->status,
      400);
  r = client().Post("/api/lab/jog", R"({"arm":"pusher","joints":[1e308,0,0,0,0,0]})",
                    "application/json");
  EXPECT_EQ(code_of(r), "out_of_limits");
  // a number JSON allows but a double cannot hold
  r = client().Post("/api/lab/jog", R"({"arm":"pusher","joints":[1e999,0,0,0,0,0]})",
                    "application/json");
  EXPECT_EQ(r->status, 400) << r->body;
  r = post("/api/lab/jog", {{"arm", "pusher"}, {"joint", 7}, {"value", 0.1}});
  EXPECT_EQ(code_of(r), "out_of_range");
  r = post("/api/lab/jog", {{"arm", "pusher"}, {"joint", 2}, {"value", 100.0}});
  EXPECT_EQ(code_of(r), "out_of_limits");
  EXPECT_NE(message_of(r).find("joint 2"), std::string::npos) << message_of(r);
  EXPECT_EQ(code_of(post("/api/lab/jog", {{"arm", "pusher"}, {"joint", 2}})), "bad_request");
  EXPECT_EQ(code_of(post("/api/lab/jog", {{"arm", "pusher"}})), "bad_request");
}

TEST_F(LabTest, AJogMovesTheArmThroughItsServos) {
  const JointVector q0 = arm_q(0);
  auto r = post("/api/lab/jog", {{"arm", "pusher"}, {"joint", 6}, {"value", q0[5] + 0.6}});
  ASSERT_EQ(r->status, 202) << r->body;
  JointVector goal = q0;
  goal[5] += 0.6;
  ASSERT_TRUE(wait_for([&] { return arm_at(0, goal); })) << arm_q(0).transpose();
  // and back, all six at once
  r = post("/api/lab/jog", {{"arm", "pusher"}, {"joints", to_json(q0)}});
  ASSERT_EQ(r->status, 202) << r->body;
  ASSERT_TRUE(wait_for([&] { return arm_at(0, q0); }));
}

TEST_F(LabTest, AJogThatWouldCollideIsRefusedInWords) {
  // a joint-2 swing that the planner's model says hits something (found, not assumed)
  const auto p = runtime_->published();
  const ArmScene scene = runtime_->arm_scene(ArmId::kPusher, p->snapshot);
  const JointVector q0 = p->snapshot.arms[0].joints.q;
  std::optional<JointVector> bad;
  for (double d : {0.5, -0.5, 1.0, -1.0, 1.5, -1.5, 2.0, -2.0}) {
    JointVector q = q0;
    q[1] += d;
    if (default_arm_model().within_limits(q) && scene.segment_collision(q0, q)) {
      bad = q;
      break;
    }
  }
  ASSERT_TRUE(bad.has_value()) << "no colliding joint-2 swing found from " << q0.transpose();
  const auto r = post("/api/lab/jog", {{"arm", "pusher"}, {"joints", to_json(*bad)}});
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(code_of(r), "collision");
  EXPECT_NE(message_of(r).find("would collide"), std::string::npos) << message_of(r);
  EXPECT_LT((arm_q(0) - q0).cwiseAbs().maxCoeff(), 0.01);
}

TEST_F(LabTest, OverlaysAreValidatedAndChangeThePicture) {
  auto c = client();
  const auto before = c.Get("/frame.png?width=320&height=240");
  ASSERT_TRUE(before);
  ASSERT_EQ(before->status, 200);
  const JointVector q = wrist_move(arm_q(1), 1.0);
  auto r = post("/api/lab/overlays", {{"ghosts", {{{"arm", "stacker"}, {"joints", to_json(q)}}}}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(json::parse(r->body)["ghosts"].size(), 1u);
  const auto ghost = c.Get("/frame.png?width=320&height=240");
  EXPECT_NE(before->body, ghost->body) << "the ghost did not change the picture";
  r = post("/api/lab/overlays", {{"spheres", {{"pusher", true}}}, {"screw_axes", true}});
  ASSERT_EQ(r->status, 200) << r->body;
  const json lab = get("/api/lab");
  EXPECT_EQ(lab["spheres"]["pusher"], true);
  EXPECT_EQ(lab["spheres"]["stacker"], false);
  EXPECT_EQ(lab["screw_axes"]["stacker"], true);
  const auto spheres = c.Get("/frame.png?width=320&height=240");
  EXPECT_NE(ghost->body, spheres->body) << "the spheres did not change the picture";

  r = post("/api/lab/overlays", {{"ghosts", {{{"arm", "stacker"}, {"joints", {0, 0, 0}}}}}});
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(message_of(r).find("ghosts[0].joints"), std::string::npos) << message_of(r);
  r = post("/api/lab/overlays", {{"ghosts", {{{"arm", "third"}, {"joints", to_json(q)}}}}});
  EXPECT_EQ(code_of(r), "unknown_arm");
  EXPECT_NE(message_of(r).find("ghosts[0].arm"), std::string::npos) << message_of(r);
  EXPECT_EQ(code_of(post("/api/lab/overlays", {{"spheres", {{"elbow", true}}}})), "unknown_arm");
  EXPECT_EQ(code_of(post("/api/lab/overlays", {{"spheres", "yes"}})), "bad_request");
  EXPECT_EQ(code_of(post("/api/lab/overlays", {{"trace", 987654}})), "unknown_plan");
  EXPECT_EQ(code_of(post("/api/lab/overlays", {{"colour", 1}})), "bad_request");
  // a bad request changes nothing
  EXPECT_EQ(get("/api/lab")["ghosts"].size(), 1u);
  ASSERT_EQ(post("/api/lab/overlays",
                 {{"ghosts", json::array()}, {"spheres", false}, {"screw_axes", false}})
                ->status,
            200);
  EXPECT_EQ(get("/api/lab")["ghosts"].size(), 0u);
}

TEST_F(LabTest, IkGivesEveryClosedFormSolutionAndNewton) {
  const json lab = get("/api/lab");
  const json pose = lab["arms"][0]["tool_pose_fk"];
  const JointVector q_now = joints(lab["arms"][0]["joints"]);
  auto r = post("/api/ik", {{"arm", "pusher"},
                            {"pose", {{"position", pose["position"]}, {"rpy", pose["rpy"]}}}});
  ASSERT_EQ(r->status, 200) << r->body;
  const json ik = json::parse(r->body);
  ASSERT_GE(ik["solutions"].size(), 1u);
  EXPECT_LE(ik["solutions"].size(), 8u);
  const ArmModel& model = default_arm_model();
  const SceneDef scene = default_scene_def();  // (a value: the arm below refers into it)
  const ArmDef& arm = scene.arms[0];
  const Eigen::Isometry3d X_FT = model.tool(arm.tool).X_FT;
  const Eigen::Isometry3d X_WT = arm.X_WB * fk(model, q_now, X_FT);
  bool found_current = false;
  for (const json& s : ik["solutions"]) {
    const JointVector q = joints(s["joints"]);
    const Eigen::Isometry3d X = arm.X_WB * fk(model, q, X_FT);
    EXPECT_LT((X.translation() - X_WT.translation()).norm(), kFkTolerance);
    EXPECT_LT((X.linear() - X_WT.linear()).norm(), kFkTolerance);
    EXPECT_TRUE(s["singular"].is_boolean());
    EXPECT_TRUE(s["collision_free"].is_boolean());
    if ((q - q_now).cwiseAbs().maxCoeff() < 1e-6) found_current = true;
  }
  EXPECT_TRUE(found_current) << "the current configuration is one of the solutions";
  ASSERT_TRUE(ik["nearest"].is_number());
  EXPECT_LT((joints(ik["solutions"][ik["nearest"].get<int>()]["joints"]) - q_now).norm(), 1e-6);
  EXPECT_EQ(ik["newton"]["converged"], true);
  EXPECT_GE(ik["newton"]["iterations"].get<int>(), 0);
  EXPECT_LT(ik["newton"]["error"].get<double>(), 1e-8);

  // the same pose as a 4x4 matrix in the base frame
  const Eigen::Isometry3d X_BT = arm.X_WB.inverse() * X_WT;
  json m = json::array();
  for (int i = 0; i < 4; ++i)
    m.push_back(
        {X_BT.matrix()(i, 0), X_BT.matrix()(i, 1), X_BT.matrix()(i, 2), X_BT.matrix()(i, 3)});
  r = post("/api/ik", {{"arm", "pusher"}, {"frame", "base"}, {"pose", {{"matrix", m}}}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(json::parse(r->body)["solutions"].size(), ik["solutions"].size());
}

TEST_F(LabTest, AnUnreachablePoseSaysHowFarOutsideItIs) {
  const auto r = post("/api/ik", {{"arm", "stacker"},
                                  {"pose", {{"position", {0.0, 0.0, 2.0}}, {"rpy", {0, 0, 0}}}}});
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(code_of(r), "unreachable");
  const json j = json::parse(r->body);
  EXPECT_GT(j["distance_outside"].get<double>(), 0.5);  // 2 m up, the UR3 reaches 0.5 m
  EXPECT_NE(message_of(r).find("mm outside the stacker's workspace"), std::string::npos)
      << message_of(r);
  EXPECT_EQ(j["newton"]["converged"], false);
}

TEST_F(LabTest, IkValidatesItsInput) {
  EXPECT_EQ(code_of(post("/api/ik", {{"arm", "pusher"}})), "bad_request");
  EXPECT_EQ(code_of(post("/api/ik", {{"arm", "x"}, {"pose", {{"position", {0, 0, 0}}}}})),
            "unknown_arm");
  auto r = post("/api/ik", {{"arm", "pusher"}, {"pose", {{"position", {0, 0}}}}});
  EXPECT_NE(message_of(r).find("pose.position"), std::string::npos) << message_of(r);
  r = post("/api/ik",
           {{"arm", "pusher"},
            {"pose", {{"matrix", {{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}}});
  EXPECT_EQ(code_of(r), "bad_pose");
  r = post("/api/ik",
           {{"arm", "pusher"},
            {"pose", {{"matrix", {{1, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}}});
  EXPECT_NE(message_of(r).find("pose.matrix[0]"), std::string::npos) << message_of(r);
  EXPECT_EQ(code_of(post(
                "/api/ik",
                {{"arm", "pusher"}, {"frame", "tool"}, {"pose", {{"position", {0.3, 0, 0.2}}}}})),
            "bad_request");
  EXPECT_EQ(code_of(post("/api/ik", {{"arm", "pusher"},
                                     {"pose", {{"position", {0.3, 0, 0.2}}}},
                                     {"seed_joints", {1}}})),
            "bad_request");
}

TEST_F(LabTest, APlanIsQueuedPlannedAndExecuted) {
  const JointVector q0 = arm_q(1);
  const JointVector goal = wrist_move(q0, 0.8);
  // plan only: the arm stays
  auto r = post("/api/plan",
                {{"arm", "stacker"}, {"goal", {{"joints", to_json(goal)}}}, {"execute", false}});
  ASSERT_EQ(r->status, 202) << r->body;
  const uint64_t id = json::parse(r->body)["plan"];
  json job = wait_plan(id, false);
  ASSERT_EQ(job["status"], "done");
  const json res = job["result"];
  ASSERT_EQ(res["ok"], true) << res.dump();
  EXPECT_GE(res["waypoints"].size(), 2u);
  EXPECT_LT((joints(res["waypoints"][0]) - q0).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT((joints(res["waypoints"].back()) - goal).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(res["duration"].get<double>(), 0.0);
  EXPECT_GT(res["stats"]["collision_checks"].get<int>(), 0);
  EXPECT_GE(res["trace"].size(), 2u);
  EXPECT_EQ(job["execution"], "not requested");
  EXPECT_LT((arm_q(1) - q0).cwiseAbs().maxCoeff(), 0.01);

  // plan and execute
  r = post(
      "/api/plan",
      {{"arm", "stacker"}, {"goal", {{"joints", to_json(goal)}}}, {"execute", true}, {"seed", 7}});
  ASSERT_EQ(r->status, 202) << r->body;
  job = wait_plan(json::parse(r->body)["plan"], true);
  ASSERT_EQ(job["execution"], "started") << job.dump();
  ASSERT_TRUE(wait_for([&] { return arm_at(1, goal); })) << arm_q(1).transpose();
  // its trace can be drawn
  EXPECT_EQ(post("/api/lab/overlays", {{"trace", job["id"]}})->status, 200);
  ASSERT_EQ(post("/api/lab/jog", {{"arm", "stacker"}, {"joints", to_json(q0)}})->status, 202);
  ASSERT_TRUE(wait_for([&] { return arm_at(1, q0); }));
}

TEST_F(LabTest, APlanIntoCollisionFailsInWords) {
  const auto p = runtime_->published();
  const ArmScene scene = runtime_->arm_scene(ArmId::kPusher, p->snapshot);
  const JointVector q0 = p->snapshot.arms[0].joints.q;
  std::optional<JointVector> bad;
  for (double d : {0.5, -0.5, 1.0, -1.0, 1.5, -1.5, 2.0, -2.0}) {
    JointVector q = q0;
    q[1] += d;
    if (default_arm_model().within_limits(q) && !scene.checker.is_valid(q)) {
      bad = q;
      break;
    }
  }
  ASSERT_TRUE(bad.has_value());
  const auto r = post(
      "/api/plan", {{"arm", "pusher"}, {"goal", {{"joints", to_json(*bad)}}}, {"execute", true}});
  ASSERT_EQ(r->status, 202);
  const json job = wait_plan(json::parse(r->body)["plan"], true);
  EXPECT_EQ(job["result"]["ok"], false);
  EXPECT_EQ(job["result"]["status"], "goal_in_collision");
  EXPECT_NE(job["result"]["message"].get<std::string>().find("the goal is in collision"),
            std::string::npos);
  EXPECT_EQ(job["execution"], "not started");
}

TEST_F(LabTest, APlanOutOfBudgetSaysNoPathInWords) {
  // a free goal whose straight segment from here collides: one RRT-Connect
  // iteration cannot go around the obstacle
  const auto p = runtime_->published();
  const ArmScene scene = runtime_->arm_scene(ArmId::kPusher, p->snapshot);
  const JointVector q0 = p->snapshot.arms[0].joints.q;
  std::optional<JointVector> detour;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> turn(-2.5, 2.5);
  for (int k = 0; k < 5000 && !detour; ++k) {
    JointVector q = q0;
    for (int i = 0; i < 3; ++i) q[i] += turn(rng);
    if (default_arm_model().within_limits(q) && scene.checker.is_valid(q) &&
        scene.segment_collision(q0, q))
      detour = q;
  }
  ASSERT_TRUE(detour.has_value()) << "no free goal behind an obstacle found";
  const auto r =
      post("/api/plan",
           {{"arm", "pusher"}, {"goal", {{"joints", to_json(*detour)}}}, {"max_iterations", 1}});
  ASSERT_EQ(r->status, 202);
  const json job = wait_plan(json::parse(r->body)["plan"], false);
  EXPECT_EQ(job["result"]["ok"], false);
  EXPECT_EQ(job["result"]["status"], "no_path") << job.dump();
  EXPECT_NE(job["result"]["message"].get<std::string>().find("no path"), std::string::npos);
  EXPECT_EQ(job["result"]["stats"]["iterations"], 1);
}

TEST_F(LabTest, PlanValidatesItsInput) {
  EXPECT_EQ(code_of(post("/api/plan", {{"arm", "pusher"}})), "bad_request");
  EXPECT_EQ(code_of(post("/api/plan", {{"arm", "pusher"}, {"goal", {{"joints", {1, 2}}}}})),
            "bad_request");
  EXPECT_EQ(
      code_of(post("/api/plan", {{"arm", "pusher"}, {"goal", {{"joints", {9, 9, 9, 9, 9, 9}}}}})),
      "out_of_limits");
  EXPECT_EQ(code_of(post("/api/plan", {{"arm", "pusher"},
                                       {"goal", {{"joints", {0, 0, 0, 0, 0, 0}}}},
                                       {"execute", "yes"}})),
            "bad_request");
  EXPECT_EQ(code_of(post("/api/plan", {{"arm", "pusher"},
                                       {"goal", {{"joints", {0, 0, 0, 0, 0, 0}}}},
                                       {"max_iterations", 0}})),
            "out_of_range");
  EXPECT_EQ(code_of(client().Get("/api/plans/123456")), "unknown_plan");
  EXPECT_EQ(code_of(client().Get("/api/plans/abc")), "unknown_plan");
}

TEST_F(LabTest, EveryLabRouteIsDescribed) {
  const json doc = get("/api/openapi.json");
  for (const auto& [path, method] :
       std::vector<std::pair<std::string, std::string>>{{"/api/ik", "post"},
                                                        {"/api/plan", "post"},
                                                        {"/api/plans/{id}", "get"},
                                                        {"/api/lab/jog", "post"},
                                                        {"/api/lab/overlays", "post"},
                                                        {"/api/lab", "get"},
                                                        {"/api/lab/pick", "get"}}) {
    ASSERT_TRUE(doc["paths"].contains(path)) << path;
    const json& op = doc["paths"][path][method];
    EXPECT_TRUE(op.contains("summary")) << path;
    EXPECT_TRUE(op.contains("responses")) << path;
    if (method == "post") {
      EXPECT_TRUE(op.contains("requestBody")) << path;
    }
  }
}

TEST_F(LabTest, PickFindsTheTableOrABlock) {
  const json centre = get("/api/lab/pick?x=160&y=120");
  EXPECT_TRUE(centre["on"] == "block" || centre["on"] == "table") << centre.dump();
  EXPECT_EQ(client().Get("/api/lab/pick?x=-4&y=0")->status, 422);
}

}  // namespace
}  // namespace jenga::web
