#include <memory>

#include "pipeline/cli/subcommand.h"
#include "pipeline/jobs/cusick.h"
#include "pipeline/jobs/stretch_study.h"
#include "pipeline/jobs/study.h"

namespace drape::cli {

std::vector<Subcommand> study_commands() {
  std::vector<Subcommand> c;
  c.push_back({"stretch-study",
               "The thesis' Table 1: stretch of the scene's sheet against its tensile stiffness "
               "(<output>/stretch_study/table.md, table.csv, stretch.png)",
               [](CLI::App& sub) {
                 auto a = std::make_shared<SceneArgs>();
                 auto tensile = std::make_shared<std::vector<double>>(std::vector<double>{350, 450, 550, 650, 750, 1150, 1550});
                 add_scene(sub, *a);
                 add_output(sub, *a);
                 sub.add_option("--tensile-N-per-m", *tensile,
                                "Tensile stiffnesses to run, N/m, comma-separated (default: the thesis' coefficients "
                                "3.5 ... 15.5 times 100 N/m: 350,450,550,650,750,1150,1550)")
                     ->delimiter(',');
                 return Runner([a, tensile] {
                   StretchStudyOptions o;
                   o.tensile_N_per_m.assign(tensile->begin(), tensile->end());
                   o.quiet = a->quiet;
                   o.output_dir = a->output_dir;
                   run_stretch_study(load_scene(*a), o);
                   return int(kExitOk);
                 });
               }});
  c.push_back({"cusick",
               "A Cusick drape test of fabric presets on the scene (a specimen on a support disc): drape "
               "coefficient and nodes (<output>/drape_test/table.md, table.csv, shadows.png, drapes.png)",
               [](CLI::App& sub) {
                 auto a = std::make_shared<SceneArgs>();
                 auto o = std::make_shared<CusickOptions>();
                 o->fabrics = {"silk", "jersey_knit", "wool_suiting", "polyester", "denim", "cotton_shirting", "leather"};
                 add_scene(sub, *a);
                 add_output(sub, *a);
                 sub.add_option("--fabrics", o->fabrics,
                                "Presets to test, comma-separated (default: silk,jersey_knit,wool_suiting,polyester,"
                                "denim,cotton_shirting,leather)")
                     ->delimiter(',');
                 sub.add_option("--support-radius-m", o->support_radius_m, "The support disc's radius, m (default 0.09)")
                     ->check(CLI::PositiveNumber);
                 sub.add_flag("--no-pictures", [o](std::int64_t) { o->pictures = false; },
                              "Leave out drapes.png (each specimen rendered from above and at three quarters)");
                 sub.add_option("--min-node-m", o->min_prominence_m,
                                "How far out a fold must stand to count as a node, m (default 0.005)")
                     ->check(CLI::PositiveNumber);
                 sub.add_option("--repeats", o->repeats,
                                "Runs per preset, the specimen laid 1 mm or more off the support's centre in a new "
                                "direction after the first; the table gives the mean DC and its range (1 to 20, "
                                "default 1)")
                     ->check(CLI::Range(1, 20));
                 sub.add_option("--repeat-shift-m", o->repeat_shift_m,
                                "How far the repeats lay the specimen off the centre, m (default 0.001; the last "
                                "run's shift, a whole multiple of it, at most 0.01)")
                     ->check(CLI::Range(0.0, 0.01));
                 return Runner([a, o] {
                   CusickOptions run = *o;
                   run.quiet = a->quiet;
                   run.output_dir = a->output_dir;
                   run_cusick(load_scene(*a), run);
                   return int(kExitOk);
                 });
               },
               {"drape-test"}});
  c.push_back({"study",
               "Every integrator's speed against its accuracy on the scene: a step sweep per method and a "
               "resolution sweep (<output>/study/study.md, study.csv, error_vs_time.png, stable_step.png, "
               "resolution_error.png)",
               [](CLI::App& sub) {
                 struct Args {
                   SceneArgs scene;
                   StudyOptions o;
                   std::vector<int> resolutions;
                   std::vector<std::string> steps;
                 };
                 auto a = std::make_shared<Args>();
                 a->o.settle_speed_m_s = 0.01;
                 add_scene(sub, a->scene);
                 add_output(sub, a->scene);
                 sub.add_option("--methods", a->o.methods, "Integrators, comma-separated (default: all)")->delimiter(',');
                 sub.add_option("--duration-s", a->o.duration_s,
                                "Simulated time per run, s (default: the scene's, at most 0.25 s)");
                 sub.add_option("--levels", a->o.levels, "Step sizes per method, each half the last (default 3)");
                 sub.add_option("--resolutions", a->resolutions,
                                "Particles along the weft for the resolution sweep, comma-separated (default: half, "
                                "once and twice the scene's)")
                     ->delimiter(',');
                 sub.add_option("--steps-s", a->steps,
                                "The large-step sweep instead: the implicit methods at these steps, s, comma-separated; "
                                "a fraction is allowed (e.g. 1/960,1/240,1/60,1/24); writes steps.md, steps.csv, "
                                "steps_error.png, steps_time.png")
                     ->delimiter(',');
                 sub.add_option("--settle-speed-m-s", a->o.settle_speed_m_s,
                                "The large-step sweep: settled once no particle moves faster than this, m/s (default "
                                "0.01)");
                 return Runner([a] {
                   const SceneDesc scene = load_scene(a->scene);
                   StudyOptions o = a->o;
                   for (int r : a->resolutions) o.resolutions.push_back(r);
                   o.quiet = a->scene.quiet;
                   o.output_dir = a->scene.output_dir;
                   if (!a->steps.empty()) {
                     for (const std::string& t : a->steps) o.steps_s.push_back(parse_step_s(t, "--steps-s"));
                     run_step_study(scene, o);
                   } else {
                     run_study(scene, o);
                   }
                   return int(kExitOk);
                 });
               }});
  return c;
}

}  // namespace drape::cli
