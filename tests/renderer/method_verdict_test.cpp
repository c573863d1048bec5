// The verdict's rule at its boundary: a share just above kExactNeededShare asks for exact, one
// just below (or exactly at it) leaves the engine's method.
#include "renderer/method_verdict.h"

#include <vector>

#include <gtest/gtest.h>

namespace skinray {
namespace {

TEST(MethodVerdict, ExactJustAboveOnePercentEngineMethodJustBelow) {
  const double just_above = kExactNeededShare * (1.0 + 1e-9);
  const double just_below = kExactNeededShare * (1.0 - 1e-9);
  const std::vector<ApproximationShare> above = {{NormalMethod::kEq3, 0.002},
                                                 {NormalMethod::kEq2, just_above}};
  const MethodVerdict exact = choose_method(above, SkinningModel::kLinearBlend);
  EXPECT_EQ(exact.method, NormalMethod::kExact);
  EXPECT_EQ(exact.worst, NormalMethod::kEq2);
  EXPECT_EQ(exact.worst_share, just_above);
  const std::vector<ApproximationShare> below = {{NormalMethod::kEq2, just_below},
                                                 {NormalMethod::kBlended, 0.0}};
  const MethodVerdict engine = choose_method(below, SkinningModel::kLinearBlend);
  EXPECT_EQ(engine.method, NormalMethod::kBlended);
  EXPECT_EQ(engine.worst, NormalMethod::kEq2);
  // Exactly 1% is not more than 1%.
  const std::vector<ApproximationShare> at = {{NormalMethod::kRotation, kExactNeededShare}};
  EXPECT_EQ(choose_method(at, SkinningModel::kDualQuaternion).method, NormalMethod::kRotation);
  const std::vector<ApproximationShare> over = {{NormalMethod::kRotation, just_above}};
  EXPECT_EQ(choose_method(over, SkinningModel::kDualQuaternion).method, NormalMethod::kExact);
  EXPECT_EQ(choose_method({}, SkinningModel::kLinearBlend).method, NormalMethod::kBlended);
}

TEST(MethodVerdict, TheRuleNamesItsThresholdsAndTheEngineMethod) {
  const std::string lbs = verdict_rule(SkinningModel::kLinearBlend);
  EXPECT_NE(lbs.find("more than 1.00% of the visible surface"), std::string::npos) << lbs;
  EXPECT_NE(lbs.find("15 degrees"), std::string::npos) << lbs;
  EXPECT_NE(lbs.find("(blended) is adequate"), std::string::npos) << lbs;
  EXPECT_NE(verdict_rule(SkinningModel::kDualQuaternion).find("(rotation)"), std::string::npos);
}

}  // namespace
}  // namespace skinray
