// Files that appear whole or not at all, and records appended whole or not at all, checked
// against a failing disk: a file size limit (RLIMIT_FSIZE) makes every write past it fail
// with EFBIG, as a full disk makes it fail with ENOSPC.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "seil/core/atomic_file.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/core_atomic_file/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// While alive, no file of this process may grow past `bytes`; writes past it fail with EFBIG
// instead of killing the process with SIGXFSZ.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    previous_ = signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    signal(SIGXFSZ, previous_);
  }

 private:
  rlimit saved_{};
  sighandler_t previous_ = SIG_DFL;
};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoPartialFile) {
  const std::string path = tmp_dir("replace") + "/a.txt";
  write_file_atomically(path, "first");
  write_file_atomically(path, "second");
  EXPECT_EQ(read_text(path), "second");
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(AtomicFile, AFailedWriteNamesTheFileAndTheReasonAndKeepsTheEarlierFile) {
  const std::string path = tmp_dir("fail") + "/a.txt";
  write_file_atomically(path, "earlier");
  std::string message;
  {
    FileSizeLimit limit(1000);
    message = message_of([&] { write_file_atomically(path, std::string(5000, 'x')); });
  }
  EXPECT_EQ(message, path + ".partial: cannot write: File too large");
  EXPECT_EQ(read_text(path), "earlier");
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(AtomicFile, AFileNeverCommittedIsRemoved) {
  const std::string path = tmp_dir("abandon") + "/a.txt";
  {
    AtomicFile file(path);
    file.write("half");
    EXPECT_TRUE(fs::exists(path + ".partial"));
  }
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_FALSE(fs::exists(path));
}

TEST(AtomicFile, ACallbackWriteReportsFailureWithoutThrowingAndCommitThenRefuses) {
  const std::string path = tmp_dir("callback") + "/a.bin";
  AtomicFile file(path);
  {
    FileSizeLimit limit(100);
    const std::string big(500, 'x');
    EXPECT_FALSE(file.try_write(big.data(), big.size()));
  }
  EXPECT_EQ(file.failure_message(), path + ".partial: cannot write: File too large");
  EXPECT_EQ(message_of([&] { file.commit(); }), file.failure_message());
  EXPECT_FALSE(fs::exists(path));
}

TEST(AtomicFile, AnUncreatableFileNamesItsFolder) {
  const std::string path = tmp_dir("missing") + "/no/such/folder/a.txt";
  EXPECT_EQ(message_of([&] { write_file_atomically(path, "x"); }),
            path + ".partial: cannot create: No such file or directory");
}

TEST(AppendRecord, AppendsLinesAndCutsAFailedOneBack) {
  const std::string path = tmp_dir("append") + "/m.jsonl";
  append_record(path, "{\"step\": 1}");
  append_record(path, "{\"step\": 2}");
  const std::string before = read_text(path);
  EXPECT_EQ(before, "{\"step\": 1}\n{\"step\": 2}\n");
  std::string message;
  {
    FileSizeLimit limit(before.size() + 10);
    message = message_of([&] { append_record(path, std::string(100, 'x')); });
  }
  EXPECT_EQ(message, path + ": cannot append to: File too large");
  EXPECT_EQ(read_text(path), before);
}

TEST(AppendRecord, ATornLastLineFromAKilledProcessIsCutOff) {
  const std::string path = tmp_dir("torn") + "/m.jsonl";
  std::ofstream(path) << "{\"step\": 1}\n{\"ste";
  append_record(path, "{\"step\": 2}");
  EXPECT_EQ(read_text(path), "{\"step\": 1}\n{\"step\": 2}\n");
  // A file that is all torn line, longer than one read of the tail.
  std::ofstream(path) << std::string(10000, 'y');
  append_record(path, "z");
  EXPECT_EQ(read_text(path), "z\n");
}

}  // namespace
}  // namespace seil
