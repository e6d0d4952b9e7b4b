#include <memory>

#include "pipeline/cli/subcommand.h"
#include "pipeline/jobs/compare.h"
#include "pipeline/jobs/golden.h"

namespace drape::cli {
namespace {

// the options of goldens and bless
struct GoldenArgs {
  std::string set = "tests/golden/goldens.toml", work = "output/golden", diffs = "output/test-diffs";
  std::vector<std::string> only;
  bool quiet = false;
};

void add_golden(CLI::App& sub, GoldenArgs& a) {
  sub.add_option("set", a.set, "Golden set file (default tests/golden/goldens.toml)");
  sub.add_option("--only", a.only, "Only these images: PNG names, scene folder names or scene paths")->delimiter(',');
  sub.add_option("--work", a.work, "Folder for the simulations (default output/golden)");
  sub.add_flag("-q,--quiet", a.quiet, "No progress lines on stderr");
}

}  // namespace

std::vector<Subcommand> regression_commands() {
  std::vector<Subcommand> c;
  Subcommand compare{
      "compare",
      "Compare two PNG images, or two folders of PNG frames by name (worst frames first). Exit status 0: alike within "
      "the thresholds, 1: they differ, 2: bad input",
      [](CLI::App& sub) {
        struct Args {
          std::string actual, expected;
          CompareOptions o;
        };
        auto a = std::make_shared<Args>();
        render::CompareThresholds& t = a->o.thresholds;
        sub.add_option("actual", a->actual, "The new image (or folder of frames)")->required();
        sub.add_option("expected", a->expected, "The reference image (or folder of frames)")->required();
        sub.add_option("--tolerance", t.channel_tolerance,
                       "Per-channel difference a pixel may have and still count as equal, 0..255 (default 2)")
            ->check(CLI::Range(0, 255));
        sub.add_option("--max-fraction", t.max_fraction_over,
                       "Largest fraction of pixels over the tolerance, 0..1 (default 1e-4)")
            ->check(CLI::Range(0.0, 1.0));
        sub.add_option("--min-psnr-db", t.min_psnr_db, "Smallest PSNR over R, G, B, dB (default 70)");
        sub.add_option("--min-ssim", t.min_window_ssim, "Smallest SSIM of any luma window, -1..1 (default 0.95)")
            ->check(CLI::Range(-1.0, 1.0));
        sub.add_option("--max-diff", t.max_channel_diff,
                       "Largest difference of any channel of any pixel, 0..255 (default 16)")
            ->check(CLI::Range(0, 255));
        sub.add_option("--ssim-window", t.ssim_window_px, "SSIM window edge, px (default 8)");
        sub.add_option("--diff", a->o.diff_path, "Files: write an amplified false-colour difference PNG here");
        sub.add_option("--strip", a->o.strip_path, "Files: write expected | actual | difference side by side here");
        sub.add_option("--diff-dir", a->o.diff_dir, "Folders: write each failing frame's difference and strip here");
        sub.add_option("--amplify", a->o.amplify, "Gain of the difference image (default 16)")->check(CLI::Range(1, 255));
        sub.add_option("--worst", a->o.show_worst, "Folders: how many frames to list, worst first (default 10)");
        return Runner([a] { return run_compare(a->actual, a->expected, a->o); });
      }};
  compare.failure_status = kExitInput;  // 1 means "they differ"
  c.push_back(std::move(compare));
  c.push_back({"goldens",
               "Render the key frames of a golden set and compare each with its golden PNG; failures write actual, "
               "expected, difference and strip PNGs. Exit status 0: all alike, 1: some differ, 2: bad input",
               [](CLI::App& sub) {
                 auto a = std::make_shared<GoldenArgs>();
                 add_golden(sub, *a);
                 sub.add_option("--diff-dir", a->diffs, "Where failures' pictures go (default output/test-diffs)");
                 return Runner([a] { return run_golden_check(a->set, a->work, a->diffs, a->only, a->quiet); });
               }});
  c.push_back({"bless",
               "Re-render a golden set's PNGs and record the renderer in the set file (review the change before "
               "committing it); prints how each new image differs from the one it replaces",
               [](CLI::App& sub) {
                 auto a = std::make_shared<GoldenArgs>();
                 add_golden(sub, *a);
                 return Runner([a] { return run_bless(a->set, a->work, a->only, a->quiet); });
               }});
  return c;
}

}  // namespace drape::cli
