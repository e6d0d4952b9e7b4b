// Image comparison for visual regression: pixel statistics, PSNR and windowed SSIM,
// with thresholds that separate renderer noise from real change, and the pictures a
// person looks at when a comparison fails (an amplified false-colour difference, a
// side-by-side strip).
#pragma once

#include <string>
#include <vector>

#include "render/image/image.h"

namespace drape::render {

/// What counts as "the same picture". The defaults follow the measurements in
/// docs/rendering.md, "Visual regression": a re-render on another CPU changed 0.004 % of pixels
/// by 1 LSB (96 dB); a 1.25 % albedo drift gave 59 dB; mean SSIM hid a visible 0.2
/// degree rotation (0.9993), so SSIM is judged by its worst window.
struct CompareThresholds {
  int channel_tolerance = 2;         ///< a pixel is "over" when a channel differs by more, 0..255
  double max_fraction_over = 1e-4;   ///< largest allowed fraction of pixels over, 0..1
  double min_psnr_db = 70;           ///< smallest allowed PSNR over R, G, B, dB
  double min_window_ssim = 0.95;     ///< smallest allowed SSIM of any window, -1..1
  int max_channel_diff = 16;         ///< largest allowed difference of any channel, 0..255
  int ssim_window_px = 8;            ///< SSIM window edge (windows overlap by half), >= 2
};

/// Checks a threshold set; throws std::invalid_argument naming the field out of range.
void validate(const CompareThresholds& t);

struct CompareResult {
  int width = 0, height = 0;
  bool same_pixels = false;     ///< every R, G, B value equal (alpha is ignored)
  int max_channel_diff = 0;     ///< largest |a - b| of any channel
  long long pixels_over = 0;    ///< pixels with some channel over the tolerance
  double fraction_over = 0;     ///< pixels_over / pixel count
  double mean_abs_diff = 0;     ///< mean |a - b| over R, G, B
  double psnr_db = 0;           ///< infinity when the pixels are the same
  double mean_ssim = 1;         ///< mean SSIM of the luma windows
  double min_window_ssim = 1;   ///< worst window's SSIM
  int min_ssim_x = 0, min_ssim_y = 0;  ///< that window's top-left corner, px
  std::vector<std::string> failures;   ///< each failed check with its number and limit
  bool pass() const { return failures.empty(); }
  /// One line: the metrics and, on failure, what failed.
  std::string summary() const;
};

/// Compares `actual` against `expected`. Throws std::invalid_argument when the sizes
/// differ or an image is empty.
CompareResult compare_images(const Image& actual, const Image& expected, const CompareThresholds& t);

/// Where and how much the images differ: pixels that agree show the expected image as
/// dim grey; others a false colour of their largest channel difference times
/// `amplify` (blue -> magenta -> red -> yellow -> white as it grows).
Image difference_image(const Image& actual, const Image& expected, int amplify = 16);

/// expected | actual | difference, side by side with a 4-pixel neutral gap.
Image side_by_side(const Image& expected, const Image& actual, const Image& difference);

/// Reads a PNG file. Throws std::invalid_argument naming the file when it is missing,
/// unreadable or not a PNG.
Image read_png_file(const std::string& path);

}  // namespace drape::render
