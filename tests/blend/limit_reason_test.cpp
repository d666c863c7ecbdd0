// elbow_limit_text (plugins/inverse_blending): the reason an unreachable limited solve gives,
// naming the elbow bound it met. The plugin fills it from two ik.arm solves (limited and not);
// PointIkLimits.* (tests/arm_limits) check the whole path for elbow_flexion_max_deg.
#include <gtest/gtest.h>

#include <cmath>

#include "deixis/inverse_blending/inverse_blending.hpp"

namespace {

using dx::blend::elbow_limit_text;

TEST(ElbowLimitText, TheGivenMaximumThatStoppedTheBendIsNamedWithWhatTheGoalNeeds) {
  EXPECT_EQ(elbow_limit_text(30.0f, 65.2f, 0.0f, 30.0f),
            "elbow flexion limited to 30 deg (elbow_flexion_max_deg), the goal needs 65 deg");
}

TEST(ElbowLimitText, AMaximumWidenedToTheBlendsOwnBendSaysSo) {
  EXPECT_EQ(elbow_limit_text(41.0f, 65.0f, 0.0f, 30.0f),
            "elbow flexion limited to 41 deg (elbow_flexion_max_deg 30, widened to the blend's own), the goal needs 65 deg");
}

TEST(ElbowLimitText, AGoalNeedingAStraighterElbowBlamesTheMinimum) {
  EXPECT_EQ(elbow_limit_text(60.0f, 12.0f, 60.0f, 150.0f),
            "elbow flexion limited to 60 deg (elbow_flexion_min_deg), the goal needs 12 deg");
  EXPECT_EQ(elbow_limit_text(48.0f, 12.0f, 60.0f, 150.0f),
            "elbow flexion limited to 48 deg (elbow_flexion_min_deg 60, widened to the blend's own), the goal needs 12 deg");
}

TEST(ElbowLimitText, WithoutTheCharactersLimitsTheHumanoidTableIsNamed) {
  EXPECT_EQ(elbow_limit_text(150.0f, 170.0f, NAN, NAN),
            "elbow flexion limited to 150 deg (elbow_flexion_max_deg of the humanoid table), the goal needs 170 deg");
  EXPECT_EQ(elbow_limit_text(0.0f, -5.0f, NAN, NAN),
            "elbow flexion limited to 0 deg (elbow_flexion_min_deg of the humanoid table), the goal needs -5 deg");
}

TEST(ElbowLimitText, BendsWithinHalfADegreeBlameNoLimit) {
  EXPECT_EQ(elbow_limit_text(30.0f, 30.4f, 0.0f, 30.0f), "");
  EXPECT_EQ(elbow_limit_text(30.0f, 29.6f, 30.0f, 150.0f), "");
}

}  // namespace
