// The clients of the web load benchmark (bench/web_load_bench.cpp): what a
// browser tab does (a viewer id, its MJPEG picture, its event stream), a
// steady REST load, a user dragging a viewer's camera, and the process's
// threads, memory and file descriptors. Streams are read off raw sockets and
// de-chunked here, so that every JPEG part is counted whole and checked.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace jenga::bench {

using Clock = std::chrono::steady_clock;

struct ProcessStats {
  int threads = 0;
  long rss_kb = 0;
  int fds = 0;       // entries of /proc/self/fd
  long heap_kb = 0;  // malloc's bytes in use, all arenas (mallinfo2): what RSS keeps beside it is
                     // free memory malloc holds
};
ProcessStats process_stats();

// CPU time so far (s): this process's threads by kind, and the machine's busy
// and total time over all cores (/proc/stat)
struct CpuTimes {
  double rasterizer =
      0;             // llvmpipe's threads (llvmpipe-N), shared by every renderer of the process
  double niced = 0;  // threads at a raised nice value (the rooms' render threads)
  double other = 0;  // the rest: sims, HTTP workers, this benchmark's clients
  double machine_busy = 0, machine_total = 0;
};
CpuTimes cpu_times();

// the q-quantile (0..1) of v, 0 for none
double percentile(std::vector<double> v, double q);
double mean(const std::vector<double>& v);

// a TCP connection to 127.0.0.1:port, from the loopback address `from` ("":
// the kernel's choice); -1 when it cannot be made
int connect_to(int port, const std::string& from = "");

// "/" for the default room's own routes, "/rooms/{id}/" for another room
std::string room_base(const std::string& room);

// an HTTP/1.1 chunked body de-chunked as it arrives
class Dechunker {
 public:
  // appends the body bytes of [data, data + n) to `out`; false on bad framing
  bool feed(const char* data, size_t n, std::string& out);
  bool done() const { return state_ == State::kDone; }

 private:
  enum class State { kSize, kData, kDataEnd, kDone };
  State state_ = State::kSize;
  std::string line_;
  size_t left_ = 0;
};

// one streamed response on a socket: its head, then its (chunked) body
class ResponseStream {
 public:
  explicit ResponseStream(int fd) : fd_(fd) {}
  ~ResponseStream();
  ResponseStream(const ResponseStream&) = delete;
  ResponseStream& operator=(const ResponseStream&) = delete;

  int fd() const { return fd_; }
  // reads what is there now (the socket polled readable); false once the
  // connection has ended or its framing broke. Body bytes go to `body`
  bool pump(std::string& body);
  bool has_head() const { return status_ != 0; }
  int status() const { return status_; }
  // the head and whatever came before the body's end (an error's JSON)
  const std::string& head() const { return head_; }
  void close();

 private:
  int fd_;
  std::string raw_, head_;
  int status_ = 0;
  bool chunked_ = false;
  Dechunker chunks_;
};

// a browser tab: POST api/viewers, then stream.mjpg?viewer=V&width=W&height=H
// and api/events, read on one thread until close()
struct TabOptions {
  std::string room;               // "" for the default room's routes
  int width = 940, height = 760;  // the picture asked (0, 0: no size asked)
  bool viewer = true;             // with a viewer id (else the plain stream)
  bool events = true;             // the event stream too
};

class Tab {
 public:
  Tab(int port, TabOptions options);
  ~Tab();
  Tab(const Tab&) = delete;
  Tab& operator=(const Tab&) = delete;

  // makes the viewer and opens its streams; false when the viewer could not
  // be made or a stream could not be connected (refusals are seen later:
  // picture_status / events_status)
  bool open();
  void close();
  const std::string& viewer() const { return viewer_; }
  const TabOptions& options() const { return options_; }

  long frames() const { return frames_.load(); }
  long bad_frames() const { return bad_frames_.load(); }
  long events() const { return events_.load(); }
  int picture_status() const { return picture_status_.load(); }
  int events_status() const { return events_status_.load(); }
  // the first frame's JPEG size (0 before it)
  int frame_width() const { return frame_w_.load(); }
  int frame_height() const { return frame_h_.load(); }
  // the longest wait between two frames since reset_gap(), s
  double max_gap() const { return max_gap_.load(); }
  void reset_gap() { max_gap_ = 0; }
  // true once both streams have ended (the server closed them)
  bool ended() const { return ended_.load(); }

 private:
  void run();
  // counts the whole parts of the MJPEG body and drops them
  void parse_parts();

  int port_;
  TabOptions options_;
  std::string viewer_;
  std::unique_ptr<ResponseStream> picture_, events_stream_;
  std::string picture_body_, events_body_;
  size_t parsed_ = 0;  // picture_body_ up to here is counted
  bool preamble_ = false;
  std::atomic<long> frames_{0}, bad_frames_{0}, events_{0};
  std::atomic<int> picture_status_{0}, events_status_{0}, frame_w_{0}, frame_h_{0};
  std::atomic<double> max_gap_{0};
  Clock::time_point last_frame_{};
  std::atomic<bool> stop_{false}, ended_{false};
  std::thread thread_;
};

// GETs of `paths` (in turn) at `rate` a second on one keep-alive connection
class RestLoad {
 public:
  RestLoad(int port, std::vector<std::string> paths, double rate, double phase = 0);
  ~RestLoad();
  void start();
  void stop();
  // the latencies (ms) of the answers that went out within [from, to], and
  // the failures (no answer, or not 200) in it
  std::vector<double> latencies(Clock::time_point from, Clock::time_point to) const;
  int errors(Clock::time_point from, Clock::time_point to) const;

 private:
  int port_;
  std::vector<std::string> paths_;
  double rate_, phase_;
  mutable std::mutex mutex_;
  std::vector<std::pair<Clock::time_point, double>> answers_;  // sent at, ms (< 0: failed)
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// a user dragging own cameras: every viewer turns its camera at the start,
// then drags it for `drag` s every `every` s (staggered), a move a frame
struct DraggedCamera {
  std::string room, viewer;
  double azimuth0 = 0;  // where its own view starts
};
class CameraDrags {
 public:
  CameraDrags(int port, std::vector<DraggedCamera> cameras, double every_s, double drag_s);
  ~CameraDrags();
  // the first move of every camera (each gets its own view at once); false if one failed
  bool start();
  void stop();
  std::vector<double> latencies() const;
  int errors() const { return errors_.load(); }
  long moves() const { return moves_.load(); }

 private:
  void run();
  int port_;
  std::vector<DraggedCamera> cameras_;
  double every_, drag_;
  mutable std::mutex mutex_;
  std::vector<double> latencies_;
  std::atomic<int> errors_{0};
  std::atomic<long> moves_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace jenga::bench
