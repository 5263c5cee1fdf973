// GoogleTest entry point shared by every test file.
#include <gtest/gtest.h>

#include "host/base/huge_pages.h"

int main(int argc, char** argv) {
  rg::use_huge_pages(argv);  // the same heap as the rastergi binary's
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
