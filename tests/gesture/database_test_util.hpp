#pragma once
// Helpers for the gesture database tests (schema 2, undo, faults): raw SQL on a file, exact
// fingerprints of its content, and a fixture of synthetic demonstrations with known strokes.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstring>
#include <string>
#include <vector>

#include "deixis/gesture/database.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx::test {

// Direct SQL on a file, bypassing GestureDatabase.
struct RawSql {
  sqlite3* db = nullptr;
  explicit RawSql(const std::string& path) { sqlite3_open(path.c_str(), &db); }
  RawSql(const RawSql&) = delete;
  ~RawSql() { sqlite3_close(db); }
  // Runs SQL; the error text when it fails, "" when it worked.
  std::string exec(const std::string& sql) {
    char* message = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) == SQLITE_OK) return "";
    std::string text = message ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    return text.empty() ? "failed" : text;
  }
  // The first column of the first row as text ("" when there is none).
  std::string text(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    std::string out;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK && sqlite3_step(stmt) == SQLITE_ROW &&
        sqlite3_column_text(stmt, 0))
      out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    sqlite3_finalize(stmt);
    return out;
  }
  int64_t integer(const std::string& sql) { return std::stoll("0" + text(sql)); }
  std::vector<std::string> column(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    std::vector<std::string> out;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK)
      while (sqlite3_step(stmt) == SQLITE_ROW)
        out.push_back(sqlite3_column_text(stmt, 0) ? reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)) : "");
    sqlite3_finalize(stmt);
    return out;
  }
};

// Every row of every table (or only the data tables: skeletons, clusters, examples), typed
// and exact (doubles as hex floats, BLOBs byte for byte), in table name and rowid order.
inline std::string content_fingerprint(const std::string& path, bool data_only = false) {
  RawSql raw(path);
  std::string out;
  const std::string filter = data_only ? " AND name IN ('skeletons', 'clusters', 'examples')" : "";
  for (const std::string& table : raw.column("SELECT name FROM sqlite_master WHERE type = 'table'" + filter + " ORDER BY name")) {
    out += "[" + table + "]\n";
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(raw.db, ("SELECT * FROM " + table + " ORDER BY rowid").c_str(), -1, &stmt, nullptr) != SQLITE_OK)
      return "unreadable: " + std::string(sqlite3_errmsg(raw.db));
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(stmt); ++c) {
        char number[64];
        switch (sqlite3_column_type(stmt, c)) {
          case SQLITE_INTEGER: out += "i" + std::to_string(sqlite3_column_int64(stmt, c)); break;
          case SQLITE_FLOAT: std::snprintf(number, sizeof number, "f%a", sqlite3_column_double(stmt, c)); out += number; break;
          case SQLITE_NULL: out += "n"; break;
          default: {
            const auto* bytes = static_cast<const char*>(sqlite3_column_blob(stmt, c));
            const int n = sqlite3_column_bytes(stmt, c);
            out += "b" + std::to_string(n) + ":" + std::string(bytes ? bytes : "", bytes ? size_t(n) : 0);
          }
        }
        out += "|";
      }
      out += "\n";
    }
    sqlite3_finalize(stmt);
  }
  return out;
}

// What a reader sees through the API: every cluster with its settings and every example's
// metadata, demonstrations, skeleton and source motion bytes.
inline std::string loaded_state(const GestureDatabase& db) {
  std::string out;
  auto clusters = db.list_clusters();
  if (!clusters) return "error: " + clusters.error().message;
  auto bytes = [](const void* p, size_t n) { return std::string(static_cast<const char*>(p), n); };
  for (const ClusterInfo& info : *clusters) {
    auto cluster = db.load_cluster(info.name);
    if (!cluster) return "error: " + cluster.error().message;
    auto settings = db.cluster_settings(info.name);
    out += fmt::format("cluster {} {} {} {} {} {} {} settings {}\n", info.name, info.gesture, arm_name(info.arm),
                       info.skeleton_name, info.frame_rate, info.frame_count, info.stroke_time_s,
                       settings ? *settings : settings.error().message);
    for (size_t i = 0; i < info.examples.size(); ++i) {
      const ExampleInfo& e = info.examples[i];
      const GestureExample& g = cluster->examples.at(i);
      out += fmt::format("  {} stroke {} frames {} rate {} demos {} dir {} {} {}\n", e.name, e.stroke_time_s,
                         e.frame_count, e.frame_rate, e.demonstrations, e.stroke.direction.x, e.stroke.direction.y,
                         e.stroke.direction.z);
      out += bytes(g.source.rotations.data(), g.source.rotations.size() * sizeof(glm::quat));
      out += bytes(g.source.root_translations.data(), g.source.root_translations.size() * sizeof(glm::vec3));
      for (const Transform& t : g.skeleton.rest_local) out += bytes(&t.translation, sizeof t.translation);
      out += "\n";
    }
  }
  return out;
}

// Synthetic demonstrations on the test arm skeleton: strokes at known times, pointing in
// different directions (forward swing 20, 40, 60 degrees).
struct Demonstrations {
  Skeleton skeleton = make_arm_skeleton();
  std::vector<Motion> motions;
  std::vector<double> strokes = {0.9, 1.2, 1.5};
  Demonstrations() {
    for (size_t i = 0; i < strokes.size(); ++i) {
      GestureSpec spec;
      spec.name = "ex" + std::to_string(i);
      spec.stroke = strokes[i];
      spec.frames = 80 + 10 * int(i);
      spec.return_end = (spec.frames - 6) / 30.0;
      spec.forward_deg = 20.0f + 20.0f * float(i);
      motions.push_back(make_gesture_motion(skeleton, spec));
    }
  }
  ExampleInput input(size_t i, const std::string& name = "", const std::string& cluster = "point") const {
    ExampleInput in;
    in.cluster = cluster;
    in.name = name.empty() ? motions[i].name : name;
    in.skeleton_name = "test_arm";
    in.skeleton = &skeleton;
    in.motion = &motions[i];
    return in;
  }
};

// The largest geodesic angle (degrees) between corresponding rotations of two motions.
inline float max_rotation_difference_deg(const Motion& a, const Motion& b) {
  float worst = 0.0f;
  for (size_t i = 0; i < std::min(a.rotations.size(), b.rotations.size()); ++i) {
    const float d = std::min(1.0f, std::fabs(glm::dot(glm::normalize(a.rotations[i]), glm::normalize(b.rotations[i]))));
    worst = std::max(worst, glm::degrees(2.0f * std::acos(d)));
  }
  return worst;
}

}  // namespace dx::test
