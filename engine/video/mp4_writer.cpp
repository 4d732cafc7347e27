#include "engine/video/mp4_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
}

#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/video/yuv.h"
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

// x264's macroblock tree (on from the veryfast preset up) is only safe when a
// row of 16-px macroblocks is a multiple of 8 long, that is the width a
// multiple of 128 px (1280, 1920, 640 are; 160, 854, 960 are not). Its AVX-512
// mbtree_propagate_list (libx264 0.164, Debian 12) works 8 macroblocks at a
// time without masking the tail of a row: the tail of the last row reads past
// the end of its arrays, whatever the heap held there, into the frames' QPs.
// So the same frames gave different files depending on the memory the
// encoder got (a second export in one process, or MALLOC_PERTURB_, differed
// from the first packet on). Without the tree the output is the same whatever
// the heap held; at 160x96 the files are larger and of higher quality (a
// session at crf 18: 186 -> 257 KB, PSNR 46.3 -> 48.6 dB).
bool mbtree_is_deterministic(int width) {
  const int mb_columns = (width + 15) / 16;
  return mb_columns % 8 == 0;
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
  AVFrame* frame = nullptr;  // the frame of the caller's thread (threaded: unused)
  AVPacket* packet = nullptr;
  bool header_written = false;
  bool finished = false;
  int64_t frames = 0;   // handed to write()
  int64_t encoded = 0;  // sent to the encoder (the pts)

  // the encoder thread, its queue of YUV frames (converted by write() on the
  // caller's thread, straight from its pixels) and the free frames
  std::thread worker;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<AVFrame*> queue;
  std::vector<AVFrame*> spare;
  std::vector<AVFrame*> pool;  // all of them, owned
  bool closing = false;
  std::exception_ptr error;

  ~Impl() {
    {
      // without finish(): frames still queued are dropped
      std::lock_guard lock(mutex);
      queue.clear();
    }
    stop_worker();
    for (AVFrame*& f : pool) av_frame_free(&f);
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
      if (!mbtree_is_deterministic(options.width))
        check(av_opt_set_int(codec->priv_data, "mbtree", 0, 0), "libx264 mbtree option");
    }
    check(avcodec_open2(codec, enc, nullptr), std::string("opening ") + enc->name);
    check(avcodec_parameters_from_context(stream->codecpar, codec), "codec parameters");
    stream->time_base = codec->time_base;
    stream->avg_frame_rate = codec->framerate;

    // no libavformat version in the file ("encoder" tag), so the bytes do not
    // change with a library update that leaves the muxer's output alone; the
    // mp4 muxer writes no creation time unless asked (its times stay 0)
    format->flags |= AVFMT_FLAG_BITEXACT;
    int err = avio_open(&format->pb, path.c_str(), AVIO_FLAG_WRITE);
    if (err < 0) throw VideoError("cannot create " + path + ": " + av_words(err));
    AVDictionary* mux_opts = nullptr;
    av_dict_set(&mux_opts, "movflags", "+faststart", 0);
    err = avformat_write_header(format, &mux_opts);
    av_dict_free(&mux_opts);
    check(err, "writing the mp4 header of " + path);
    header_written = true;

    packet = av_packet_alloc();
    if (!packet) throw VideoError("out of memory");
    frame = new_frame();
    // the frames in flight: queued, being encoded, being filled
    if (options.threaded)
      for (int k = 0; k < options.queue_depth + 1; ++k) {
        pool.push_back(new_frame());
        spare.push_back(pool.back());
      }
  }
  AVFrame* new_frame() const {
    AVFrame* f = av_frame_alloc();
    if (!f) throw VideoError("out of memory");
    f->format = codec->pix_fmt;
    f->width = codec->width;
    f->height = codec->height;
    const int err = av_frame_get_buffer(f, 0);
    if (err < 0) {
      av_frame_free(&f);
      check(err, "frame buffer");
    }
    return f;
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

  // RGB(A) -> BT.709 limited-range YUV 4:2:0 (what the stream's tags say)
  void convert(const uint8_t* pixels, PixelLayout layout, AVFrame* f) const {
    // the encoder may still hold a reference to the last picture in f
    check(av_frame_make_writable(f), "frame buffer");
    const YuvPlanes planes{f->data[0], f->data[1], f->data[2], f->linesize[0], f->linesize[1], f->linesize[2]};
    if (layout == PixelLayout::kRgbTopDown)
      rgb_to_yuv420(pixels, options.width, options.height, 3, false, planes);
    else
      rgb_to_yuv420(pixels, options.width, options.height, 4, true, planes);
  }
  // encodes one converted frame (on the caller's or the worker's thread)
  void encode(AVFrame* f) {
    f->pts = encoded++;
    check(avcodec_send_frame(codec, f), "encoding");
    drain_packets();
  }
  void run_worker() {
    for (;;) {
      AVFrame* item = nullptr;
      {
        std::unique_lock lock(mutex);
        cv.wait(lock, [&] { return closing || !queue.empty(); });
        if (queue.empty()) return;  // closing and nothing left
        item = queue.front();
        queue.pop_front();
      }
      try {
        if (!error) encode(item);
      } catch (...) {
        std::lock_guard lock(mutex);
        error = std::current_exception();
      }
      {
        std::lock_guard lock(mutex);
        spare.push_back(item);
      }
      cv.notify_all();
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
    m.convert(pixels, layout, m.frame);
    m.encode(m.frame);
    ++m.frames;
    return;
  }
  AVFrame* f = nullptr;
  {
    // wait for a free frame: the pool bounds memory and keeps the caller in step
    std::unique_lock lock(m.mutex);
    m.cv.wait(lock, [&] { return m.error || !m.spare.empty(); });
    if (m.error) std::rethrow_exception(m.error);
    f = m.spare.back();
    m.spare.pop_back();
  }
  try {
    m.convert(pixels, layout, f);
  } catch (...) {
    std::lock_guard lock(m.mutex);
    m.spare.push_back(f);
    throw;
  }
  {
    std::lock_guard lock(m.mutex);
    m.queue.push_back(f);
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
