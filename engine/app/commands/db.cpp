// `deixis db import|list|remove|export|refine|replace|undo|settings`: the gesture database
// (docs/gestures.md).
//   import --db FILE --cluster NAME [--arm right|left] [--gesture point] [--json] FILES...
//       every glTF animation / BVH motion becomes one example on its own skeleton; stroke
//       detection and time alignment run at import. A motion without a clear stroke is refused
//       with the reason and the others still import; exit 1 when any was refused.
//   list [--db FILE] [--json]: clusters with arm, skeleton, example count, and each example's
//       stroke time and stroke wrist position.
//   remove --db FILE --cluster NAME [--example NAME]
//   export --db FILE --cluster NAME --out DIR [--format glb|bvh] [--aligned]: one file per
//       example (its source motion, or with --aligned the time-aligned one), named after it.
//   refine --db FILE --cluster NAME --example NAME [--stroke S] [--json] MOTION: merges one
//       demonstration into an example (time-aligned, weighted by its demonstrations).
//   replace --db FILE --cluster NAME --example NAME [--name NEW] [--stroke S] [--json] MOTION
//   undo --db FILE [--json]: undoes the newest change (import, refine, replace, remove, settings).
//   settings --db FILE --cluster NAME [--set JSON]: prints (or stores) the cluster's settings.
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/gesture/bvh_export.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/gesture/motion_file.hpp"
#include "deixis/gesture/stroke.hpp"

namespace dx::app {
namespace {

constexpr const char* kDefaultDb = "content/gestures/default.db";

struct DbOptions {
  std::string db = kDefaultDb;
  std::string cluster;
  std::string example;
  std::string arm = "right";
  std::string gesture = "point";
  std::vector<std::string> files;
  std::string out_dir;
  std::string format = "glb";
  std::string name;       // replace: the new name
  std::string settings;   // settings --set
  double stroke_s = -1.0;  // refine/replace: the candidate's stroke (detected when negative)
  bool aligned = false;
  bool json = false;
};

nlohmann::ordered_json vec_json(const glm::vec3& v) { return {v.x, v.y, v.z}; }

int run_import(const DbOptions& options) {
  auto arm = parse_arm(options.arm);
  if (!arm) {
    print_error("--arm: " + arm.error().message);
    return kExitUsage;
  }
  auto db = GestureDatabase::open(options.db, DbOpenMode::kCreate);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  nlohmann::ordered_json imported = nlohmann::ordered_json::array();
  nlohmann::ordered_json refused = nlohmann::ordered_json::array();
  auto refuse = [&](const std::string& file, const std::string& reason) {
    print_error(reason);
    refused.push_back({{"file", file}, {"reason", reason}});
  };
  for (const auto& file : options.files) {
    auto motions = load_motions(file);
    if (!motions) {
      refuse(file, motions.error().message);
      continue;
    }
    for (const auto& item : *motions) {
      ExampleInput input;
      input.cluster = options.cluster;
      input.gesture = options.gesture;
      input.arm = *arm;
      input.name = item.name;
      input.skeleton_name = item.skeleton_name;
      input.skeleton = &item.skeleton;
      input.motion = &item.motion;
      auto added = db->add_example(input);
      if (!added) {
        refuse(file, fmt::format("{}: {}", file, added.error().message));
        continue;
      }
      imported.push_back({{"name", added->name},
                          {"file", file},
                          {"stroke_time_s", added->stroke_time_s},
                          {"stroke_wrist", vec_json(added->stroke.wrist_position)}});
      if (!options.json)
        std::printf("imported %s: stroke at %.3f s of %.3f s\n", added->name.c_str(), added->stroke_time_s,
                    added->duration_s);
    }
  }
  if (options.json) {
    nlohmann::ordered_json out{{"db", options.db}, {"cluster", options.cluster}, {"imported", imported}, {"refused", refused}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%zu imported, %zu refused, cluster '%s' in %s\n", imported.size(), refused.size(),
                options.cluster.c_str(), options.db.c_str());
  }
  return refused.empty() ? kExitOk : kExitFailed;
}

nlohmann::ordered_json list_json(const std::vector<ClusterInfo>& clusters) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& c : clusters) {
    nlohmann::ordered_json examples = nlohmann::ordered_json::array();
    for (const auto& e : c.examples)
      examples.push_back({{"name", e.name},
                          {"stroke_time_s", e.stroke_time_s},
                          {"duration_s", e.duration_s},
                          {"frames", e.frame_count},
                          {"demonstrations", e.demonstrations},
                          {"stroke_wrist", vec_json(e.stroke.wrist_position)},
                          {"stroke_fingertip", vec_json(e.stroke.fingertip)},
                          {"stroke_direction", vec_json(e.stroke.direction)}});
    list.push_back({{"name", c.name},
                    {"gesture", c.gesture},
                    {"arm", arm_name(c.arm)},
                    {"skeleton", c.skeleton_name},
                    {"joints", c.joint_count},
                    {"example_count", c.examples.size()},
                    {"frame_rate", c.frame_rate},
                    {"frames", c.frame_count},
                    {"stroke_time_s", c.stroke_time_s},
                    {"duration_s", c.duration_s},
                    {"examples", examples}});
  }
  return {{"clusters", list}};
}

void print_list(const std::vector<ClusterInfo>& clusters) {
  if (clusters.empty()) std::printf("no clusters\n");
  for (const auto& c : clusters) {
    std::printf("cluster %s: gesture %s, %s arm, skeleton %s (%zu joints), %zu examples, aligned stroke %.3f s of %.3f s\n",
                c.name.c_str(), c.gesture.c_str(), arm_name(c.arm), c.skeleton_name.c_str(), c.joint_count,
                c.examples.size(), c.stroke_time_s, c.duration_s);
    for (const auto& e : c.examples)
      std::printf("  %-40s stroke %.3f s  wrist (%.3f, %.3f, %.3f)\n", e.name.c_str(), e.stroke_time_s,
                  e.stroke.wrist_position.x, e.stroke.wrist_position.y, e.stroke.wrist_position.z);
  }
}

int run_list(const DbOptions& options) {
  auto db = GestureDatabase::open(resolve_content_path(options.db), DbOpenMode::kReadOnly);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  auto clusters = db->list_clusters();
  if (!clusters) {
    print_error(clusters.error().message);
    return kExitFailed;
  }
  if (options.json)
    std::printf("%s\n", list_json(*clusters).dump(2).c_str());
  else
    print_list(*clusters);
  return kExitOk;
}

int run_remove(const DbOptions& options) {
  auto db = GestureDatabase::open(options.db, DbOpenMode::kReadWrite);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  const Status status = options.example.empty() ? db->remove_cluster(options.cluster)
                                                : db->remove_example(options.cluster, options.example);
  if (!status) {
    print_error(status.message());
    return kExitFailed;
  }
  return kExitOk;
}

// A file name from an example name: path separators and other awkward characters become '_'.
std::string file_stem(const std::string& name) {
  std::string out;
  for (unsigned char c : name) out.push_back(std::isalnum(c) || c == '-' || c == '_' || c == '.' ? char(c) : '_');
  return out.empty() || out[0] == '.' ? "_" + out : out;
}

int run_export(const DbOptions& options) {
  auto db = GestureDatabase::open(resolve_content_path(options.db), DbOpenMode::kReadOnly);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  auto cluster = db->load_cluster(options.cluster);
  if (!cluster) {
    print_error(cluster.error().message);
    return kExitFailed;
  }
  std::error_code error;
  std::filesystem::create_directories(options.out_dir, error);
  if (error) {
    print_error(fmt::format("{}: cannot create folder ({})", options.out_dir, error.message()));
    return kExitFailed;
  }
  for (const auto& example : cluster->examples) {
    const Motion& motion = options.aligned ? example.motion : example.source;
    const std::string path =
        (std::filesystem::path(options.out_dir) / (file_stem(example.name) + "." + options.format)).string();
    const Status status = options.format == "bvh" ? save_bvh(path, example.skeleton, motion)
                                                  : save_gltf_animation(path, example.skeleton, {motion});
    if (!status) {
      print_error(status.message());
      return kExitFailed;
    }
    std::printf("wrote %s\n", path.c_str());
  }
  return kExitOk;
}

// The one motion of a demonstration file (a file with several animations is ambiguous here).
Result<FileMotion> load_demonstration(const std::string& file) {
  auto motions = load_motions(file);
  if (!motions) return motions.error();
  if (motions->size() != 1)
    return make_error("{}: has {} animations; a demonstration is one motion", file, motions->size());
  return std::move(motions->front());
}

// The candidate's stroke: --stroke when given, else detected with the cluster's arm and
// pointing options.
Result<double> demonstration_stroke(const GestureDatabase& db, const DbOptions& options, const FileMotion& candidate) {
  if (options.stroke_s >= 0.0) return options.stroke_s;
  auto clusters = db.list_clusters();
  if (!clusters) return clusters.error();
  for (const auto& c : *clusters) {
    if (c.name != options.cluster) continue;
    auto rig = make_pointer_rig(candidate.skeleton, c.arm, c.pointing);
    if (!rig) return make_error("{}: {}", candidate.name, rig.error().message);
    auto stroke = detect_stroke(candidate.skeleton, candidate.motion, *rig);
    if (!stroke) return make_error("{}: {}", candidate.name, stroke.error().message);
    return stroke->stroke_time_s;
  }
  return make_error("{}: no cluster '{}'", db.path(), options.cluster);
}

nlohmann::ordered_json change_json(const DbOptions& options, const ExampleInfo& info) {
  return {{"db", options.db},
          {"cluster", options.cluster},
          {"example", info.name},
          {"demonstrations", info.demonstrations},
          {"stroke_time_s", info.stroke_time_s},
          {"stroke_wrist", vec_json(info.stroke.wrist_position)},
          {"stroke_direction", vec_json(info.stroke.direction)}};
}

Result<ExampleInfo> replace_with(GestureDatabase& db, const DbOptions& options, const FileMotion& candidate, double stroke) {
  ExampleInput input;
  input.cluster = options.cluster;
  input.name = options.name;
  input.skeleton_name = candidate.skeleton_name;
  input.skeleton = &candidate.skeleton;
  input.motion = &candidate.motion;
  input.stroke_time_s = stroke;
  auto clusters = db.list_clusters();
  if (!clusters) return clusters.error();
  for (const auto& c : *clusters)
    if (c.name == options.cluster) {
      input.gesture = c.gesture;
      input.arm = c.arm;
    }
  return db.replace_example(options.example, input);
}

// refine and replace: one demonstration file into one example.
int run_demonstration_change(const DbOptions& options, bool refine) {
  auto db = GestureDatabase::open(options.db, DbOpenMode::kReadWrite);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  auto candidate = load_demonstration(options.files.front());
  if (!candidate) {
    print_error(candidate.error().message);
    return kExitFailed;
  }
  auto stroke = demonstration_stroke(*db, options, *candidate);
  if (!stroke) {
    print_error(stroke.error().message);
    return kExitFailed;
  }
  auto info = refine ? db->refine_example(options.cluster, options.example, candidate->skeleton, candidate->motion, *stroke)
                     : replace_with(*db, options, *candidate, *stroke);
  if (!info) {
    print_error(info.error().message);
    return kExitFailed;
  }
  if (options.json)
    std::printf("%s\n", change_json(options, *info).dump(2).c_str());
  else if (refine)
    std::printf("refined %s: %d demonstrations, stroke at %.3f s\n", info->name.c_str(), info->demonstrations,
                info->stroke_time_s);
  else
    std::printf("replaced %s: stroke at %.3f s of %.3f s\n", info->name.c_str(), info->stroke_time_s, info->duration_s);
  return kExitOk;
}

int run_undo(const DbOptions& options) {
  auto db = GestureDatabase::open(options.db, DbOpenMode::kReadWrite);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  auto undone = db->undo_last_change();
  if (!undone) {
    print_error(undone.error().message);
    return kExitFailed;
  }
  if (options.json)
    std::printf("%s\n", nlohmann::ordered_json({{"db", options.db}, {"undone", *undone}}).dump(2).c_str());
  else
    std::printf("%s\n", undone->c_str());
  return kExitOk;
}

int run_settings(const DbOptions& options) {
  const bool write = !options.settings.empty();
  auto db = GestureDatabase::open(options.db, write ? DbOpenMode::kReadWrite : DbOpenMode::kReadOnly);
  if (!db) {
    print_error(db.error().message);
    return kExitFailed;
  }
  if (write)
    if (auto s = db->set_cluster_settings(options.cluster, options.settings); !s) {
      print_error(s.message());
      return kExitFailed;
    }
  auto settings = db->cluster_settings(options.cluster);
  if (!settings) {
    print_error(settings.error().message);
    return kExitFailed;
  }
  std::printf("%s\n", settings->c_str());
  return kExitOk;
}

// The options refine and replace share.
CLI::App* add_demonstration_command(CLI::App* db, const char* name, const char* description,
                                    const std::shared_ptr<DbOptions>& options) {
  CLI::App* command = db->add_subcommand(name, description);
  command->add_option("--db", options->db, "Gesture database")->required();
  command->add_option("--cluster", options->cluster, "Cluster name")->required();
  command->add_option("--example", options->example, "Example name")->required();
  command->add_option("--stroke", options->stroke_s, "The demonstration's stroke time in seconds (default: detected)")
      ->check(CLI::PositiveNumber);
  command->add_flag("--json", options->json,
                    "Print JSON: {db, cluster, example, demonstrations, stroke_time_s, stroke_wrist, stroke_direction}");
  command->add_option("motion", options->files, "The demonstration: a .glb/.gltf/.vrm/.bvh file with one motion")
      ->required()->expected(1);
  return command;
}

void setup_db(CLI::App& root, AppContext& context) {
  CLI::App* db = root.add_subcommand("db", "The gesture database: import, list, remove and export gesture examples");
  db->require_subcommand(1);

  auto import_options = std::make_shared<DbOptions>();
  CLI::App* import = db->add_subcommand("import", "Import glTF animations or BVH motions as examples of a cluster");
  import->add_option("--db", import_options->db, "Gesture database (created when missing)")->required();
  import->add_option("--cluster", import_options->cluster, "Cluster name (created when new)")->required();
  import->add_option("--arm", import_options->arm, "Arm of the gesture: right or left")
      ->check(CLI::IsMember({"right", "left"}))->capture_default_str();
  import->add_option("--gesture", import_options->gesture, "Gesture type")->capture_default_str();
  import->add_flag("--json", import_options->json, "Print JSON: {db, cluster, imported: [{name, file, stroke_time_s, stroke_wrist}], refused: [{file, reason}]}");
  import->add_option("files", import_options->files, ".glb/.gltf/.vrm/.bvh files")->required();
  import->callback([import_options, &context] { context.exit_code = run_import(*import_options); });

  auto list_options = std::make_shared<DbOptions>();
  CLI::App* list = db->add_subcommand("list", "List clusters and their examples");
  list->add_option("--db", list_options->db, "Gesture database")->capture_default_str();
  list->add_flag("--json", list_options->json,
                 "Print JSON: {clusters: [{name, gesture, arm, skeleton, example_count, ..., examples: [{name, stroke_time_s, stroke_wrist}]}]}");
  list->callback([list_options, &context] { context.exit_code = run_list(*list_options); });

  auto remove_options = std::make_shared<DbOptions>();
  CLI::App* remove = db->add_subcommand("remove", "Remove one example, or a whole cluster");
  remove->add_option("--db", remove_options->db, "Gesture database")->required();
  remove->add_option("--cluster", remove_options->cluster, "Cluster name")->required();
  remove->add_option("--example", remove_options->example, "Example name (default: the whole cluster)");
  remove->callback([remove_options, &context] { context.exit_code = run_remove(*remove_options); });

  auto export_options = std::make_shared<DbOptions>();
  CLI::App* exporter = db->add_subcommand("export", "Write a cluster's examples as glTF (.glb) or BVH files");
  exporter->add_option("--db", export_options->db, "Gesture database")->capture_default_str();
  exporter->add_option("--cluster", export_options->cluster, "Cluster name")->required();
  exporter->add_option("--out", export_options->out_dir, "Output folder (created when missing)")->required();
  exporter->add_option("--format", export_options->format, "glb or bvh")
      ->check(CLI::IsMember({"glb", "bvh"}))->capture_default_str();
  exporter->add_flag("--aligned", export_options->aligned, "Write the time-aligned motions instead of the sources");
  exporter->callback([export_options, &context] { context.exit_code = run_export(*export_options); });

  auto refine_options = std::make_shared<DbOptions>();
  add_demonstration_command(db, "refine", "Merge a demonstration into an example (weighted by its demonstrations)",
                            refine_options)
      ->callback([refine_options, &context] { context.exit_code = run_demonstration_change(*refine_options, true); });

  auto replace_options = std::make_shared<DbOptions>();
  CLI::App* replace = add_demonstration_command(db, "replace", "Replace an example by a demonstration", replace_options);
  replace->add_option("--name", replace_options->name, "New name for the example (default: kept)");
  replace->callback([replace_options, &context] { context.exit_code = run_demonstration_change(*replace_options, false); });

  auto undo_options = std::make_shared<DbOptions>();
  CLI::App* undo = db->add_subcommand("undo", "Undo the newest change (import, refine, replace, remove, settings)");
  undo->add_option("--db", undo_options->db, "Gesture database")->required();
  undo->add_flag("--json", undo_options->json, "Print JSON: {db, undone}");
  undo->callback([undo_options, &context] { context.exit_code = run_undo(*undo_options); });

  auto settings_options = std::make_shared<DbOptions>();
  CLI::App* settings = db->add_subcommand("settings", "Print a cluster's settings (JSON), or store new ones with --set");
  settings->add_option("--db", settings_options->db, "Gesture database")->required();
  settings->add_option("--cluster", settings_options->cluster, "Cluster name")->required();
  settings->add_option("--set", settings_options->settings, "New settings: a JSON object");
  settings->callback([settings_options, &context] { context.exit_code = run_settings(*settings_options); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(db, dx::app::setup_db);
