// Mp4Writer: H.264 (libx264) in MP4 through libav, browser-playable: yuv420p, BT.709
// matrix and tags, moov before mdat (+faststart), one packet duration per frame.
#pragma once

#include <memory>
#include <string>

#include "render/image/image.h"

namespace drape::render {

class Mp4Writer {
 public:
  /// Opens `path` for a width x height clip at frame_rate_hz frames per second
  /// (width and height even and positive). crf: x264 constant rate factor (0-51, lower
  /// is better; 18 is visually lossless for most material). Throws std::runtime_error
  /// naming the path and the cause.
  Mp4Writer(const std::string& path, int width, int height, double frame_rate_hz, int crf = 18);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  /// Encodes one frame (an sRGB RGBA image of the clip's size).
  void write(const Image& frame);
  /// Flushes the encoder and writes the index; the file is complete after this.
  void finish();

 public:
  struct Av;  ///< libav state (defined in the .cpp)

 private:
  std::unique_ptr<Av> av_;
  std::string path_;
};

}  // namespace drape::render
