// A real headless GL context for a test suite (Mesa's llvmpipe in CI): created once per suite.
#pragma once
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "gl/context.hpp"

namespace relief::test {

class GLTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Bakes go to a private cache, so tests neither read nor fill the user's.
    static const std::string cache = (std::filesystem::temp_directory_path() / ("relief-test-cache-" + std::to_string(::getpid()))).string();
    ::setenv("RELIEF_CACHE_DIR", cache.c_str(), 1);
    std::string err;
    ctx_ = gl::HeadlessContext::create(&err).release();
    ASSERT_NE(ctx_, nullptr) << err;
  }
  static void TearDownTestSuite() {
    delete ctx_;
    ctx_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(ctx_, nullptr); }
  static inline gl::HeadlessContext* ctx_ = nullptr;
};

}  // namespace relief::test
