#include "hairsim/sim/region.h"

#include <gtest/gtest.h>

namespace hairsim {
namespace {

const ScalpSection kAny = ScalpSection::kBack;

TEST(Region, SphereIsHardOrSoft) {
  const Region hard = Region::Sphere(Vec3(0, 0, 0), 0.1);
  EXPECT_EQ(RegionWeight(hard, Vec3(0.05, 0, 0), kAny), 1.0);
  EXPECT_EQ(RegionWeight(hard, Vec3(0.11, 0, 0), kAny), 0.0);
  const Region soft = Region::Sphere(Vec3(0, 0, 0), 0.1, 0.1);
  EXPECT_NEAR(RegionWeight(soft, Vec3(0.15, 0, 0), kAny), 0.5, 1e-12);
  EXPECT_EQ(RegionWeight(soft, Vec3(0.21, 0, 0), kAny), 0.0);
}

TEST(Region, BoxHalfSpaceAndCone) {
  const Region box = Region::Box(Vec3(-1, -1, -1), Vec3(1, 0, 1));
  EXPECT_EQ(RegionWeight(box, Vec3(0, -0.5, 0), kAny), 1.0);
  EXPECT_EQ(RegionWeight(box, Vec3(0, 0.5, 0), kAny), 0.0);
  const Region half = Region::HalfSpace(Vec3(0, 0, 0.05), Vec3(0, 0, 2), 0.02);
  EXPECT_EQ(RegionWeight(half, Vec3(0, 0, 0.1), kAny), 1.0);
  EXPECT_NEAR(RegionWeight(half, Vec3(0, 0, 0.04), kAny), 0.5, 1e-12);
  const Region cone = Region::Cone(Vec3(0, 0, 1), Vec3(0, 0, -1), 0.2, 2.0);
  EXPECT_EQ(RegionWeight(cone, Vec3(0, 0, 0), kAny), 1.0);
  EXPECT_EQ(RegionWeight(cone, Vec3(0.5, 0, 0), kAny), 0.0);   // outside the angle
  EXPECT_EQ(RegionWeight(cone, Vec3(0, 0, 1.5), kAny), 0.0);   // behind the nozzle
  EXPECT_EQ(RegionWeight(cone, Vec3(0, 0, -1.5), kAny), 0.0);  // past its range
}

TEST(Region, SectionsAndParsing) {
  ScalpSection s;
  ASSERT_TRUE(ParseScalpSection("front", &s));
  EXPECT_EQ(s, ScalpSection::kFringe);
  ASSERT_TRUE(ParseScalpSection("nape", &s));
  EXPECT_FALSE(ParseScalpSection("chin", &s));
  const Region r = Region::Section(ScalpSection::kCrown);
  EXPECT_EQ(RegionWeight(r, Vec3::Zero(), ScalpSection::kCrown), 1.0);
  EXPECT_EQ(RegionWeight(r, Vec3::Zero(), ScalpSection::kNape), 0.0);
}

TEST(Region, ValidationRejectsEmptyAndNonFiniteRegions) {
  EXPECT_NE(
      ValidateRegion(Region::Box(Vec3(0, 0, 0), Vec3(1, 0, 1)), 10).message().find("region.box"),
      std::string::npos);
  EXPECT_NE(ValidateRegion(Region::Sphere(Vec3(NAN, 0, 0), 1), 10).message().find("center"),
            std::string::npos);
  EXPECT_NE(ValidateRegion(Region::Sphere(Vec3::Zero(), -1), 10).message().find("radius"),
            std::string::npos);
  EXPECT_NE(ValidateRegion(Region::Wisps({}), 10).message().find("region.wisps"),
            std::string::npos);
  EXPECT_NE(ValidateRegion(Region::Wisps({3, 12}), 10).message().find("12"), std::string::npos);
  EXPECT_TRUE(ValidateRegion(Region::Wisps({3, 9}), 10).ok());
  EXPECT_FALSE(ValidateRegion(Region::HalfSpace(Vec3::Zero(), Vec3::Zero()), 10).ok());
}

}  // namespace
}  // namespace hairsim
