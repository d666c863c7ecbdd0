// Changes made during a demonstration session: refine (merge a demonstration into an example),
// replace, and the per-cluster settings. Each is one transaction with its journal entry.
#include <cmath>

#include <nlohmann/json.hpp>

#include "database_impl.hpp"

namespace dx {

namespace {

bool strictly_inside(double t, const Motion& motion) { return t > 0.0 && t < motion.duration(); }

// Source time of `candidate` for time t of the example: start -> stroke -> end piecewise linear.
double candidate_time(double t, double example_stroke, double example_duration, double candidate_stroke,
                      double candidate_duration) {
  if (t <= example_stroke) return t * (candidate_stroke / example_stroke);
  return candidate_stroke +
         (t - example_stroke) * ((candidate_duration - candidate_stroke) / (example_duration - example_stroke));
}

// q moved towards `towards` by `weight`, on q's hemisphere (q and -q are one rotation).
glm::quat blend_rotation(const glm::quat& q, glm::quat towards, float weight) {
  if (glm::dot(q, towards) < 0.0f) towards = -towards;
  return glm::normalize(glm::slerp(q, towards, weight));
}

}  // namespace

Result<Motion> merge_demonstration(const Motion& example, double example_stroke_s, int demonstrations,
                                   const Motion& candidate, double candidate_stroke_s) {
  if (example.joint_count != candidate.joint_count)
    return make_error("the candidate has {} joints, the example {}", candidate.joint_count, example.joint_count);
  if (example.frame_count() < 2 || candidate.frame_count() < 2)
    return make_error("a motion of fewer than 2 frames cannot be merged");
  if (!strictly_inside(example_stroke_s, example))
    return make_error("the example's stroke at {:.3f} s is not strictly inside it (0 to {:.3f} s)", example_stroke_s,
                      example.duration());
  if (!strictly_inside(candidate_stroke_s, candidate))
    return make_error("the candidate's stroke at {:.3f} s is not strictly inside it (0 to {:.3f} s)", candidate_stroke_s,
                      candidate.duration());
  if (demonstrations < 1) return make_error("an example averages at least 1 demonstration, not {}", demonstrations);

  const float weight = 1.0f / float(demonstrations + 1);
  const size_t last = example.frame_count() - 1;
  Motion merged = example;
  std::vector<glm::quat> sampled(candidate.joint_count);
  glm::vec3 root{0.0f};
  for (size_t k = 0; k <= last; ++k) {
    // The first and last frames land exactly on the candidate's.
    const double t = k / double(example.frame_rate);
    const double source = k == 0      ? 0.0
                          : k == last ? candidate.duration()
                                      : candidate_time(t, example_stroke_s, example.duration(), candidate_stroke_s,
                                                       candidate.duration());
    SampleMotionJob sampler{&candidate, source, &root, sampled};
    if (!sampler.Run()) return make_error("the candidate cannot be sampled at {:.3f} s", source);
    merged.root_translations[k] = glm::mix(example.root_translations[k], root, weight);
    auto rotations = merged.frame_rotations(k);
    for (size_t j = 0; j < rotations.size(); ++j) rotations[j] = blend_rotation(rotations[j], sampled[j], weight);
  }
  return merged;
}

Result<ExampleInfo> GestureDatabase::refine_example(std::string_view cluster, std::string_view example,
                                                    const Skeleton& skeleton, const Motion& candidate,
                                                    double candidate_stroke_s) {
  const std::string label = fmt::format("refining example '{}' of cluster '{}'", example, cluster);
  if (auto s = skeleton.validate(); !s) return impl_->fail(fmt::format("{}: {}", label, s.message()));
  if (auto s = candidate.validate(skeleton); !s) return impl_->fail(fmt::format("{}: {}", label, s.message()));
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s.error();
  auto row = impl_->require_cluster(cluster);
  if (!row) return row.error();
  if (auto s = impl_->check_topology(skeleton, *row, label); !s) return s.error();
  auto found = impl_->find_example(row->id, example, /*with_motion=*/true);
  if (!found) return found.error();
  if (!*found) return impl_->fail(fmt::format("cluster '{}' has no example '{}'", cluster, example));
  ExampleRow& target = **found;

  ExampleInfo& info = target.info;
  auto merged = merge_demonstration(target.motion, info.stroke_time_s, info.demonstrations, candidate, candidate_stroke_s);
  if (!merged) return impl_->fail(fmt::format("{}: {}", label, merged.error().message));
  auto example_skeleton = impl_->read_skeleton(target.skeleton_id);
  if (!example_skeleton) return example_skeleton.error();
  auto arm = parse_arm(row->arm);
  if (!arm) return impl_->fail(fmt::format("broken gesture database: cluster '{}': {}", cluster, arm.error().message));
  auto rig = make_pointer_rig(*example_skeleton, *arm, row->pointing);
  if (!rig) return impl_->fail(fmt::format("{}: {}", label, rig.error().message));
  info.demonstrations += 1;
  info.stroke = pointing_at(*example_skeleton, *rig, *merged, info.stroke_time_s);

  auto journal = impl_->journal_record({"refine", describe_change("refine", example, cluster), row->id, false, {target.id}});
  if (!journal) return journal.error();
  if (auto s = impl_->update_example(target.id, target.skeleton_id, info, *merged); !s) return s.error();
  if (auto s = impl_->update_timing(row->id); !s) return s.error();
  if (auto s = impl_->commit(transaction, "committing the refined example"); !s) return s.error();
  return info;
}

Result<ExampleInfo> GestureDatabase::replace_example(std::string_view example, const ExampleInput& input) {
  const std::string label = fmt::format("replacing example '{}' of cluster '{}'", example, input.cluster);
  if (auto s = validate_input(input, label, /*need_name=*/false); !s) return impl_->fail(s.message());
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s.error();
  auto row = impl_->require_cluster(input.cluster);
  if (!row) return row.error();
  if (auto s = impl_->check_compatible(input, *row, label); !s) return s.error();
  auto found = impl_->find_example(row->id, example, /*with_motion=*/false);
  if (!found) return found.error();
  if (!*found) return impl_->fail(fmt::format("cluster '{}' has no example '{}'", input.cluster, example));
  const std::string name = input.name.empty() ? std::string(example) : input.name;
  if (name != example) {
    auto taken = impl_->find_example(row->id, name, /*with_motion=*/false);
    if (!taken) return taken.error();
    if (*taken) return impl_->fail(fmt::format("{}: cluster '{}' already has an example '{}'", label, input.cluster, name));
  }
  auto info = impl_->analyse(input, row->pointing, label);
  if (!info) return info.error();
  info->name = name;

  auto skeleton_id = impl_->store_skeleton(*input.skeleton, input.skeleton_name.empty() ? name : input.skeleton_name);
  if (!skeleton_id) return skeleton_id.error();
  std::string description = describe_change("replace", example, input.cluster);
  if (name != example)
    description = fmt::format("replace of '{}' (now '{}') in cluster '{}'", example, name, input.cluster);
  auto journal = impl_->journal_record({"replace", description, row->id, false, {(*found)->id}});
  if (!journal) return journal.error();
  if (auto s = impl_->update_example((*found)->id, *skeleton_id, *info, *input.motion); !s) return s.error();
  if (auto s = impl_->update_timing(row->id); !s) return s.error();
  if (auto s = impl_->remove_orphan_skeletons(); !s) return s.error();
  if (auto s = impl_->commit(transaction, "committing the replaced example"); !s) return s.error();
  return info;
}

Result<std::string> GestureDatabase::cluster_settings(std::string_view cluster) const {
  auto row = impl_->require_cluster(cluster);
  if (!row) return row.error();
  if (impl_->version < 2) return std::string("{}");  // a version 1 file (read-only) has none
  auto stmt = sql::Statement::prepare(impl_->db, "SELECT settings FROM clusters WHERE id = ?1");
  if (!stmt) return impl_->sql_fail("reading the cluster settings", stmt.error().message);
  stmt->bind(1, row->id);
  if (auto r = stmt->step(); !r || !*r)
    return impl_->sql_fail("reading the cluster settings", r ? "no row" : r.error().message);
  return stmt->text(0);
}

Status GestureDatabase::set_cluster_settings(std::string_view cluster, std::string_view json) {
  nlohmann::ordered_json parsed;
  try {
    parsed = nlohmann::ordered_json::parse(std::string(json));
  } catch (const nlohmann::json::parse_error& e) {
    return impl_->fail(fmt::format("settings of cluster '{}' are not JSON ({})", cluster, e.what()));
  }
  if (!parsed.is_object())
    return impl_->fail(fmt::format("settings of cluster '{}' must be a JSON object, not {}", cluster, parsed.type_name()));
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s;
  auto row = impl_->require_cluster(cluster);
  if (!row) return row.error();
  auto journal = impl_->journal_record({"settings", fmt::format("settings of cluster '{}'", cluster), row->id, false, {}});
  if (!journal) return journal.error();
  auto update = sql::Statement::prepare(impl_->db, "UPDATE clusters SET settings = ?1 WHERE id = ?2");
  if (!update) return impl_->sql_fail("storing the cluster settings", update.error().message);
  update->bind(1, parsed.dump()).bind(2, row->id);
  if (auto s = update->run(); !s) return impl_->sql_fail("storing the cluster settings", s.message());
  return impl_->commit(transaction, "committing the cluster settings");
}

}  // namespace dx
