// Class mapping: the ASPRS default, the parser, and its errors.
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/class_map.hpp"

#include <gtest/gtest.h>

using namespace gnssray;

TEST(ClassMap, AsprsDefault) {
  const ClassMap m = ClassMap::asprsDefault();
  for (unsigned c = 0; c < 256; ++c) {
    ClassTarget want = ClassTarget::Ignore;
    if (c == 6) {
      want = ClassTarget::Building;
    } else if (c >= 3 && c <= 5) {
      want = ClassTarget::Foliage;
    } else if (c == 2) {
      want = ClassTarget::Ground;
    }
    EXPECT_EQ(m.target(static_cast<std::uint8_t>(c)), want) << c;
  }
  // Noise (7, 18) and water (9) are ignored by name in the spec.
  EXPECT_EQ(m.target(7), ClassTarget::Ignore);
  EXPECT_EQ(m.target(18), ClassTarget::Ignore);
  EXPECT_EQ(m.target(9), ClassTarget::Ignore);
  EXPECT_EQ(m.toString(), "building=6 foliage=3-5 ground=2");
}

TEST(ClassMap, ParsesListsAndRanges) {
  const ClassMap m = ClassMap::parse("  building=6,17\tfoliage=3-5 ground=2  ");
  EXPECT_EQ(m.target(6), ClassTarget::Building);
  EXPECT_EQ(m.target(17), ClassTarget::Building);
  EXPECT_EQ(m.target(3), ClassTarget::Foliage);
  EXPECT_EQ(m.target(4), ClassTarget::Foliage);
  EXPECT_EQ(m.target(5), ClassTarget::Foliage);
  EXPECT_EQ(m.target(2), ClassTarget::Ground);
  EXPECT_EQ(m.target(1), ClassTarget::Ignore);
  EXPECT_EQ(m.target(18), ClassTarget::Ignore);
  EXPECT_EQ(m.toString(), "building=6,17 foliage=3-5 ground=2");
  EXPECT_EQ(ClassMap::parse(m.toString()), m);
  EXPECT_EQ(ClassMap::parse("building=6 foliage=3-5 ground=2"), ClassMap::asprsDefault());
}

TEST(ClassMap, TextReplacesTheWholeTable) {
  const ClassMap m = ClassMap::parse("building=6");
  EXPECT_EQ(m.target(6), ClassTarget::Building);
  EXPECT_EQ(m.target(2), ClassTarget::Ignore);
  EXPECT_EQ(m.target(4), ClassTarget::Ignore);
  const ClassMap e = ClassMap::parse("building=0-255 foliage=");
  EXPECT_EQ(e.target(255), ClassTarget::Building);
  EXPECT_EQ(e.toString(), "building=0-255 foliage= ground=");
  EXPECT_EQ(ClassMap::parse(e.toString()), e);
  // Two adjacent classes print as a list, not a range.
  EXPECT_EQ(ClassMap::parse("foliage=4,5").toString(), "building= foliage=4,5 ground=");
  // "ignore" may restate a class as ignored without conflict.
  EXPECT_EQ(ClassMap::parse("ignore=7,18 building=6").target(7), ClassTarget::Ignore);
}

TEST(ClassMap, RejectsBadText) {
  for (const char* bad :
       {"", "   ", "building", "roof=6", "building=6,", "building=-1", "building=256", "building=5-3",
        "building=6 foliage=6", "building=2 ground=1-3", "building=x", "building=3-", "building=1.5"}) {
    EXPECT_THROW(ClassMap::parse(bad), ConfigurationError) << bad;
  }
  try {
    ClassMap::parse("building=6 foliage=4-7 ground=6");
    FAIL();
  } catch (const ConfigurationError& e) {
    EXPECT_NE(std::string(e.what()).find("class 6"), std::string::npos) << e.what();
  }
}
