// call_isolated: what the child's work returns, throws or crashes with, as the parent sees it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "error_of.h"
#include "seil/core/isolated_call.h"

namespace seil {
namespace {

using testing::error_of;

TEST(IsolatedCall, WorkThatReturnsIsNoError) {
  EXPECT_EQ(error_of([] { call_isolated("f.h5: reading the file", [] {}); }), "no error");
}

TEST(IsolatedCall, ItsMemoryStaysInTheChildButItsFilesRemain) {
  int counter = 0;
  std::filesystem::create_directories(SEIL_TEST_TMP);
  const std::string path = std::string(SEIL_TEST_TMP) + "/isolated_call_file.txt";
  std::remove(path.c_str());
  call_isolated("counting", [&] {
    counter = 7;
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("written by the child", f);
    std::fclose(f);
  });
  EXPECT_EQ(counter, 0);
  std::FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char text[64] = {};
  std::fgets(text, sizeof text, f);
  std::fclose(f);
  EXPECT_STREQ(text, "written by the child");
}

TEST(IsolatedCall, ASeilErrorKeepsItsMessage) {
  EXPECT_EQ(error_of([] {
              call_isolated("f.h5: reading the file", [] { throw file_error("f.h5", "data", "missing group"); });
            }),
            "f.h5: field 'data': missing group");
}

TEST(IsolatedCall, OtherExceptionsCrashesAndExitsAreNamed) {
  EXPECT_EQ(error_of([] { call_isolated("f.h5: reading the file", [] { throw std::length_error("vector"); }); }),
            "f.h5: reading the file failed: vector");
  // SIGABRT and SIGTERM, which the sanitizers leave as they are (they report a SEGV themselves
  // and exit with a code instead).
  EXPECT_EQ(error_of([] { call_isolated("f.h5: reading the file", [] { std::abort(); }); }),
            "f.h5: reading the file crashed (signal 6, Aborted)");
  EXPECT_EQ(error_of([] { call_isolated("f.h5: reading the file", [] { std::raise(SIGTERM); }); }),
            "f.h5: reading the file crashed (signal 15, Terminated)");
  EXPECT_EQ(error_of([] { call_isolated("f.h5: reading the file", [] { ::_exit(3); }); }),
            "f.h5: reading the file stopped with exit code 3");
}

TEST(IsolatedCall, ALongMessageComesBackWhole) {
  const std::string message(100000, 'x');  // more than a pipe holds before the parent reads
  EXPECT_EQ(error_of([&] { call_isolated("long", [&] { throw Error(message); }); }), message);
}

}  // namespace
}  // namespace seil
