// Outputs as one all-or-nothing set, bounded reads and short temporary names (files.h,
// output_files.h).
#include "vmocap/core/output_files.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

class OutputFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vmocap_output_files_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  // Returns the InputError message of adding `path` to `outputs` ("" when accepted).
  static std::string AddError(OutputFiles& outputs, const fs::path& path) {
    try {
      outputs.Add(path, "--out");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  int Entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(OutputFilesTest, RefusesDevicesFoldersInputsAndTwoOutputsInOneFile) {
  const fs::path input = Write("keys.json", "{}");
  fs::create_symlink("/dev/null", dir_ / "null_link.json");
  fs::create_symlink("out.json", dir_ / "out_link.json");
  ::mkfifo((dir_ / "fifo.json").c_str(), 0600);
  OutputFiles outputs({input});
  // (The real /dev/null only behind a link: a rename replaces the link, never the device.)
  EXPECT_NE(AddError(outputs, dir_ / "null_link.json")
                .find("null_link.json: --out: is a device, FIFO or socket"),
            std::string::npos);
  EXPECT_NE(AddError(outputs, dir_ / "fifo.json").find("is a device, FIFO"), std::string::npos);
  EXPECT_NE(AddError(outputs, dir_).find("is a folder"), std::string::npos);
  EXPECT_NE(AddError(outputs, input).find("is an input of this command"), std::string::npos);
  EXPECT_NE(AddError(outputs, dir_ / "." / "keys.json").find("is an input"), std::string::npos);
  EXPECT_NE(AddError(outputs, dir_ / "missing" / "x.json").find("does not exist"),
            std::string::npos);
  EXPECT_NE(AddError(outputs, dir_ / (std::string(251, 'a') + ".json")).find("256 bytes, longer"),
            std::string::npos);
  EXPECT_EQ(AddError(outputs, dir_ / "out.json"), "");
  EXPECT_NE(AddError(outputs, dir_ / "out_link.json").find("same file as another output"),
            std::string::npos);
  EXPECT_NE(AddError(outputs, dir_ / "sub" / ".." / "out.json").find("same file"),
            std::string::npos);
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "null_link.json"));
}

TEST_F(OutputFilesTest, AllOrNothingWithShortTemporaryNames) {
  const fs::path previous = Write("result.json", "previous");
  const std::string long_name = std::string(245, 'b') + ".json";  // 250 bytes: fits the folder
  {
    OutputFiles outputs({});
    const fs::path a = outputs.Add(previous, "--out");
    const fs::path b = outputs.Add(dir_ / long_name, "--bvh");
    EXPECT_LT(a.filename().string().size(), 40u) << a;
    EXPECT_EQ(a.extension(), ".json");
    EXPECT_EQ(a.parent_path(), fs::weakly_canonical(dir_));
    WriteFileAtomically(a, "new");
    WriteFileAtomically(b, "bvh");
    // No Commit: the run failed after writing.
  }
  EXPECT_EQ(ReadTextFile(previous), "previous");
  EXPECT_EQ(Entries(), 1);
  {
    OutputFiles outputs({});
    WriteFileAtomically(outputs.Add(previous, "--out"), "new");
    WriteFileAtomically(outputs.Add(dir_ / long_name, "--bvh"), "bvh");
    outputs.Commit();
  }
  EXPECT_EQ(ReadTextFile(previous), "new");
  EXPECT_EQ(ReadTextFile(dir_ / long_name), "bvh");
  EXPECT_EQ(Entries(), 2);
}

TEST_F(OutputFilesTest, ALinkedOutputReplacesItsTargetNotTheLink) {
  Write("target.json", "old");
  fs::create_symlink("target.json", dir_ / "link.json");
  WriteFileAtomically(dir_ / "link.json", "new");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_EQ(ReadTextFile(dir_ / "target.json"), "new");
  ::mkfifo((dir_ / "fifo.json").c_str(), 0600);
  EXPECT_THROW(WriteFileAtomically(dir_ / "fifo.json", "x"), InputError);
  EXPECT_TRUE(fs::is_fifo(dir_ / "fifo.json"));
}

TEST_F(OutputFilesTest, ReadsStopAtTheLimitOnDevicesAndFiles) {
  try {
    ReadTextFile("/dev/zero", 1 << 20);
    ADD_FAILURE() << "read /dev/zero whole";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: is larger than 1 MB"), std::string::npos)
        << e.what();
  }
  const fs::path big = Write("big.json", std::string((1 << 20) + 1, ' '));
  EXPECT_THROW(ReadTextFile(big, 1 << 20), InputError);
  EXPECT_EQ(ReadTextFile(big, 2 << 20).size(), (1u << 20) + 1);
}

// SIGTERM during a write removes the temporaries (the process then dies of the signal).
TEST_F(OutputFilesTest, SigtermRemovesTheTemporaries) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputFiles outputs({});
    const fs::path staged = outputs.Add(dir_ / "video.mp4", "--out");
    std::ofstream(staged) << "partial";
    TemporaryFile inner(dir_ / "truth.json");
    std::ofstream(inner.path()) << "partial";
    ::raise(SIGTERM);
    ::_exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_EQ(Entries(), 0);
}

}  // namespace
}  // namespace vmocap
