#include "engine/video/video_reader.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <memory>

namespace jenga {

namespace {

std::string av_words(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof buf);
  return buf;
}

// an opened file and its first video stream
struct Input {
  AVFormatContext* format = nullptr;
  int stream = -1;

  explicit Input(const std::string& path) {
    int err = avformat_open_input(&format, path.c_str(), nullptr, nullptr);
    if (err < 0) throw VideoError("cannot open " + path + ": " + av_words(err));
    err = avformat_find_stream_info(format, nullptr);
    if (err < 0) throw VideoError("cannot read " + path + ": " + av_words(err));
    stream = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (stream < 0) throw VideoError(path + ": no video stream");
  }
  ~Input() { avformat_close_input(&format); }
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;
  AVStream* video() const { return format->streams[stream]; }
};

}  // namespace

VideoInfo probe_video(const std::string& path) {
  Input in(path);
  const AVStream* s = in.video();
  VideoInfo info;
  info.container = in.format->iformat->name;
  info.codec = avcodec_get_name(s->codecpar->codec_id);
  const char* pf = av_get_pix_fmt_name(static_cast<AVPixelFormat>(s->codecpar->format));
  info.pixel_format = pf ? pf : "";
  info.width = s->codecpar->width;
  info.height = s->codecpar->height;
  info.fps = s->avg_frame_rate.den ? av_q2d(s->avg_frame_rate) : 0.0;
  if (s->duration != AV_NOPTS_VALUE)
    info.duration_s = static_cast<double>(s->duration) * av_q2d(s->time_base);
  AVPacket* pkt = av_packet_alloc();
  while (av_read_frame(in.format, pkt) >= 0) {
    if (pkt->stream_index == in.stream) ++info.frames;
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  return info;
}

Image decode_video_frame(const std::string& path, int64_t index) {
  if (index < 0) throw std::invalid_argument("decode_video_frame: index must be >= 0");
  Input in(path);
  const AVStream* s = in.video();
  const AVCodec* dec = avcodec_find_decoder(s->codecpar->codec_id);
  if (!dec) throw VideoError(path + ": no decoder for " + avcodec_get_name(s->codecpar->codec_id));
  std::unique_ptr<AVCodecContext, void (*)(AVCodecContext*)> ctx(
      avcodec_alloc_context3(dec), [](AVCodecContext* c) { avcodec_free_context(&c); });
  if (avcodec_parameters_to_context(ctx.get(), s->codecpar) < 0 ||
      avcodec_open2(ctx.get(), dec, nullptr) < 0)
    throw VideoError(path + ": cannot open the decoder");
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  int64_t seen = 0;
  Image out;
  // frames come out of the decoder in presentation order
  auto take = [&]() -> bool {
    while (avcodec_receive_frame(ctx.get(), frame) == 0) {
      if (seen++ == index) {
        out = Image(frame->width, frame->height);
        SwsContext* sws = sws_getContext(
            frame->width, frame->height, static_cast<AVPixelFormat>(frame->format), frame->width,
            frame->height, AV_PIX_FMT_RGB24, SWS_BICUBIC, nullptr, nullptr, nullptr);
        const int* c709 = sws_getCoefficients(SWS_CS_ITU709);
        sws_setColorspaceDetails(sws, c709, 0, c709, 0, 0, 1 << 16, 1 << 16);
        uint8_t* dst[1] = {out.rgb.data()};
        const int stride[1] = {3 * frame->width};
        sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, stride);
        sws_freeContext(sws);
        return true;
      }
      av_frame_unref(frame);
    }
    return false;
  };
  bool found = false;
  while (!found && av_read_frame(in.format, pkt) >= 0) {
    if (pkt->stream_index == in.stream && avcodec_send_packet(ctx.get(), pkt) >= 0) found = take();
    av_packet_unref(pkt);
  }
  if (!found) {
    avcodec_send_packet(ctx.get(), nullptr);  // drain the reordered tail
    found = take();
  }
  av_frame_free(&frame);
  av_packet_free(&pkt);
  if (!found)
    throw VideoError(path + ": no frame " + std::to_string(index) + " (it has " +
                     std::to_string(seen) + ")");
  return out;
}

}  // namespace jenga
