#include <gtest/gtest.h>
#include "core/material_io.hpp"
TEST(Smoke, DefaultLoads) {
  auto r = relief::load_default_material();
  ASSERT_TRUE(r.graph);
}
