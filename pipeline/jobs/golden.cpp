#include "pipeline/jobs/golden.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "pipeline/draw/draw_scene.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/render.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/toml_reader.h"
#include "render/gl/renderer.h"

namespace drape {

namespace fs = std::filesystem;
using namespace toml_input;

namespace {

// the threshold keys of a table; absent keys keep `base`'s values
render::CompareThresholds read_thresholds(TableReader& r, const render::CompareThresholds& base) {
  render::CompareThresholds t = base;
  t.channel_tolerance = static_cast<int>(r.integer("channel_tolerance", base.channel_tolerance, 0, 255));
  t.max_fraction_over = r.number("max_fraction_over", base.max_fraction_over, Range::non_negative, "fraction of pixels, 0..1");
  if (t.max_fraction_over > 1) r.fail("max_fraction_over", r.find("max_fraction_over"), "expected a fraction from 0 to 1");
  t.min_psnr_db = r.number("min_psnr_db", base.min_psnr_db, Range::non_negative, "dB");
  t.min_window_ssim = r.number("min_window_ssim", base.min_window_ssim, Range::any, "SSIM, -1..1");
  if (std::abs(t.min_window_ssim) > 1)
    r.fail("min_window_ssim", r.find("min_window_ssim"), "expected an SSIM from -1 to 1");
  t.max_channel_diff = static_cast<int>(r.integer("max_channel_diff", base.max_channel_diff, 0, 255));
  t.ssim_window_px = static_cast<int>(r.integer("ssim_window_px", base.ssim_window_px, 2, 256));
  return t;
}

std::string scene_label(const std::string& scene) { return fs::path(scene).parent_path().filename().string(); }

bool selected(const GoldenImage& g, const std::vector<std::string>& only) {
  if (only.empty()) return true;
  for (const std::string& o : only)
    if (o == g.file || o == g.scene || o == scene_label(g.scene)) return true;
  return false;
}

}  // namespace

std::vector<std::string> GoldenSet::scenes() const {
  std::vector<std::string> out;
  for (const GoldenImage& g : images)
    if (std::find(out.begin(), out.end(), g.scene) == out.end()) out.push_back(g.scene);
  return out;
}

GoldenSet load_golden_set(const fs::path& path) {
  const std::string file = path.string();
  const toml::table root = parse_toml_file(file, "golden set file");
  GoldenSet set;
  set.path = path;
  TableReader r(root, "", file);
  set.renderer = r.string("renderer").value_or("");
  set.width_px = static_cast<int>(r.integer("width_px", 320, 16, 4096));
  set.height_px = static_cast<int>(r.integer("height_px", 180, 16, 4096));
  render::CompareThresholds defaults;
  if (const toml::table* t = r.table("thresholds", false)) {
    TableReader tr(*t, "thresholds", file);
    defaults = read_thresholds(tr, defaults);
    tr.finish();
  }
  const std::vector<std::string> cameras = render::camera_preset_names();
  read_table_array(r, "image", "image", [&](TableReader& t, size_t) {
    GoldenImage g;
    const std::optional<std::string> name = t.string("file");
    if (!name || fs::path(*name).extension() != ".png" || fs::path(*name).has_parent_path())
      t.fail("file", t.find("file"), "expected the golden's PNG file name (no folder), such as \"scene_0012.png\"");
    for (const GoldenImage& other : set.images)
      if (other.file == *name) t.fail("file", t.find("file"), "the image '" + *name + "' is listed twice");
    g.file = *name;
    const std::optional<std::string> scene = t.string("scene");
    if (!scene) t.fail("scene", nullptr, "missing required key; expected the scene file, relative to this file");
    if (!fs::exists(path.parent_path() / *scene))
      t.fail("scene", t.find("scene"), "no scene file at " + (path.parent_path() / *scene).string());
    g.scene = *scene;
    g.frame = t.integer("frame", std::nullopt, 1, 1000000);
    g.camera = t.string("camera").value_or("");
    if (!g.camera.empty() && std::find(cameras.begin(), cameras.end(), g.camera) == cameras.end())
      t.fail("camera", t.find("camera"), "expected a camera preset from: " + join(cameras) + ", got '" + g.camera + "'");
    g.thresholds = read_thresholds(t, defaults);
    set.images.push_back(g);
  });
  r.finish();
  if (set.images.empty()) throw SceneError(file, 0, "image", "the set lists no [[image]]");
  return set;
}

std::vector<KeyFrame> render_key_frames(SceneDesc scene, const std::vector<std::pair<std::int64_t, std::string>>& frames,
                                        int width, int height, const fs::path& work_dir, bool quiet,
                                        std::string* renderer_out) {
  if (frames.empty()) return {};
  std::int64_t last = 0;
  for (const auto& f : frames) last = std::max(last, f.first);
  if (last < 1) throw std::invalid_argument("key frames: frames are numbered from 1");
  // simulate up to the last key frame only
  scene.duration_s = Real(last) / scene.frame_rate_hz;
  fs::create_directories(work_dir);
  const int status = run_simulate(scene, {quiet, work_dir.string()});
  if (status != kExitOk)
    throw std::runtime_error(scene.path + ": the simulation stopped before frame " + std::to_string(last) +
                             " (exit status " + std::to_string(status) + ")");
  const CacheInfo cache = load_cache(work_dir / "cache");
  render::RenderSettings s;
  s.width = width;
  s.height = height;
  s.msaa = scene.render.msaa;
  s.shadows = scene.render.shadows;
  render::Renderer renderer(s);
  if (renderer_out) *renderer_out = renderer.context_description();
  std::map<std::string, SceneLook> looks;
  std::vector<KeyFrame> out;
  for (const auto& [k, camera] : frames) {
    auto it = looks.find(camera);
    if (it == looks.end()) {
      SceneDesc view = scene;
      if (!camera.empty()) view.render.camera_position_m.reset();
      it = looks.emplace(camera, make_scene_look(view, framing_bounds(cache, scene.render.frame_last), camera, float(width) / float(height))).first;
    }
    KeyFrame f;
    f.frame = k;
    f.camera = camera;
    f.image = renderer.render(make_draw_list(it->second, load_frame_checked(cache, k), Real(k) / scene.frame_rate_hz));
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<GoldenOutcome> check_golden_scene(const GoldenSet& set, const std::string& scene,
                                              const fs::path& work_dir, const fs::path& diff_dir, bool quiet,
                                              const std::function<void(SceneDesc&)>& tweak,
                                              std::int64_t frame_shift) {
  std::vector<GoldenImage> images;
  for (const GoldenImage& g : set.images)
    if (g.scene == scene) images.push_back(g);
  if (images.empty()) throw std::invalid_argument(set.path.string() + ": no image of scene " + scene);
  SceneDesc desc = parse_scene_file(set.scene_path(scene).string());
  if (tweak) tweak(desc);
  std::vector<std::pair<std::int64_t, std::string>> frames;
  for (const GoldenImage& g : images) frames.emplace_back(std::max<std::int64_t>(1, g.frame + frame_shift), g.camera);
  std::string renderer;
  const std::vector<KeyFrame> shots = render_key_frames(desc, frames, set.width_px, set.height_px, work_dir, quiet, &renderer);
  std::vector<GoldenOutcome> out;
  for (size_t i = 0; i < images.size(); ++i) {
    GoldenOutcome o;
    o.golden = images[i];
    const fs::path expected_path = set.folder() / images[i].file;
    const render::Image& actual = shots[i].image;
    render::Image expected;
    if (!fs::exists(expected_path)) {
      o.missing_golden = true;
    } else {
      expected = render::read_png_file(expected_path.string());
      if (expected.width != actual.width || expected.height != actual.height)
        o.result.failures.push_back("the golden is " + std::to_string(expected.width) + "x" +
                                    std::to_string(expected.height) + ", the render " + std::to_string(actual.width) +
                                    "x" + std::to_string(actual.height));
      else
        o.result = render::compare_images(actual, expected, images[i].thresholds);
    }
    if (!o.pass() && renderer != set.renderer)
      o.result.failures.push_back("rendered with '" + renderer + "', the goldens with '" + set.renderer +
                                  "': re-bless on this renderer if the change is the renderer's");
    if (!o.pass() && !diff_dir.empty()) {
      const std::string stem = fs::path(images[i].file).stem().string();
      write_png_file(diff_dir / (stem + "_actual.png"), actual);
      if (!o.missing_golden && expected.width == actual.width && expected.height == actual.height) {
        write_png_file(diff_dir / (stem + "_expected.png"), expected);
        write_difference_pictures(actual, expected, 16, diff_dir / (stem + "_diff.png"),
                                  diff_dir / (stem + "_strip.png"));
      }
    }
    out.push_back(std::move(o));
  }
  return out;
}

int run_golden_check(const fs::path& set_file, const fs::path& work_dir, const fs::path& diff_dir,
                     const std::vector<std::string>& only, bool quiet) {
  const GoldenSet set = load_golden_set(set_file);
  int failed = 0, checked = 0;
  for (const std::string& scene : set.scenes()) {
    bool any = false;
    for (const GoldenImage& g : set.images) any |= g.scene == scene && selected(g, only);
    if (!any) continue;
    for (const GoldenOutcome& o : check_golden_scene(set, scene, work_dir / scene_label(scene), diff_dir, quiet)) {
      if (!selected(o.golden, only)) continue;
      ++checked;
      failed += o.pass() ? 0 : 1;
      std::printf("%s %s (%s frame %lld): %s\n", o.pass() ? "pass" : "FAIL", o.golden.file.c_str(),
                  scene_label(scene).c_str(), static_cast<long long>(o.golden.frame),
                  o.missing_golden ? "no golden PNG (run drape bless)" : o.result.summary().c_str());
    }
  }
  if (checked == 0) throw std::invalid_argument("goldens: no image matches --only");
  std::printf("%s: %d of %d golden images differ%s\n", failed ? "FAIL" : "pass", failed, checked,
              failed && !diff_dir.empty() ? (", pictures in " + diff_dir.string()).c_str() : "");
  return failed ? 1 : 0;
}

int run_bless(const fs::path& set_file, const fs::path& work_dir, const std::vector<std::string>& only, bool quiet) {
  const GoldenSet set = load_golden_set(set_file);
  std::string renderer;
  int written = 0;
  for (const std::string& scene : set.scenes()) {
    std::vector<GoldenImage> images;
    for (const GoldenImage& g : set.images)
      if (g.scene == scene && selected(g, only)) images.push_back(g);
    if (images.empty()) continue;
    std::vector<std::pair<std::int64_t, std::string>> frames;
    for (const GoldenImage& g : images) frames.emplace_back(g.frame, g.camera);
    const std::vector<KeyFrame> shots =
        render_key_frames(parse_scene_file(set.scene_path(scene).string()), frames, set.width_px, set.height_px,
                          work_dir / scene_label(scene), quiet, &renderer);
    for (size_t i = 0; i < images.size(); ++i) {
      const fs::path target = set.folder() / images[i].file;
      std::string change = "new";
      if (fs::exists(target)) {
        const render::Image old = render::read_png_file(target.string());
        if (old.width == shots[i].image.width && old.height == shots[i].image.height)
          change = render::compare_images(shots[i].image, old, images[i].thresholds).summary();
        else
          change = "size changed";
      }
      write_png_file(target, shots[i].image);
      ++written;
      std::printf("blessed %s (%s frame %lld): against the old golden: %s\n", images[i].file.c_str(),
                  scene_label(scene).c_str(), static_cast<long long>(images[i].frame), change.c_str());
    }
  }
  if (written == 0) throw std::invalid_argument("bless: no image matches --only");
  // record the renderer on the set's `renderer = "..."` line
  const std::string text = read_file(set_file);
  std::istringstream in(text);
  std::string line, out;
  bool replaced = false;
  while (std::getline(in, line)) {
    if (!replaced && line.rfind("renderer", 0) == 0 && line.find('=') != std::string::npos) {
      line = "renderer = \"" + renderer + "\"";
      replaced = true;
    }
    out += line + "\n";
  }
  if (!replaced) out = "renderer = \"" + renderer + "\"\n" + out;
  write_file_atomic(set_file, out);
  std::printf("blessed %d images with %s; review them (git diff --stat %s) before committing\n", written,
              renderer.c_str(), set.folder().string().c_str());
  return kExitOk;
}

}  // namespace drape
