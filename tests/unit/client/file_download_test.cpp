#include "file_download.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

namespace ipp::client {
namespace {

namespace fs = std::filesystem;

// Chunks, then the stream's status.
struct ScriptedReader {
  std::vector<std::string> chunks;
  grpc::Status status;
  std::size_t next = 0;

  bool Read(ipp::v1::FileChunk* chunk) {
    if (next == chunks.size()) return false;
    chunk->set_data(chunks[next++]);
    return true;
  }
  grpc::Status Finish() { return status; }
};

fs::path fresh(const std::string& name) {
  const fs::path path = fs::path(::testing::TempDir()) / name;
  fs::remove(path);
  return path;
}

TEST(FileDownload, AWholeStreamBecomesTheFile) {
  const fs::path path = fresh("whole.ply");
  ScriptedReader reader{{"ab", "cde"}, grpc::Status::OK};
  EXPECT_EQ(save_stream(reader, path.string(), "GetMesh"), 5u);
  EXPECT_EQ(fs::file_size(path), 5u);
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST(FileDownload, AStreamCutShortLeavesNoFileBehind) {
  const fs::path path = fresh("cut.ply");
  ScriptedReader reader{{"ab", "cde"}, grpc::Status(grpc::StatusCode::UNAVAILABLE, "gone")};
  EXPECT_THROW(save_stream(reader, path.string(), "GetMesh"), CommandError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

}  // namespace
}  // namespace ipp::client
