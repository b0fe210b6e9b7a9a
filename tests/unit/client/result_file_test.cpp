#include "result_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "connection.h"

namespace ipp::client {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path path = fs::path(::testing::TempDir()) / name;
  fs::remove(path);
  fs::remove(path.string() + ".part");
  return path;
}

std::string contents(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ResultFile, ACommittedFileReplacesTheOldOneWhole) {
  const fs::path path = fresh("result.csv");
  std::ofstream(path) << "old\n";
  {
    ResultFile file(path);
    file << "new" << '\n';
    EXPECT_EQ(contents(path), "old\n") << "the old file stays until the new one is complete";
    file.commit();
  }
  EXPECT_EQ(contents(path), "new\n");
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST(ResultFile, AFileNeverCommittedLeavesNothingAndTheOldFileAsItWas) {
  const fs::path path = fresh("abandoned.csv");
  std::ofstream(path) << "old\n";
  {
    ResultFile file(path);
    file << "half";
  }
  EXPECT_EQ(contents(path), "old\n");
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST(ResultFile, AWriteTheDiskRefusesIsAnErrorNotAFileCutShort) {
  // A full disk: /dev/full refuses every write with ENOSPC.
  const fs::path path = fresh("full.csv");
  fs::create_symlink("/dev/full", path.string() + ".part");
  try {
    ResultFile file(path);
    file << std::string(1 << 16, 'x');
    file.commit();
    FAIL() << "the refused write went unnoticed";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("full.csv.part failed: No space left on device"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::is_symlink(path.string() + ".part"));
}

TEST(ResultFile, MissingFoldersAreMade) {
  const fs::path folder = fs::path(::testing::TempDir()) / "result-file-folders";
  fs::remove_all(folder);
  const fs::path path = folder / "results" / "mesh.ply";
  {
    ResultFile file(path);
    file << "ply";
    file.commit();
  }
  EXPECT_EQ(contents(path), "ply");
}

TEST(ResultFile, AFileThatCannotBeCreatedNamesItsPath) {
  // A folder of that name can be neither opened nor made: a file holds it.
  const fs::path blocker = fresh("result-file-blocker");
  std::ofstream(blocker) << "a file, not a folder";
  try {
    ResultFile file(blocker / "summary.json");
    FAIL() << "a file under a regular file was opened";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("result-file-blocker/summary.json.part"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ipp::client
