// Locating the real data of ../shared/data in tests.
//
// The default comes from CMake (ATTSLAM_SHARED_DATA, passed to every test as ATTSLAM_SHARED_DATA_DEFAULT);
// ATTSLAM_SHARED_DATA in the environment overrides it. Where the data is absent a test skips with a message
// that says what is missing, except in CI (CI=true), where missing data is a failure.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace attslam::testing {

// The shared data root, or an empty path when it is not configured.
std::filesystem::path SharedDataRoot();
// True when running in CI (CI=true): missing data must fail there.
bool RunningInCi();

}  // namespace attslam::testing

// Binds `var` to SharedDataRoot()/relpath, or skips (fails under CI) the current test when it does not exist.
#define ATTSLAM_REQUIRE_SHARED_DATA(var, relpath)                                                       \
  const std::filesystem::path var = ::attslam::testing::SharedDataRoot() / (relpath);                  \
  if (!std::filesystem::exists(var)) {                                                                  \
    if (::attslam::testing::RunningInCi()) {                                                            \
      FAIL() << "CI=true but the shared test data is missing: " << var.string()                         \
             << " (set ATTSLAM_SHARED_DATA to the folder that holds ../shared/data)";                   \
    }                                                                                                   \
    GTEST_SKIP() << "shared test data not found: " << var.string()                                      \
                 << " (set ATTSLAM_SHARED_DATA to run this test)";                                     \
  }
