#include "render/video/mp4_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <stdexcept>

namespace drape::render {

struct Mp4Writer::Av {
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  std::int64_t next_pts = 0;
  bool header_written = false, finished = false;

  ~Av() {
    if (fmt && header_written && !finished) av_write_trailer(fmt);
    if (fmt && fmt->pb) avio_closep(&fmt->pb);
    avformat_free_context(fmt);
    avcodec_free_context(&enc);
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
  }
};

namespace {

std::string av_message(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof buf);
  return buf;
}

}  // namespace

Mp4Writer::Mp4Writer(const std::string& path, int width, int height, double fps, int crf)
    : av_(std::make_unique<Av>()), path_(path) {
  auto fail = [&](const std::string& what) -> void { throw std::runtime_error(path + ": " + what); };
  if (width <= 0 || height <= 0 || width % 2 || height % 2)
    fail("H.264 yuv420p needs an even, positive size, got " + std::to_string(width) + "x" + std::to_string(height));
  if (!(fps > 0)) fail("frame rate must be positive");
  Av& a = *av_;
  av_log_set_level(AV_LOG_ERROR);  // x264 and the muxer report their settings otherwise
  const AVRational rate = av_d2q(fps, 100000);
  if (avformat_alloc_output_context2(&a.fmt, nullptr, "mp4", path.c_str()) < 0 || !a.fmt)
    fail("cannot create an MP4 muxer");
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) fail("this libavcodec has no libx264 encoder");
  a.stream = avformat_new_stream(a.fmt, nullptr);
  a.enc = avcodec_alloc_context3(codec);
  if (!a.stream || !a.enc) fail("out of memory");
  // encoder: yuv420p, BT.709 limited range, constant quality
  a.enc->width = width;
  a.enc->height = height;
  a.enc->time_base = av_inv_q(rate);
  a.enc->framerate = rate;
  a.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  a.enc->gop_size = 48;
  a.enc->color_primaries = AVCOL_PRI_BT709;
  a.enc->color_trc = AVCOL_TRC_BT709;
  a.enc->colorspace = AVCOL_SPC_BT709;
  a.enc->color_range = AVCOL_RANGE_MPEG;
  if (a.fmt->oformat->flags & AVFMT_GLOBALHEADER) a.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  av_opt_set(a.enc->priv_data, "preset", "veryfast", 0);
  av_opt_set_int(a.enc->priv_data, "crf", crf, 0);
  int err = avcodec_open2(a.enc, codec, nullptr);
  if (err < 0) fail("cannot open libx264: " + av_message(err));
  avcodec_parameters_from_context(a.stream->codecpar, a.enc);
  a.stream->time_base = a.enc->time_base;
  a.stream->avg_frame_rate = rate;
  // file and header, with the index (moov) moved to the front on finish
  err = avio_open(&a.fmt->pb, path.c_str(), AVIO_FLAG_WRITE);
  if (err < 0) fail("cannot open for writing: " + av_message(err));
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "movflags", "+faststart", 0);
  err = avformat_write_header(a.fmt, &opts);
  av_dict_free(&opts);
  if (err < 0) fail("cannot write the MP4 header: " + av_message(err));
  a.header_written = true;
  // RGBA (full range sRGB) -> yuv420p with BT.709 coefficients, limited range
  a.sws = sws_getContext(width, height, AV_PIX_FMT_RGBA, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
  if (!a.sws) fail("cannot create the colour converter");
  const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
  sws_setColorspaceDetails(a.sws, bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16);
  a.frame = av_frame_alloc();
  a.packet = av_packet_alloc();
  if (!a.frame || !a.packet) fail("out of memory");
  a.frame->format = AV_PIX_FMT_YUV420P;
  a.frame->width = width;
  a.frame->height = height;
  a.frame->color_primaries = AVCOL_PRI_BT709;
  a.frame->color_trc = AVCOL_TRC_BT709;
  a.frame->colorspace = AVCOL_SPC_BT709;
  a.frame->color_range = AVCOL_RANGE_MPEG;
  if (av_frame_get_buffer(a.frame, 0) < 0) fail("out of memory");
}

Mp4Writer::~Mp4Writer() = default;

namespace {

// sends a frame (or nullptr to flush) and writes every packet that comes out
void encode(Mp4Writer::Av& a, AVFrame* frame, const std::string& path);

}  // namespace

void Mp4Writer::write(const Image& img) {
  Av& a = *av_;
  if (a.finished) throw std::runtime_error(path_ + ": write after finish");
  if (img.width != a.enc->width || img.height != a.enc->height)
    throw std::runtime_error(path_ + ": frame is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                             ", the clip " + std::to_string(a.enc->width) + "x" + std::to_string(a.enc->height));
  if (av_frame_make_writable(a.frame) < 0) throw std::runtime_error(path_ + ": out of memory");
  const std::uint8_t* src[1] = {img.rgba.data()};
  const int stride[1] = {img.width * 4};
  sws_scale(a.sws, src, stride, 0, img.height, a.frame->data, a.frame->linesize);
  a.frame->pts = a.next_pts++;
  encode(a, a.frame, path_);
}

void Mp4Writer::finish() {
  Av& a = *av_;
  if (a.finished) return;
  encode(a, nullptr, path_);
  const int err = av_write_trailer(a.fmt);
  a.finished = true;
  if (err < 0) throw std::runtime_error(path_ + ": cannot finish the MP4: " + av_message(err));
  avio_closep(&a.fmt->pb);
}

namespace {

void encode(Mp4Writer::Av& a, AVFrame* frame, const std::string& path) {
  int err = avcodec_send_frame(a.enc, frame);
  if (err < 0) throw std::runtime_error(path + ": encoder refused a frame: " + av_message(err));
  for (;;) {
    err = avcodec_receive_packet(a.enc, a.packet);
    if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
    if (err < 0) throw std::runtime_error(path + ": encoding failed: " + av_message(err));
    // one frame interval per packet, or the clip comes out one frame short
    av_packet_rescale_ts(a.packet, a.enc->time_base, a.stream->time_base);
    a.packet->duration = av_rescale_q(1, a.enc->time_base, a.stream->time_base);
    a.packet->stream_index = a.stream->index;
    err = av_interleaved_write_frame(a.fmt, a.packet);
    if (err < 0) throw std::runtime_error(path + ": cannot write a packet: " + av_message(err));
  }
}

}  // namespace

}  // namespace drape::render
