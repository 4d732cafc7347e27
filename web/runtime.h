// The server's runtime (DESIGN.md "Threads and data flow"):
//  - the sim thread owns the Game (and so the ODE world), applies queued
//    commands at step boundaries, steps at the fixed dt paced to real time,
//    and publishes an immutable snapshot after every few steps;
//  - the render thread renders the latest snapshot at the stream rate, only
//    while someone watches, encodes one JPEG and hands it to every viewer;
//  - HTTP threads read snapshots and enqueue commands. A command that a
//    client waits on (a select, a new game, a jog) is decided by the sim
//    thread at its next step boundary and the answer goes back to that
//    client: 202 means the game acts on it. The wait is bounded: a command
//    the sim thread has not taken by then is dropped, never applied.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "engine/imaging/image.h"
#include "engine/render/camera.h"
#include "engine/render/pick.h"
#include "game/game.h"
#include "game/hint_worker.h"
#include "planners/arm_spheres.h"
#include "web/hub.h"
#include "web/plan_jobs.h"
#include "web/playback.h"
#include "web/viewers.h"

namespace jenga {
class Renderer;
class JpegEncoder;
}  // namespace jenga

namespace jenga::web {

// how long a client waits for the sim thread to take its command (it takes
// commands at every step boundary; a step that plans may take most of a second)
inline constexpr std::chrono::milliseconds kDecisionWait{2000};
// (as a wait argument: the runtime's RuntimeOptions::decision_wait)
inline constexpr std::chrono::milliseconds kOptionsWait{-1};

struct RuntimeOptions {
  int levels = 18;
  uint64_t seed = 1;
  game::Mode mode = game::Mode::kOnePlayer;
  std::string sessions_dir = "sessions";  // every game is recorded here
  int stream_width = 960;
  int stream_height = 540;
  double stream_fps = 30.0;
  int jpeg_quality = 80;
  bool real_time = true;  // pace the simulation to the wall clock
  bool paused = false;    // apply commands but never step (tests comparing states)
  // how long a select, new game or jog waits to be taken by the sim thread
  // before it is dropped (503 sim_busy); tests of the decisions give it room
  std::chrono::milliseconds decision_wait = kDecisionWait;
  // the room's id in its session files' names ("" for the default room), so
  // that two rooms starting the same game in the same second do not collide
  std::string session_tag;
  size_t max_viewers = 256;  // viewers (tabs with an id) the room keeps at once
  bool lookahead = false;    // autoplay: the look-ahead opponent (issue 20) chooses from the hints
  int hint_threads = 2;      // the hints' forks at once (game/hint_worker.h)
  bool hint_low_priority = true;  // at the lowest priority (tests beside other tests turn it off)
  uint32_t viewer_epoch = 0;  // the last part of its viewer ids (web/viewers.h), 16 bits
};


// what HTTP threads read: the state after some step, never changed once made
struct Published {
  uint64_t seq = 0;
  uint64_t game_id = 0;         // changes with every new game
  WorldSnapshot snapshot;       // poses for the renderer and picking
  game::GameSnapshot game;      // the game's state (the selection policy's answers included)
  std::vector<BlockBox> boxes;  // the blocks as pick boxes
  std::string session_id;       // the recording's file name
  std::string recording_error;  // why the game is not recorded (a full disk, an unwritable folder); "" when it is
  double real_time_factor = 0.0;
  uint64_t state_hash = 0;      // the world's (World::state_hash) at this step
  uint64_t rest_key = 0;        // the world's World::rest_key at this step
  // the hints (issue 20): the room's switch, and the hints of this state
  // (forked from the tower as it rests now: their rest key is this one; the
  // exact state hash may have moved by an ulp since, see World::rest_key),
  // nullptr when there are none for it
  bool hints_on = false;
  bool lookahead = false;  // the look-ahead opponent plays (its hints stay on)
  std::shared_ptr<const game::HintSet> hints;

  // the hints' state (issue 20): "off", "waiting" (a turn is under way, the
  // tower is settling, the game is over: `why` says), "computing" or "ready"
  std::string hints_status(std::string* why = nullptr) const;
  // the state as REST JSON (web/codec.h), made on the first reader's thread
  // and kept: the sim thread never builds it
  const nlohmann::json& state_json() const;

 private:
  mutable std::once_flag state_once_;
  mutable nlohmann::json state_;
};

// the size of a picture stream: what a viewer asks, rounded to 16 px (so that
// tabs of nearly the same size share one render) and held within these limits
inline constexpr int kMinStreamSide = 160;
inline constexpr int kMaxStreamWidth = 1920, kMaxStreamHeight = 1080;
inline constexpr int kMaxStreamPixels = 1280 * 720;  // a bigger ask is scaled down to this area
struct StreamSize {
  int width = 0, height = 0;
};
StreamSize stream_size(int width, int height);

// the camera of a picture of the live game: the view's vertical field of view
// at 16:9 and wider, widened for a taller picture so that it shows at least
// what a 16:9 one does across (a phone's or a tall window's picture would
// otherwise cut the arms off at the sides)
Camera picture_camera(OrbitView view, int width, int height);

// one open picture stream: the render thread draws it with its viewer's view
// (or the room's default) at its size, and puts the frames in its hub
struct StreamSlot {
  std::string viewer;  // "" for a stream without a viewer (the default view)
  StreamSize size;
  FrameHub hub;
  // render thread only: what its latest frame showed
  uint64_t drawn_picture = 0, drawn_overlay = 0;  // GameRuntime's picture generation
  OrbitView drawn_view;
  Camera drawn_camera;
  const Playback* drawn_playback = nullptr;  // the recording it showed (nullptr: live)
  double drawn_t = -1;                       // s into it
  bool drawn = false;
  std::chrono::steady_clock::time_point last_drawn{};  // when its latest frame's drawing began
  // the renderer's canvas of the frames it is the first stream of (a view
  // drawn on a canvas of its own redraws only what changed); never 0
  uint64_t canvas = 0;
};

// a frame that went out (for picking with the camera of the frame a user clicked)
struct FrameRecord {
  uint64_t id = 0;
  Camera camera;
  std::shared_ptr<const Published> state;  // what it showed
  bool playback = false;  // it showed a recorded session, not the live game
};
// frames kept for picking: two seconds of several streams
inline constexpr size_t kKeptFrames = 512;

// who is in a room: its open streams and when a client last did something in
// it (a room nobody uses is closed, web/rooms.h)
struct Presence {
  std::atomic<int> pictures{0}, events{0};
  std::atomic<int64_t> last_used_ms{0};  // steady clock, ms
  void touch();
  double idle_seconds() const;
};

// the sim thread's answer to a command a client waits on
struct CommandAnswer {
  std::optional<game::CommandRefusal> refusal;  // nullopt: accepted, the game acts on it
  std::optional<game::Selection> selection;     // a select: the block taken, started or queued
  std::optional<JointVector> from;              // a jog: where the arm was when the move started

  static CommandAnswer refused(game::CommandRefusal r) {
    CommandAnswer a;
    a.refusal = std::move(r);
    return a;
  }
};


struct NewGameRequest {
  int levels = 18;
  uint64_t seed = 1;
  game::Mode mode = game::Mode::kOnePlayer;
  bool lookahead = false;  // autoplay: the look-ahead opponent
};

// what lab mode draws over the picture (issue 9)
struct LabOverlays {
  struct Ghost {
    ArmId arm = ArmId::kPusher;
    JointVector q = JointVector::Zero();
  };
  std::array<bool, kNumArms> spheres{};     // the planner's collision spheres at the arm's q
  std::array<bool, kNumArms> screw_axes{};  // lines through the joints along their axes
  std::vector<Ghost> ghosts;                // translucent arms (IK previews)
  bool trace = false;                       // the tool trace of plan `trace_plan`
  uint64_t trace_plan = 0;                  // 0: the latest plan
};
// at most this many ghosts at once (the closed form has up to 8 solutions per arm)
constexpr size_t kMaxGhosts = 16;

// what render_once's future holds when no render thread will draw the picture
struct RenderUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class GameRuntime {
 public:
  GameRuntime(const ArmModel& model, const SceneDef& scene, const RuntimeOptions& options);
  ~GameRuntime();
  GameRuntime(const GameRuntime&) = delete;
  GameRuntime& operator=(const GameRuntime&) = delete;

  void start();
  void stop();  // joins both threads; returns within a second

  std::shared_ptr<const Published> published() const;

  // commands, decided by the sim thread at the next step boundary. nullopt:
  // the sim thread did not take it within `wait`; it was dropped, nothing changed
  std::optional<CommandAnswer> select(uint32_t block, std::chrono::milliseconds wait = kOptionsWait);
  std::optional<CommandAnswer> new_game(const NewGameRequest& request,
                                        std::chrono::milliseconds wait = kOptionsWait);
  // lab mode: moves `arm` along `waypoints` (Game::move_arm; refusals come as
  // "refused" events, and for a plan as its execution state)
  void move_arm(ArmId arm, std::vector<JointVector> waypoints, uint64_t plan_id = 0);
  // lab mode: a straight joint move from where the arm is (on the sim thread)
  // to `target`, refused in words if the segment would collide or the arms
  // are the game's (a turn, the build); decided like a select
  std::optional<CommandAnswer> jog(ArmId arm, const JointVector& target,
                                   std::chrono::milliseconds wait = kOptionsWait);

  LabOverlays overlays() const;
  void set_overlays(const LabOverlays& overlays);
  // the room's hints switch (issue 20): while on, a worker tries every legal
  // block in forks of the physics whenever the tower is at rest between
  // turns; the picture colours the blocks by risk. Off by default, on for
  // the look-ahead opponent (which cannot turn it off: false is returned)
  bool set_hints(bool on);
  bool hints_on() const { return hints_on_.load(); }
  PlanJobs& plans() { return *plans_; }
  uint64_t latest_plan() const { return latest_plan_.load(); }
  void set_latest_plan(uint64_t id) { latest_plan_ = id; }
  // the planner's view of the published snapshot for `arm`
  ArmScene arm_scene(ArmId arm, const WorldSnapshot& snap) const;
  const planners::ArmSpheres& spheres(ArmId arm) const { return *spheres_[arm_index(arm)]; }
  const ArmModel& model() const { return model_; }

  // the room's default view: what a stream without a viewer, and every viewer
  // without a camera of its own, shows
  OrbitView view() const;
  void set_view(const OrbitView& view);
  Camera stream_camera() const;
  // the block under a pixel of the default stream, from the latest snapshot
  std::optional<BoxHit> pick(double x, double y) const;
  // the same on a snapshot the caller holds (its answer then speaks of the same state)
  std::optional<BoxHit> pick(const Published& p, double x, double y) const;

  // the room's viewers and their cameras (web/viewers.h)
  Viewers& viewers() { return viewers_; }
  const Viewers& viewers() const { return viewers_; }
  // what `viewer` sees ("" or unknown: the default view)
  OrbitView view_of(const std::string& viewer) const;
  // the camera of a viewer's picture: its view at its latest stream's size
  // (the default stream's size before it has opened one)
  Camera viewer_camera(const std::string& viewer) const;
  // the same at the size of the picture the client shows (a stream being
  // re-opened at a new size: the click is in the old picture)
  Camera viewer_camera(const std::string& viewer, StreamSize shown) const;
  // a frame that went out, while it is kept (kKeptFrames): its camera and state
  std::optional<FrameRecord> frame(uint64_t id) const;

  // a viewer watching a recorded session instead of the live game (issue 19,
  // web/playback.h): its stream draws the recording; nullptr: the live game
  std::shared_ptr<Playback> playback_of(const std::string& viewer) const;
  void set_playback(const std::string& viewer, std::shared_ptr<Playback> playback);
  // forgets the playbacks of viewers the room no longer has
  void forget_playbacks();

  // a picture stream opens: the render thread draws it from now on, until
  // close_stream; frames arrive in slot->hub
  std::shared_ptr<StreamSlot> open_stream(const std::string& viewer, StreamSize size);
  void close_stream(const std::shared_ptr<StreamSlot>& slot);
  // the renders of the stream's frames so far, and how many draws they served
  // (more draws than renders: viewers that share a view share its render)
  uint64_t renders() const { return renders_.load(); }
  uint64_t draws() const { return draws_.load(); }
  // frames sent again because nothing in the picture changed (a tower at rest)
  uint64_t repeats() const { return repeats_.load(); }
  // the share of a render's pixels drawn again, summed over the renders (in
  // millionths): a view drawn on its own canvas redraws what changed only
  uint64_t redrawn_ppm() const { return redrawn_ppm_.load(); }
  Presence& presence() { return presence_; }

  // one picture on the render thread (for /frame.jpg and /frame.png); waits
  // for the render thread (a frame's time), never for physics. The future
  // holds RenderUnavailable when no render thread will serve it: start() not
  // called, the renderer could not be made, or the render thread has ended
  // (stop(), or the frame hub closed by Server::stop()).
  std::future<Image> render_once(const OrbitView& view, int width, int height);

  FrameHub& frames() { return frames_; }
  EventHub& events() { return events_; }
  const RuntimeOptions& options() const { return options_; }
  const SceneDef& scene() const { return scene_; }
  double real_time_factor() const { return rtf_.load(); }

 private:
  // a command someone waits on: the sim thread takes it (or the waiter gives
  // up first, and it is dropped), then answers
  struct Pending {
    enum State { kWaiting, kTaken, kAbandoned };
    std::atomic<int> state{kWaiting};
    std::promise<CommandAnswer> answer;
    // the sim thread's claim; false when the waiter has given up
    bool take() {
      int expected = kWaiting;
      return state.compare_exchange_strong(expected, kTaken);
    }
  };
  struct Command {
    enum class Kind { kSelect, kNewGame, kMoveArm, kJog } kind = Kind::kSelect;
    uint32_t block = 0;
    NewGameRequest game;
    ArmId arm = ArmId::kPusher;
    std::vector<JointVector> waypoints;  // kMoveArm; kJog: the target alone
    uint64_t plan_id = 0;
    std::shared_ptr<Pending> pending;  // nullptr: nobody waits for the answer
  };
  struct RenderJob {
    OrbitView view;
    int width = 0, height = 0;
    std::promise<Image> done;
  };

  void sim_loop();
  void render_loop();
  // sim thread: starts, cancels or follows the hints' worker; the look-ahead
  // opponent's choice once its hints are ready
  void update_hints();
  bool hints_idle() const;  // between turns, the tower in the players' hands
  void make_game(const NewGameRequest& request);
  void publish();
  // the sim thread's decision on one command
  CommandAnswer apply(const Command& c);
  CommandAnswer apply_lab(const Command& c);
  void push_command(Command c);
  // enqueues `c` and waits for its answer (see select)
  std::optional<CommandAnswer> ask(Command c, std::chrono::milliseconds wait);
  // answers every command still queued (the sim thread has stopped)
  void refuse_queued(const std::string& why);
  SceneInput scene_input(const Published& p, const Camera& camera) const;
  void add_lab_overlays(const Published& p, SceneInput& in) const;

  const ArmModel& model_;
  SceneDef scene_;
  RuntimeOptions options_;
  std::unique_ptr<planners::ArmSpheres> spheres_[kNumArms];

  // sim thread only
  std::unique_ptr<game::Game> game_;
  uint64_t game_id_ = 0;
  std::string session_id_;
  std::string logged_recording_error_;  // sim thread: the recording error last written to the log
  size_t turns_seen_ = 0;
  std::string last_phase_;

  mutable std::mutex published_mutex_;
  std::shared_ptr<const Published> published_;
  uint64_t publish_seq_ = 0;

  std::mutex command_mutex_;
  std::condition_variable command_cv_;
  std::deque<Command> commands_;
  bool commands_closed_ = false;  // the sim thread has stopped: commands are refused at once

  mutable std::mutex view_mutex_;
  OrbitView view_;
  Viewers viewers_;
  mutable std::mutex playback_mutex_;
  std::map<std::string, std::shared_ptr<Playback>> playbacks_;  // by viewer
  Presence presence_;

  // the open picture streams (render_loop draws them) and the frames that went out
  mutable std::mutex streams_mutex_;
  std::vector<std::shared_ptr<StreamSlot>> streams_;
  std::deque<FrameRecord> sent_frames_;
  std::atomic<uint64_t> renders_{0}, draws_{0}, repeats_{0}, redrawn_ppm_{0};
  // render thread: what the live picture shows, apart from the camera and the
  // overlays. A new generation when the published state differs from the
  // last one in what is drawn (the bodies beyond the rest key's micrometre,
  // the highlights, the hints' colours, a new game); a frame of an unchanged
  // picture is sent again rather than drawn again
  struct PictureOf {
    uint64_t rest_key = 0, game_id = 0;
    std::vector<uint32_t> highlighted;
    bool hints_on = false;
    const void* hints = nullptr;
    bool operator==(const PictureOf&) const = default;
  };
  PictureOf picture_of_;
  uint64_t picture_gen_ = 0;
  uint64_t picture_generation(const Published& p);
  // a frame that went out, kept for picking (the last kKeptFrames)
  void record_sent(FrameRecord record);
  // render thread: draws what is due. On a tick of the stream rate, the
  // shared views' new frames and the unchanged pictures' frames sent again;
  // then, tick or not, the own view (a viewer's camera or recording) that has
  // waited longest, if it has no frame since the last tick (`ticked`). Own
  // views so take the time the shared views leave, up to the stream rate and
  // down to one frame in kMaxOwnViewWait periods, drawn on a tick if need be.
  // Returns whether it drew an own view (then another may be due at once).
  bool draw_streams(Renderer& renderer, JpegEncoder& encoder, uint64_t& frame_seq, bool tick,
                    std::chrono::steady_clock::time_point ticked);
  std::atomic<uint64_t> next_canvas_{1};
  // render thread: the canvases drawn on, dropped once their stream closes
  std::vector<uint64_t> drawn_canvases_;

  std::mutex render_mutex_;
  std::deque<std::shared_ptr<RenderJob>> render_jobs_;
  bool rendering_ = false;  // render_mutex_: the render thread runs (or starts), so a job will be served
  // the render thread's end: no more jobs, the queued ones fail with `why`
  void end_rendering(const std::string& why);

  FrameHub frames_;
  EventHub events_;
  mutable std::mutex overlay_mutex_;
  LabOverlays overlays_;
  std::atomic<uint64_t> overlay_seq_{0};  // changes with the overlays (the picture must be redrawn)
  std::atomic<uint64_t> latest_plan_{0};
  std::atomic<bool> hints_on_{false};
  std::atomic<bool> lookahead_{false};  // the game under way is the look-ahead opponent's
  std::unique_ptr<game::HintWorker> hint_worker_;  // made on first use
  // sim thread: the rest key seen last and for how many steps it has held,
  // and the worker's run for this game and state (0: none)
  uint64_t hint_seen_key_ = 0;
  int hint_rest_steps_ = 0;
  std::atomic<uint64_t> hint_run_{0};
  uint64_t hint_run_key_ = 0;
  uint64_t lookahead_chose_ = 0;  // the run whose hints the look-ahead opponent chose from
  std::unique_ptr<PlanJobs> plans_;
  std::atomic<bool> stop_{false};
  std::atomic<double> rtf_{0.0};
  std::thread sim_thread_, render_thread_;
};

}  // namespace jenga::web
