// `deixis eval point|loo`: accuracy and speed of inverse blending (docs/inverse_blending.md);
// `deixis eval vest` (eval_vest.cpp): the vest pipeline against ground truth (docs/vest.md).
//   eval point [--db FILE] [--cluster NAME] [--targets N] [--seed S] [--ik SOLVER] [--around] [--json]
//       random targets in the arm's frontal workspace; errors, reachability, solve time.
//   eval loo --db FILE --cluster NAME [--distance M] [--ik SOLVER] [--arm cluster|right|left] [--json]
//       leave-one-out on the cluster's examples against four baselines; --arm the other arm
//       evaluates the mirrored cluster.
// Both go through the plugin host: eval point loops over "blend.inverse", eval loo calls
// "blend.loo"; summaries are computed here.
#include <cmath>
#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/ops/operation.hpp"
#include "deixis/ops/summary.hpp"

namespace dx::app {
void setup_eval_vest(CLI::App& eval, AppContext& context);  // eval_vest.cpp
namespace {

using ops::ClusterSource;
using ops::Summary;
using ops::summarize;

int fail(const std::string& message, int code = kExitFailed) {
  print_error(message);
  return code;
}

nlohmann::ordered_json summary_json(const Summary& s, bool with_mean = false) {
  nlohmann::ordered_json j{{"median", s.median}, {"p99", s.p99}, {"max", s.max}};
  if (with_mean) j["mean"] = s.mean;
  return j;
}

// What both evaluations start from: the IK choice, the plugins and the cluster.
struct EvalSetup {
  ops::IkChoice ik = ops::IkChoice::Builtin;
  std::unique_ptr<PluginHost> host;
  std::unique_ptr<ClusterSource> source;
};

// An error (exit code in `code`) or the set-up; `command` names the caller, `op` the operation it needs.
Result<EvalSetup> set_up(const std::string& command, const char* op, const std::string& ik, const std::string& db,
                         const std::string& cluster, const AppContext& context, int* code,
                         const std::string& arm = "cluster") {
  EvalSetup setup;
  *code = kExitUsage;
  auto choice = ops::parse_ik(ik);
  if (!choice) return choice.error();
  setup.ik = *choice;
  std::optional<Arm> wanted;  // "cluster": the arm it was demonstrated with; the other is mirrored
  if (arm != "cluster") {
    auto parsed = parse_arm(arm);
    if (!parsed) return make_error("--arm '{}': expected cluster, right or left", arm);
    wanted = *parsed;
  }
  *code = kExitFailed;
  setup.host = ops::open_plugins(context.executable_dir, context.options.plugin_paths);
  if (auto found = ops::require_operation(*setup.host, command, op); !found) return found.error();
  auto source = ops::load_cluster_source(*setup.host, command, resolve_content_path(db), cluster, wanted);
  if (!source) return source.error();
  setup.source = std::move(*source);
  return setup;
}

// The frontal workspace of one arm, seen from its shoulder: azimuth from 30 deg across the body
// to 75 deg out to the arm's side, elevation -40..+50 deg, 0.8..3 m away.
struct Workspace {
  float azimuth_across_deg = 30.0f;
  float azimuth_out_deg = 75.0f;
  float elevation_min_deg = -40.0f;
  float elevation_max_deg = 50.0f;
  float distance_min_m = 0.8f;
  float distance_max_m = 3.0f;
};

struct EvalPointJob {
  std::string db = "content/gestures/default.db";
  std::string cluster = "point";
  std::string ik = "builtin";
  int targets = 1000;
  unsigned seed = 1;
  bool around = false;  // targets at any azimuth (behind too): measures turning
  bool json = false;

  int Run(const AppContext& context) const {
    if (targets < 1) return fail("--targets must be at least 1", kExitUsage);
    int code = kExitFailed;
    auto setup = set_up("eval point", "blend.inverse", ik, db, cluster, context, &code);
    if (!setup) return fail(setup.error().message, code);
    const ClusterSource& s = *setup->source;
    const ops::BlendClient client(*setup->host, "eval point", s);
    ops::BlendRequest request;
    request.ik = setup->ik;
    request.turn = true;  // as `point` and `run`: targets outside the coverage make the trainer turn

    const Workspace ws;
    const float side = s.arm == Arm::kLeft ? 1.0f : -1.0f;  // +X is the character's left
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> azimuth(around ? -180.0f : -ws.azimuth_across_deg,
                                                  around ? 180.0f : ws.azimuth_out_deg);
    std::uniform_real_distribution<float> elevation(ws.elevation_min_deg, ws.elevation_max_deg);
    std::uniform_real_distribution<float> distance(ws.distance_min_m, ws.distance_max_m);
    std::vector<double> final_mm, final_deg, blend_mm, iterations, solve_ms, solve_cpu_ms;
    int reachable = 0, turned = 0;
    std::map<std::string, int> failures;
    for (int i = 0; i < targets; ++i) {
      const float az = radians(side * azimuth(rng));
      const float el = radians(elevation(rng));
      const glm::vec3 dir(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
      request.target = s.shoulder_at_stroke + distance(rng) * s.units_per_metre * dir;
      auto r = client.solve(request);
      if (!r) return fail(r.error().message);
      solve_ms.push_back(r->solve_ms);
      solve_cpu_ms.push_back(r->solve_cpu_ms);
      turned += r->turn_deg != 0.0f;
      if (!r->ok()) {
        ++failures[ops::blend_status_name(r->status)];
        continue;
      }
      ++reachable;
      final_mm.push_back(r->final_error_mm);
      final_deg.push_back(r->final_error_deg);
      blend_mm.push_back(r->blend_error_mm);
      iterations.push_back(r->iterations);
    }
    nlohmann::ordered_json out{{"targets", targets},
                               {"reachable", reachable},
                               {"turned", turned},
                               {"final_error_mm", summary_json(summarize(final_mm))},
                               {"final_error_deg", summary_json(summarize(final_deg))},
                               {"blend_error_mm", summary_json(summarize(blend_mm))},
                               {"iterations", summary_json(summarize(iterations))},
                               {"solve_ms", summary_json(summarize(solve_ms))},
                               {"solve_cpu_ms", summary_json(summarize(solve_cpu_ms))},
                               {"examples", s.motions.size()},
                               {"frames", s.cluster.frame_count}};
    if (json) {
      std::printf("%s\n", out.dump(2).c_str());
    } else {
      const Summary fe = summarize(final_mm), sm = summarize(solve_ms),
                    cpu = summarize(solve_cpu_ms);
      std::printf("%d targets, %d reachable (%.1f%%) with cluster %s (%zu examples, %s arm)\n", targets, reachable,
                  100.0 * reachable / targets, s.cluster.name.c_str(), s.motions.size(), arm_name(s.arm));
      for (const auto& [status, count] : failures) std::printf("  %s: %d\n", status.c_str(), count);
      std::printf("  turned towards %d targets\n", turned);
      std::printf("  final error: median %.5f mm, p99 %.5f mm, max %.5f mm\n", fe.median, fe.p99, fe.max);
      std::printf("  solve time: median %.3f ms, p99 %.3f ms, max %.3f ms (CPU: median %.3f ms)\n", sm.median, sm.p99,
                  sm.max, cpu.median);
    }
    return kExitOk;
  }
};

// The cone of the examples' stroke directions (null when the plugin does not report it).
nlohmann::ordered_json coverage_json(const ops::LooCoverage& c) {
  if (!c.known) return nullptr;
  return {{"axis", {c.axis.x, c.axis.y, c.axis.z}}, {"half_angle_deg", c.half_angle_deg}, {"spread_deg", c.spread_deg}};
}

void print_loo_table(const ClusterSource& s, float distance_m, const std::vector<ops::LooScores>& scores,
                     const ops::LooCoverage& c) {
  std::printf("leave-one-out on %zu examples of %s (%s arm%s), targets %.2f m along each finger ray\n",
              s.motions.size(), s.cluster.name.c_str(), arm_name(s.arm), s.mirrored ? ", mirrored" : "", distance_m);
  if (c.known)
    std::printf("  coverage: stroke directions within %.1f deg of their mean (RMS spread %.1f deg)\n", c.half_angle_deg,
                c.spread_deg);
  std::printf("  %-18s %9s %11s %13s %9s %9s %7s %7s\n", "method", "rms_deg", "stroke_rms", "final_err_mm", "max_corr",
              "jerk", "not_ok", "solve_ms");
  for (const ops::LooScores& m : scores) {
    std::printf("  %-18s %9.3f %11.3f %13.4f %9.2f %9.3f %7d %7.3f\n", m.method.c_str(), summarize(m.rms_deg).median,
                summarize(m.stroke_rms_deg).median, summarize(m.final_error_mm).median,
                summarize(m.max_correction_deg).median, summarize(m.jerk_ratio).median, m.not_ok,
                summarize(m.solve_ms).median);
  }
  std::printf("  (medians over the left-out examples; max_corr: degrees the final IK turns an arm joint;\n"
              "   jerk: joint jerk relative to the examples' own; not_ok: count)\n");
}

struct EvalLooJob {
  std::string db = "content/gestures/default.db";
  std::string cluster = "point";
  std::string ik = "builtin";
  std::string arm = "cluster";
  float distance_m = 2.0f;
  bool json = false;

  int Run(const AppContext& context) const {
    if (!(distance_m > 0.0f)) return fail("--distance must be positive (metres)", kExitUsage);
    int code = kExitFailed;
    auto setup = set_up("eval loo", "blend.loo", ik, db, cluster, context, &code, arm);
    if (!setup) return fail(setup.error().message, code);
    const ClusterSource& s = *setup->source;
    ops::LooCoverage coverage;
    auto scores = ops::run_loo(*setup->host, "eval loo", s, {distance_m * s.units_per_metre, setup->ik}, &coverage);
    if (!scores) return fail("cluster '" + cluster + "': " + scores.error().message);

    nlohmann::ordered_json methods;
    for (const ops::LooScores& m : *scores) {
      methods[m.method] = {{"rms_deg", summary_json(summarize(m.rms_deg), true)},
                           {"stroke_rms_deg", summary_json(summarize(m.stroke_rms_deg), true)},
                           {"final_error_mm", summary_json(summarize(m.final_error_mm), true)},
                           {"solve_ms", summary_json(summarize(m.solve_ms), true)},
                           {"not_ok", m.not_ok},
                           {"max_correction_deg", summary_json(summarize(m.max_correction_deg), true)},
                           {"jerk_ratio", summary_json(summarize(m.jerk_ratio), true)},
                           {"not_ok_in_coverage", m.not_ok_in_coverage},
                           {"rms_deg_per_example", m.rms_deg}};
    }
    nlohmann::ordered_json out{{"examples", s.motions.size()},
                               {"example_names", s.example_names},
                               {"distance_m", distance_m},
                               {"units_per_metre", s.units_per_metre},
                               {"methods", methods},
                               {"arm", arm_name(s.arm)},
                               {"mirrored", s.mirrored},
                               {"coverage", coverage_json(coverage)}};
    if (json) {
      std::printf("%s\n", out.dump(2).c_str());
    } else {
      print_loo_table(s, distance_m, *scores, coverage);
    }
    return kExitOk;
  }
};

void setup_eval(CLI::App& root, AppContext& context) {
  CLI::App* eval = root.add_subcommand("eval", "Evaluate inverse blending and the vest");
  eval->require_subcommand(1);

  auto point = std::make_shared<EvalPointJob>();
  CLI::App* p = eval->add_subcommand("point", "Random targets in the frontal workspace: errors, reach, solve time");
  p->add_option("--db", point->db, "Gesture database")->capture_default_str();
  p->add_option("--cluster", point->cluster, "Cluster")->capture_default_str();
  p->add_option("--targets", point->targets, "Number of targets")->capture_default_str();
  p->add_option("--seed", point->seed, "Random seed")->capture_default_str();
  p->add_option("--ik", point->ik, "Arm IK: auto, builtin, limits or nolimits")->capture_default_str();
  p->add_flag("--around", point->around, "Targets at any azimuth, behind too (the trainer turns)");
  p->add_flag("--json", point->json, "Print JSON");
  p->callback([point, &context] { context.exit_code = point->Run(context); });

  auto loo = std::make_shared<EvalLooJob>();
  CLI::App* l = eval->add_subcommand("loo", "Leave-one-out against baselines on real examples");
  l->add_option("--db", loo->db, "Gesture database")->required();
  l->add_option("--cluster", loo->cluster, "Cluster")->required();
  l->add_option("--distance", loo->distance_m, "Target distance along each example's finger ray, metres")
      ->capture_default_str();
  l->add_option("--ik", loo->ik, "Arm IK: auto, builtin, limits or nolimits")->capture_default_str();
  l->add_option("--arm", loo->arm, "cluster (the demonstrated arm), right or left (the other arm: mirrored)")
      ->capture_default_str();
  l->add_flag("--json", loo->json, "Print JSON");
  l->callback([loo, &context] { context.exit_code = loo->Run(context); });

  setup_eval_vest(*eval, context);
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(eval, dx::app::setup_eval);
