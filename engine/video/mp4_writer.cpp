#include "engine/video/mp4_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace jenga {

namespace {

std::string av_words(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof buf);
  return buf;
}

void check(int err, const std::string& what) {
  if (err < 0) throw VideoError(what + ": " + av_words(err));
}

}  // namespace

void VideoOptions::validate() const {
  auto side = [](int v, const char* name) {
    if (v < kMinVideoSide || v > kMaxVideoSide)
      throw std::invalid_argument(std::string(name) + ": " + std::to_string(v) + " is outside " +
                                  std::to_string(kMinVideoSide) + ".." +
                                  std::to_string(kMaxVideoSide));
    if (v % 2 != 0)
      throw std::invalid_argument(std::string(name) + ": " + std::to_string(v) +
                                  " is odd (H.264 4:2:0 needs even sides)");
  };
  side(width, "width");
  side(height, "height");
  if (fps < kMinVideoFps || fps > kMaxVideoFps)
    throw std::invalid_argument("fps: " + std::to_string(fps) + " is outside " +
                                std::to_string(kMinVideoFps) + ".." + std::to_string(kMaxVideoFps));
  if (crf < 0 || crf > 51) throw std::invalid_argument("crf: must be 0..51");
  if (threads < 0 || threads > 64) throw std::invalid_argument("threads: must be 0..64");
  if (queue_depth < 1 || queue_depth > 64)
    throw std::invalid_argument("queue_depth: must be 1..64");
}

struct Mp4Writer::Impl {
  VideoOptions options;
  std::string path;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws_rgb = nullptr;   // RGB24 top-down
  SwsContext* sws_rgba = nullptr;  // RGBA bottom-up
  bool header_written = false;
  bool finished = false;
  int64_t frames = 0;   // handed to write()
  int64_t encoded = 0;  // sent to the encoder (the pts)

  // the encoder thread and its queue of RGB(A) frames
  std::thread worker;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::pair<std::vector<uint8_t>, PixelLayout>> queue;
  std::vector<std::vector<uint8_t>> spare;  // buffers to reuse
  bool closing = false;
  std::exception_ptr error;

  ~Impl() {
    {
      // without finish(): frames still queued are dropped
      std::lock_guard lock(mutex);
      queue.clear();
    }
    stop_worker();
    sws_freeContext(sws_rgb);
    sws_freeContext(sws_rgba);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  void stop_worker() {
    if (!worker.joinable()) return;
    {
      std::lock_guard lock(mutex);
      closing = true;
    }
    cv.notify_all();
    worker.join();
  }

  void open() {
    check(avformat_alloc_output_context2(&format, nullptr, "mp4", path.c_str()), "mp4 muxer");
    // libx264 first (Debian's libavcodec has it); any H.264 encoder otherwise
    const AVCodec* enc = avcodec_find_encoder_by_name("libx264");
    if (!enc) enc = avcodec_find_encoder(AV_CODEC_ID_H264);
    if (!enc) throw VideoError("no H.264 encoder in this libavcodec");
    stream = avformat_new_stream(format, nullptr);
    if (!stream) throw VideoError("avformat_new_stream failed");
    codec = avcodec_alloc_context3(enc);
    if (!codec) throw VideoError("avcodec_alloc_context3 failed");
    codec->width = options.width;
    codec->height = options.height;
    codec->time_base = AVRational{1, options.fps};
    codec->framerate = AVRational{options.fps, 1};
    codec->pix_fmt = AV_PIX_FMT_YUV420P;
    codec->gop_size = 2 * options.fps;  // a keyframe every 2 s: seeking in a browser
    codec->thread_count = options.threads;
    codec->color_range = AVCOL_RANGE_MPEG;
    codec->colorspace = AVCOL_SPC_BT709;
    codec->color_primaries = AVCOL_PRI_BT709;
    codec->color_trc = AVCOL_TRC_BT709;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (std::strcmp(enc->name, "libx264") == 0) {
      av_opt_set(codec->priv_data, "preset", options.preset.c_str(), 0);
      av_opt_set(codec->priv_data, "crf", std::to_string(options.crf).c_str(), 0);
    }
    check(avcodec_open2(codec, enc, nullptr), std::string("opening ") + enc->name);
    check(avcodec_parameters_from_context(stream->codecpar, codec), "codec parameters");
    stream->time_base = codec->time_base;
    stream->avg_frame_rate = codec->framerate;

    int err = avio_open(&format->pb, path.c_str(), AVIO_FLAG_WRITE);
    if (err < 0) throw VideoError("cannot create " + path + ": " + av_words(err));
    AVDictionary* mux_opts = nullptr;
    av_dict_set(&mux_opts, "movflags", "+faststart", 0);
    err = avformat_write_header(format, &mux_opts);
    av_dict_free(&mux_opts);
    check(err, "writing the mp4 header of " + path);
    header_written = true;

    frame = av_frame_alloc();
    packet = av_packet_alloc();
    if (!frame || !packet) throw VideoError("out of memory");
    frame->format = codec->pix_fmt;
    frame->width = codec->width;
    frame->height = codec->height;
    check(av_frame_get_buffer(frame, 0), "frame buffer");

    // RGB -> BT.709 limited-range YUV 4:2:0 (what the stream's tags say)
    sws_rgb = make_sws(AV_PIX_FMT_RGB24);
    sws_rgba = make_sws(AV_PIX_FMT_RGBA);
  }

  SwsContext* make_sws(AVPixelFormat from) const {
    SwsContext* s =
        sws_getContext(options.width, options.height, from, options.width, options.height,
                       AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr, nullptr);
    if (!s) throw VideoError("sws_getContext failed");
    set_709(s);
    return s;
  }

  static void set_709(SwsContext* s) {
    int* inv = nullptr;
    int* table = nullptr;
    int src_range = 0, dst_range = 0, brightness = 0, contrast = 0, saturation = 0;
    sws_getColorspaceDetails(s, &inv, &src_range, &table, &dst_range, &brightness, &contrast,
                             &saturation);
    const int* c709 = sws_getCoefficients(SWS_CS_ITU709);
    sws_setColorspaceDetails(s, c709, src_range, c709, 0, brightness, contrast, saturation);
  }

  void drain_packets() {
    for (;;) {
      const int err = avcodec_receive_packet(codec, packet);
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
      check(err, "encoding");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      const int w = av_interleaved_write_frame(format, packet);  // takes the packet's data
      check(w, "writing " + path);
    }
  }

  // converts and encodes one frame (on the caller's or the worker's thread)
  void encode(const uint8_t* pixels, PixelLayout layout) {
    check(av_frame_make_writable(frame), "frame buffer");
    const int w = options.width, h = options.height;
    if (layout == PixelLayout::kRgbTopDown) {
      const uint8_t* src[1] = {pixels};
      const int stride[1] = {3 * w};
      sws_scale(sws_rgb, src, stride, 0, h, frame->data, frame->linesize);
    } else {
      // bottom-up rows: start at the last row and walk backwards
      const uint8_t* src[1] = {pixels + static_cast<size_t>(h - 1) * 4 * w};
      const int stride[1] = {-4 * w};
      sws_scale(sws_rgba, src, stride, 0, h, frame->data, frame->linesize);
    }
    frame->pts = encoded++;
    check(avcodec_send_frame(codec, frame), "encoding");
    drain_packets();
  }

  void run_worker() {
    for (;;) {
      std::pair<std::vector<uint8_t>, PixelLayout> item;
      {
        std::unique_lock lock(mutex);
        cv.wait(lock, [&] { return closing || !queue.empty(); });
        if (queue.empty()) return;  // closing and nothing left
        item = std::move(queue.front());
        queue.pop_front();
      }
      cv.notify_all();
      try {
        if (!error) encode(item.first.data(), item.second);
      } catch (...) {
        std::lock_guard lock(mutex);
        error = std::current_exception();
      }
      std::lock_guard lock(mutex);
      spare.push_back(std::move(item.first));
    }
  }

  void rethrow_worker_error() {
    std::lock_guard lock(mutex);
    if (error) std::rethrow_exception(error);
  }
};

Mp4Writer::Mp4Writer(const std::string& path, const VideoOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  // libx264's statistics and the muxer's notes stay off the terminal; errors
  // still reach the caller through VideoError
  static std::once_flag quiet;
  std::call_once(quiet, [] { av_log_set_level(AV_LOG_ERROR); });
  impl_->options = options;
  impl_->path = path;
  impl_->open();
  if (options.threaded) impl_->worker = std::thread([impl = impl_.get()] { impl->run_worker(); });
}

Mp4Writer::~Mp4Writer() = default;

void Mp4Writer::write(const uint8_t* pixels, PixelLayout layout) {
  Impl& m = *impl_;
  if (m.finished) throw VideoError("write after finish");
  if (!pixels) throw std::invalid_argument("write: no pixels");
  if (!m.options.threaded) {
    m.encode(pixels, layout);
    ++m.frames;
    return;
  }
  const size_t bytes = static_cast<size_t>(m.options.width) * m.options.height *
                       (layout == PixelLayout::kRgbTopDown ? 3 : 4);
  std::vector<uint8_t> copy;
  {
    // wait for room: the queue bounds memory and keeps the caller in step
    std::unique_lock lock(m.mutex);
    m.cv.wait(lock,
              [&] { return m.error || static_cast<int>(m.queue.size()) < m.options.queue_depth; });
    if (m.error) std::rethrow_exception(m.error);
    if (!m.spare.empty()) {
      copy = std::move(m.spare.back());
      m.spare.pop_back();
    }
  }
  copy.resize(bytes);
  std::memcpy(copy.data(), pixels, bytes);
  {
    std::lock_guard lock(m.mutex);
    m.queue.emplace_back(std::move(copy), layout);
  }
  m.cv.notify_all();
  ++m.frames;
}

void Mp4Writer::write(const Image& image) {
  if (image.width != impl_->options.width || image.height != impl_->options.height)
    throw std::invalid_argument("write: image is " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + ", the video " +
                                std::to_string(impl_->options.width) + "x" +
                                std::to_string(impl_->options.height));
  write(image.rgb.data(), PixelLayout::kRgbTopDown);
}

void Mp4Writer::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  m.stop_worker();
  m.rethrow_worker_error();
  m.finished = true;
  check(avcodec_send_frame(m.codec, nullptr), "flushing the encoder");
  m.drain_packets();
  check(av_write_trailer(m.format), "writing the mp4 index of " + m.path);
  check(avio_closep(&m.format->pb), "closing " + m.path);
}

int64_t Mp4Writer::frames_written() const {
  return impl_->frames;
}
const VideoOptions& Mp4Writer::options() const {
  return impl_->options;
}
std::string Mp4Writer::encoder_name() const {
  return impl_->codec->codec->name;
}

}  // namespace jenga
