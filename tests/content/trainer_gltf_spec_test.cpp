// The generated trainer keeps the glTF 2.0 rules the Khronos validator checks (its run is in
// tests/asset/gltf_validator_test.cpp): accessor bounds are exactly the stored floats, and joint
// slots with zero weight name joint 0.
#include <gtest/gtest.h>

#include "support/glb_file.hpp"
#include "trainer_glb.hpp"

namespace {

// Each test writes its own file: ctest runs the two tests of this file at once.
dx::test::GlbFile generated_trainer() {
  const std::string path = std::string(DEIXIS_TEST_BINARY_DIR) + "/trainer_spec_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".glb";
  EXPECT_TRUE((dx::trainer::MakeTrainerJob{path}.Run().ok()));
  dx::test::GlbFile glb;
  std::string error;
  EXPECT_TRUE(dx::test::read_glb(path, glb, error)) << error;
  return glb;
}

TEST(TrainerGltfSpec, PositionBoundsAreExactlyTheStoredFloats) {
  const auto glb = generated_trainer();
  size_t checked = 0;
  const auto mismatches = dx::test::float_bound_mismatches(glb, checked);
  EXPECT_TRUE(mismatches.empty()) << mismatches.size() << " mismatches, first: "
                                  << (mismatches.empty() ? std::string() : mismatches.front());
  EXPECT_EQ(checked, 6u * 2u * 3u);  // six primitives' POSITION, min and max of x, y, z
}

TEST(TrainerGltfSpec, ZeroWeightSlotsNameJointZero) {
  const auto glb = generated_trainer();
  size_t zero_slots = 0;
  EXPECT_EQ(dx::test::zero_weight_slots_naming_a_joint(glb, zero_slots), 0u);
  EXPECT_GT(zero_slots, 1000u);  // most vertices have fewer than four influences
}

}  // namespace
