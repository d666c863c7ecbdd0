// `deixis eval point|loo`: accuracy and speed of inverse blending (docs/inverse_blending.md).
//   eval point [--db FILE] [--cluster NAME] [--targets N] [--seed S] [--ik SOLVER] [--json]
//       random targets in the arm's frontal workspace; errors, reachability, solve time.
//   eval loo --db FILE --cluster NAME [--distance M] [--ik SOLVER] [--json]
//       leave-one-out on the cluster's examples against four baselines.
#include <cmath>
#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/inverse_blending/cluster_source.hpp"
#include "deixis/inverse_blending/evaluation.hpp"
#include "deixis/inverse_blending/limited_ik.hpp"

namespace dx::app {
namespace {

using blend::ClusterSource;
using blend::Summary;

int fail(const std::string& message, int code = kExitFailed) {
  print_error(message);
  return code;
}

nlohmann::ordered_json summary_json(const Summary& s, bool with_mean = false) {
  nlohmann::ordered_json j{{"median", s.median}, {"p99", s.p99}, {"max", s.max}};
  if (with_mean) j["mean"] = s.mean;
  return j;
}

Result<blend::ArmIkSolver> choose_ik(const std::string& name, const ClusterSource& source) {
  if (name == "builtin") return blend::ArmIkSolver{};
  if (name == "limits" || name == "nolimits")
    return blend::make_limited_ik_solver(source.cluster.skeleton, source.joints, name == "limits");
  if (name == "auto") return blend::ArmIkSolver{};  // see point.cpp
  return make_error("--ik '{}': expected auto, builtin, limits or nolimits", name);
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
  bool json = false;

  int Run() const {
    if (targets < 1) return fail("--targets must be at least 1", kExitUsage);
    auto source = blend::load_cluster_source(resolve_content_path(db), cluster);
    if (!source) return fail(source.error().message);
    const ClusterSource& s = **source;
    blend::SolveOptions options;
    options.units_per_metre = s.units_per_metre;
    options.tip_offset = s.tip_offset;
    auto solver = choose_ik(ik, s);
    if (!solver) return fail(solver.error().message, kExitUsage);
    options.ik = *solver;

    const Workspace ws;
    const float side = s.arm == Arm::kLeft ? 1.0f : -1.0f;  // +X is the character's left
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> azimuth(-ws.azimuth_across_deg, ws.azimuth_out_deg);
    std::uniform_real_distribution<float> elevation(ws.elevation_min_deg, ws.elevation_max_deg);
    std::uniform_real_distribution<float> distance(ws.distance_min_m, ws.distance_max_m);
    std::vector<double> final_mm, final_deg, blend_mm, iterations, solve_ms, solve_cpu_ms;
    int reachable = 0;
    std::map<std::string, int> failures;
    for (int i = 0; i < targets; ++i) {
      const float az = radians(side * azimuth(rng));
      const float el = radians(elevation(rng));
      const glm::vec3 dir(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
      const glm::vec3 target = s.prepared.shoulder_at_stroke + distance(rng) * s.units_per_metre * dir;
      auto r = blend::solve(s.prepared, target, options);
      if (!r) return fail(r.error().message);
      solve_ms.push_back(r->solve_ms);
      solve_cpu_ms.push_back(r->solve_cpu_ms);
      if (r->status != blend::SolveStatus::Ok) {
        ++failures[blend::to_string(r->status)];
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
                               {"final_error_mm", summary_json(blend::summarize(final_mm))},
                               {"final_error_deg", summary_json(blend::summarize(final_deg))},
                               {"blend_error_mm", summary_json(blend::summarize(blend_mm))},
                               {"iterations", summary_json(blend::summarize(iterations))},
                               {"solve_ms", summary_json(blend::summarize(solve_ms))},
                               {"solve_cpu_ms", summary_json(blend::summarize(solve_cpu_ms))},
                               {"examples", s.motions.size()},
                               {"frames", s.cluster.frame_count}};
    if (json) {
      std::printf("%s\n", out.dump(2).c_str());
    } else {
      const Summary fe = blend::summarize(final_mm), sm = blend::summarize(solve_ms),
                    cpu = blend::summarize(solve_cpu_ms);
      std::printf("%d targets, %d reachable (%.1f%%) with cluster %s (%zu examples, %s arm)\n", targets, reachable,
                  100.0 * reachable / targets, s.cluster.name.c_str(), s.motions.size(), arm_name(s.arm));
      for (const auto& [status, count] : failures) std::printf("  %s: %d\n", status.c_str(), count);
      std::printf("  final error: median %.5f mm, p99 %.5f mm, max %.5f mm\n", fe.median, fe.p99, fe.max);
      std::printf("  solve time: median %.3f ms, p99 %.3f ms, max %.3f ms (CPU: median %.3f ms)\n", sm.median, sm.p99,
                  sm.max, cpu.median);
    }
    return kExitOk;
  }
};

struct EvalLooJob {
  std::string db = "content/gestures/default.db";
  std::string cluster = "point";
  std::string ik = "builtin";
  float distance_m = 2.0f;
  bool json = false;

  int Run() const {
    if (!(distance_m > 0.0f)) return fail("--distance must be positive (metres)", kExitUsage);
    auto source = blend::load_cluster_source(resolve_content_path(db), cluster);
    if (!source) return fail(source.error().message);
    const ClusterSource& s = **source;
    blend::LeaveOneOutJob job;
    job.skeleton = &s.cluster.skeleton;
    job.arm = s.joints;
    job.motions = s.motion_pointers();
    job.stroke_frame = s.cluster.stroke_frame;
    job.compare_joints = s.compare_joints;
    job.distance = distance_m * s.units_per_metre;
    job.options.units_per_metre = s.units_per_metre;
    job.options.tip_offset = s.tip_offset;
    auto solver = choose_ik(ik, s);
    if (!solver) return fail(solver.error().message, kExitUsage);
    job.options.ik = *solver;
    std::map<std::string, blend::MethodScores> scores;
    job.out = &scores;
    if (Status st = job.Run(); !st) return fail("cluster '" + cluster + "': " + st.message());

    nlohmann::ordered_json methods;
    for (const char* name : blend::kLooMethods) {
      const blend::MethodScores& m = scores[name];
      methods[name] = {{"rms_deg", summary_json(blend::summarize(m.rms_deg), true)},
                       {"stroke_rms_deg", summary_json(blend::summarize(m.stroke_rms_deg), true)},
                       {"final_error_mm", summary_json(blend::summarize(m.final_error_mm), true)},
                       {"solve_ms", summary_json(blend::summarize(m.solve_ms), true)},
                       {"not_ok", m.failed}};
    }
    nlohmann::ordered_json out{{"examples", s.motions.size()},
                               {"distance_m", distance_m},
                               {"units_per_metre", s.units_per_metre},
                               {"methods", methods}};
    if (json) {
      std::printf("%s\n", out.dump(2).c_str());
    } else {
      std::printf("leave-one-out on %zu examples of %s, targets %.2f m along each finger ray\n", s.motions.size(),
                  s.cluster.name.c_str(), distance_m);
      std::printf("  %-18s %10s %12s %14s %10s\n", "method", "rms_deg", "stroke_rms", "final_err_mm", "solve_ms");
      for (const char* name : blend::kLooMethods) {
        const blend::MethodScores& m = scores[name];
        std::printf("  %-18s %10.3f %12.3f %14.4f %10.3f\n", name, blend::summarize(m.rms_deg).median,
                    blend::summarize(m.stroke_rms_deg).median, blend::summarize(m.final_error_mm).median,
                    blend::summarize(m.solve_ms).median);
      }
      std::printf("  (medians over the left-out examples)\n");
    }
    return kExitOk;
  }
};

void setup_eval(CLI::App& root, AppContext& context) {
  CLI::App* eval = root.add_subcommand("eval", "Evaluate inverse blending");
  eval->require_subcommand(1);

  auto point = std::make_shared<EvalPointJob>();
  CLI::App* p = eval->add_subcommand("point", "Random targets in the frontal workspace: errors, reach, solve time");
  p->add_option("--db", point->db, "Gesture database")->capture_default_str();
  p->add_option("--cluster", point->cluster, "Cluster")->capture_default_str();
  p->add_option("--targets", point->targets, "Number of targets")->capture_default_str();
  p->add_option("--seed", point->seed, "Random seed")->capture_default_str();
  p->add_option("--ik", point->ik, "Arm IK: auto, builtin, limits or nolimits")->capture_default_str();
  p->add_flag("--json", point->json, "Print JSON");
  p->callback([point, &context] { context.exit_code = point->Run(); });

  auto loo = std::make_shared<EvalLooJob>();
  CLI::App* l = eval->add_subcommand("loo", "Leave-one-out against baselines on real examples");
  l->add_option("--db", loo->db, "Gesture database")->required();
  l->add_option("--cluster", loo->cluster, "Cluster")->required();
  l->add_option("--distance", loo->distance_m, "Target distance along each example's finger ray, metres")
      ->capture_default_str();
  l->add_option("--ik", loo->ik, "Arm IK: auto, builtin, limits or nolimits")->capture_default_str();
  l->add_flag("--json", loo->json, "Print JSON");
  l->callback([loo, &context] { context.exit_code = loo->Run(); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(eval, dx::app::setup_eval);
