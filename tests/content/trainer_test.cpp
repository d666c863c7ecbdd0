// The generated trainer: byte-exact regeneration, the skeleton the rig table promises, and a
// body that is a plausible skinned person (size, weights, normals, materials).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "deixis/asset/gltf_import.hpp"
#include "trainer_glb.hpp"
#include "trainer_mesh.hpp"
#include "trainer_rig.hpp"

namespace {

const std::string kTrainerPath = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

TEST(Trainer, CommittedFileIsWhatTheGeneratorWrites) {
  const auto committed = read_bytes(kTrainerPath);
  ASSERT_FALSE(committed.empty()) << kTrainerPath << " missing";
  const auto generated = dx::trainer::build_trainer_glb();
  EXPECT_EQ(generated.size(), committed.size());
  EXPECT_TRUE(generated == committed)
      << "content/characters/trainer.glb is stale: cmake --build <build> --target regenerate_trainer";
  EXPECT_LT(committed.size(), 2u << 20);
}

TEST(Trainer, GenerationIsDeterministicAndTheJobWritesTheSameBytes) {
  const auto a = dx::trainer::build_trainer_glb();
  const auto b = dx::trainer::build_trainer_glb();
  EXPECT_TRUE(a == b);
  const std::string out = std::string(DEIXIS_TEST_BINARY_DIR) + "/trainer_job.glb";
  dx::trainer::TrainerStats stats;
  ASSERT_TRUE((dx::trainer::MakeTrainerJob{out, &stats}.Run().ok()));
  EXPECT_TRUE(read_bytes(out) == a);
  EXPECT_EQ(stats.bytes, a.size());
  EXPECT_LE(stats.triangles, 50000u);
  EXPECT_FALSE(dx::trainer::MakeTrainerJob{"/nonexistent-dir/x.glb"}.Run().ok());
}

class TrainerFile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto loaded = dx::load_gltf(kTrainerPath);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    model_ = new dx::Model(std::move(*loaded));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static dx::Model* model_;

  glm::vec3 model_position(const std::string& name) const {
    const auto& s = model_->skeleton;
    auto j = s.find(name);
    EXPECT_TRUE(j.has_value()) << name;
    glm::vec3 p(0.0f);
    for (int k = j.value_or(0); k >= 0; k = s.parents[k]) p += s.rest_local[k].translation;
    return p;
  }
};
dx::Model* TrainerFile::model_ = nullptr;

TEST_F(TrainerFile, SkeletonIsTheRigTable) {
  ASSERT_NE(model_, nullptr);
  const auto& s = model_->skeleton;
  for (const auto& joint : dx::trainer::rig_joints()) {
    auto j = s.find(joint.name);
    ASSERT_TRUE(j.has_value()) << joint.name;
    const int parent = s.parents[*j];
    if (joint.parent < 0) {
      EXPECT_EQ(parent, -1) << joint.name;
    } else {
      ASSERT_GE(parent, 0) << joint.name;
      EXPECT_EQ(s.joint_names[parent], dx::trainer::rig_joints()[joint.parent].name);
    }
    const glm::quat r = s.rest_local[*j].rotation;  // identity: frames aligned with the model axes
    EXPECT_NEAR(std::fabs(r.w), 1.0f, 1e-6f) << joint.name;
    EXPECT_NEAR(glm::length(model_position(joint.name) - joint.position), 0.0f, 2e-6f) << joint.name;
  }
}

TEST_F(TrainerFile, LeftAndRightMirrorAcrossX) {
  ASSERT_NE(model_, nullptr);
  int pairs = 0;
  for (const std::string& name : model_->skeleton.joint_names) {
    if (!name.starts_with("Left")) continue;
    const std::string right = "Right" + name.substr(4);
    ASSERT_TRUE(model_->skeleton.find(right).has_value()) << right;
    const glm::vec3 l = model_position(name), r = model_position(right);
    EXPECT_NEAR(l.x, -r.x, 1e-6f) << name;
    EXPECT_NEAR(l.y, r.y, 1e-6f) << name;
    EXPECT_NEAR(l.z, r.z, 1e-6f) << name;
    EXPECT_GT(l.x, 0.0f) << name << " is not on the trainer's left (+X)";
    ++pairs;
  }
  EXPECT_EQ(pairs, 29);  // eye, 4 arm, 20 finger (with tips), 4 leg joints
}

TEST_F(TrainerFile, HasEveryJointTheIssueAsksFor) {
  ASSERT_NE(model_, nullptr);
  std::vector<std::string> names = {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head"};
  for (std::string side : {"Left", "Right"}) {
    for (const char* j : {"Shoulder", "UpperArm", "LowerArm", "Hand", "UpperLeg", "LowerLeg", "Foot", "Toes",
                          "IndexTip", "ThumbMetacarpal", "ThumbProximal", "ThumbDistal"})
      names.push_back(side + j);
    for (const char* f : {"Index", "Middle", "Ring", "Little"})
      for (const char* seg : {"Proximal", "Intermediate", "Distal"}) names.push_back(side + f + seg);
  }
  for (const auto& n : names) EXPECT_TRUE(model_->skeleton.find(n).has_value()) << n;
}

TEST_F(TrainerFile, TPoseInMetresFacingPlusZWithLeftOnPlusX) {
  ASSERT_NE(model_, nullptr);
  const glm::vec3 lhand = model_position("LeftHand"), larm = model_position("LeftUpperArm");
  EXPECT_GT(lhand.x, larm.x + 0.4f);  // arm along +X
  EXPECT_NEAR(lhand.y, larm.y, 0.02f);
  EXPECT_NEAR(lhand.z, larm.z, 0.02f);
  EXPECT_LT(model_position("RightHand").x, -0.6f);
  EXPECT_GT(model_position("LeftEye").z, model_position("Head").z + 0.05f);   // looks along +Z
  EXPECT_GT(model_position("LeftToes").z, model_position("LeftFoot").z + 0.05f);
  EXPECT_GT(model_position("LeftIndexTip").x, model_position("LeftIndexProximal").x + 0.05f);

  glm::vec3 lo(1e9f), hi(-1e9f);
  size_t triangles = 0;
  for (const auto& mesh : model_->meshes)
    for (const auto& p : mesh.primitives) {
      for (const auto& v : p.positions) { lo = glm::min(lo, v); hi = glm::max(hi, v); }
      triangles += p.indices.size() / 3;
    }
  EXPECT_NEAR(hi.y, 1.75f, 0.03f);    // height
  EXPECT_NEAR(lo.y, 0.0f, 0.01f);     // standing on the floor
  EXPECT_NEAR(hi.x, -lo.x, 0.01f);    // symmetric arm span
  EXPECT_GT(hi.x - lo.x, 1.6f);
  EXPECT_LE(triangles, 50000u);
  EXPECT_GT(triangles, 5000u);        // smooth surfaces, not boxes
}

TEST_F(TrainerFile, SkinWeightsAreNormalisedAndBlendAcrossTheElbow) {
  ASSERT_NE(model_, nullptr);
  ASSERT_EQ(model_->skins.size(), 1u);
  const dx::Skin& skin = model_->skins[0];
  const int upper = *model_->skeleton.find("LeftUpperArm"), lower = *model_->skeleton.find("LeftLowerArm");
  const float elbow_x = model_position("LeftLowerArm").x;
  // (x, weight of the lower arm) for the forearm/upper-arm skin around the elbow.
  std::vector<std::pair<float, float>> samples;
  for (const auto& mesh : model_->meshes)
    for (const auto& p : mesh.primitives) {
      ASSERT_EQ(p.weights.size(), p.positions.size());
      for (size_t v = 0; v < p.positions.size(); ++v) {
        float sum = 0.0f, w_lower = 0.0f, w_upper = 0.0f;
        for (int k = 0; k < 4; ++k) {
          sum += p.weights[v][k];
          ASSERT_LT(p.joints[v][k], skin.joints.size());
          const int joint = skin.joints[p.joints[v][k]];
          if (joint == lower) w_lower += p.weights[v][k];
          if (joint == upper) w_upper += p.weights[v][k];
        }
        EXPECT_NEAR(sum, 1.0f, 1e-3f);
        const glm::vec3 q = p.positions[v];
        if (std::fabs(q.x - elbow_x) < 0.06f && std::fabs(q.y - 1.43f) < 0.06f && std::fabs(q.z) < 0.06f &&
            w_lower + w_upper > 0.99f)
          samples.push_back({q.x, w_lower});
      }
    }
  ASSERT_GT(samples.size(), 50u);
  std::sort(samples.begin(), samples.end());
  int blended = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].second > 0.1f && samples[i].second < 0.9f) ++blended;
    if (i > 0) {
      EXPECT_GE(samples[i].second + 1e-3f, samples[i - 1].second) << "at x=" << samples[i].first;
    }
  }
  EXPECT_GT(blended, 10) << "no smooth hand-over from upper arm to forearm";
  EXPECT_LT(samples.front().second, 0.01f);
  EXPECT_GT(samples.back().second, 0.99f);
}

TEST_F(TrainerFile, FacesPointOutwardsAndBindMatricesMatchTheRest) {
  ASSERT_NE(model_, nullptr);
  double volume = 0.0;
  size_t agree = 0, total = 0;
  for (const auto& mesh : model_->meshes)
    for (const auto& p : mesh.primitives) {
      ASSERT_EQ(p.normals.size(), p.positions.size());
      for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
        const glm::vec3 a = p.positions[p.indices[t]], b = p.positions[p.indices[t + 1]], c = p.positions[p.indices[t + 2]];
        const glm::vec3 face = glm::cross(b - a, c - a);
        volume += glm::dot(a, glm::cross(b, c)) / 6.0;
        if (glm::length(face) < 1e-12f) continue;
        ++total;
        const glm::vec3 n = p.normals[p.indices[t]] + p.normals[p.indices[t + 1]] + p.normals[p.indices[t + 2]];
        if (glm::dot(face, n) > 0.0f) ++agree;
      }
    }
  EXPECT_GT(volume, 0.03);  // a person is roughly 0.06-0.08 m^3; inverted winding would be negative
  EXPECT_LT(volume, 0.2);
  EXPECT_GT(static_cast<double>(agree) / total, 0.99);

  const dx::Skin& skin = model_->skins[0];
  for (size_t k = 0; k < skin.joints.size(); ++k) {
    const std::string& name = model_->skeleton.joint_names[skin.joints[k]];
    const glm::mat4 bind = glm::translate(glm::mat4(1.0f), model_position(name));
    const glm::mat4 product = skin.inverse_bind[k] * bind;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(product[c][r], c == r ? 1.0f : 0.0f, 1e-5f) << name;
  }
}

TEST_F(TrainerFile, SkinAndClothingMaterials) {
  ASSERT_NE(model_, nullptr);
  std::map<std::string, glm::vec4> colors;
  for (const auto& m : model_->materials) colors[m.name] = m.base_color_factor;
  ASSERT_TRUE(colors.contains("Skin"));
  ASSERT_TRUE(colors.contains("Shirt"));
  ASSERT_TRUE(colors.contains("Trousers"));
  EXPECT_GT(glm::length(colors["Skin"] - colors["Shirt"]), 0.2f);
  // Every material is used by some primitive.
  std::set<int> used;
  for (const auto& mesh : model_->meshes)
    for (const auto& p : mesh.primitives) used.insert(p.material);
  EXPECT_EQ(used.size(), model_->materials.size());
}

}  // namespace
