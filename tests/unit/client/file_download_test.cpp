#include "file_download.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <thread>
#include <tuple>
#include <vector>

#include "interruption.h"

namespace ipp::client {
namespace {

namespace fs = std::filesystem;

// Chunks, then the stream's status; each chunk with its offset and the
// chunks' total size, as the server sends them.
struct ScriptedReader {
  std::vector<std::string> chunks;
  grpc::Status status;
  // Called before the read that finds the chunks used up.
  std::function<void()> at_end = [] {};
  std::size_t next = 0;
  std::size_t offset = 0;

  bool Read(ipp::v1::FileChunk* chunk) {
    if (next == chunks.size()) {
      at_end();
      return false;
    }
    std::size_t total = 0;
    for (const auto& c : chunks) total += c.size();
    chunk->set_total_bytes(total);
    chunk->set_offset(offset);
    chunk->set_data(chunks[next++]);
    offset += chunk->data().size();
    return true;
  }
  grpc::Status Finish() { return status; }
};

// A watchdog no test's stream outlasts.
struct Patient {
  proto::StallWatchdog stall{[] {}, std::chrono::hours(1)};
};

// A call no signal comes to.
struct UninterruptedCall : Patient {
  grpc::ClientContext context;
  CallInterruption interruption{context, OnSignal::kCancel};
};

// Until `interruption` has cancelled its call, within a bound.
void wait_until_cancelled(const CallInterruption& interruption) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (interruption.cancelled_by() == nullptr && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

fs::path fresh(const std::string& name) {
  const fs::path path = fs::path(::testing::TempDir()) / name;
  fs::remove(path);
  return path;
}

TEST(FileDownload, AWholeStreamBecomesTheFile) {
  const fs::path path = fresh("whole.ply");
  ScriptedReader reader{{"ab", "cde"}, grpc::Status::OK};
  UninterruptedCall call;
  EXPECT_EQ(save_stream(reader, path.string(), "GetMesh", call.interruption, call.stall), 5u);
  EXPECT_EQ(fs::file_size(path), 5u);
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST(FileDownload, AStreamCutShortLeavesNoFileBehind) {
  const fs::path path = fresh("cut.ply");
  ScriptedReader reader{{"ab", "cde"}, grpc::Status(grpc::StatusCode::UNAVAILABLE, "gone")};
  UninterruptedCall call;
  EXPECT_THROW(save_stream(reader, path.string(), "GetMesh", call.interruption, call.stall),
               CommandError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

// Ended well, but short of the file its chunks promise, or with a chunk out
// of place: as a stream some proxy closed early would look.
TEST(FileDownload, AStreamEndedShortOfItsSizeLeavesNoFileBehind) {
  struct ShortReader : ScriptedReader {
    uint64_t claimed;
    std::size_t skip;
    bool Read(ipp::v1::FileChunk* chunk) {
      if (!ScriptedReader::Read(chunk)) return false;
      chunk->set_total_bytes(claimed);
      if (next == 2) chunk->set_offset(chunk->offset() + skip);
      return true;
    }
  };
  const fs::path path = fresh("short.ply");
  for (const auto& [claimed, skip, message] :
       {std::tuple<uint64_t, std::size_t, std::string>{9, 0, "ended at 5 bytes of 9"},
        {5, 1, "with a piece out of place"}}) {
    ShortReader reader;
    reader.chunks = {"ab", "cde"};
    reader.status = grpc::Status::OK;
    reader.claimed = claimed;
    reader.skip = skip;
    UninterruptedCall call;
    try {
      save_stream(reader, path.string(), "GetMesh", call.interruption, call.stall);
      ADD_FAILURE() << "saved " << message;
    } catch (const CommandError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_FALSE(fs::exists(path.string() + ".part"));
  }
  ScriptedReader nothing{{}, grpc::Status::OK};
  UninterruptedCall call;
  EXPECT_THROW(save_stream(nothing, path.string(), "GetMesh", call.interruption, call.stall),
               CommandError)
      << "not even the chunk an empty file comes in";
  EXPECT_FALSE(fs::exists(path));
}

// As gRPC's reader does once its call is cancelled: the stream ends, and
// its status is CANCELLED.
ScriptedReader cancelled_after(std::vector<std::string> chunks) {
  return {std::move(chunks), grpc::Status(grpc::StatusCode::CANCELLED, "Cancelled")};
}

// Chunks that keep coming take as long as they take; one that does not
// come within the limit ends the download, said to be a stall.
TEST(FileDownload, ADownloadEndsWhenNoChunkComesForItsLimitNotWhenItIsSlow) {
  const fs::path path = fresh("slow.ply");
  ScriptedReader reader = cancelled_after(std::vector<std::string>(20, "ab"));
  std::atomic<bool> cancelled = false;
  proto::StallWatchdog stall([&] { cancelled = true; }, std::chrono::milliseconds(500));
  // As gRPC's reader: no chunk once the call is cancelled.
  struct SlowReader {
    ScriptedReader& chunks;
    const std::atomic<bool>& cancelled;
    bool Read(ipp::v1::FileChunk* chunk) {
      // Well within the limit each, twice as long together.
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (!cancelled && chunks.Read(chunk)) return true;
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!cancelled && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      return false;
    }
    grpc::Status Finish() { return chunks.Finish(); }
  } slow{reader, cancelled};
  UninterruptedCall call;
  try {
    save_stream(slow, path.string(), "GetMesh", call.interruption, stall);
    FAIL() << "a stalled download went through";
  } catch (const RpcError& error) {
    EXPECT_NE(
        std::string(error.what()).find("nothing of it came for 0.5 s, --timeout-s, after 40 bytes"),
        std::string::npos)
        << error.what();
  }
  EXPECT_TRUE(cancelled);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

void expect_interrupted_without_file(ScriptedReader& reader, const fs::path& path,
                                     const CallInterruption& interruption, const char* signal) {
  Patient patient;
  try {
    save_stream(reader, path.string(), "GetMesh", interruption, patient.stall);
    FAIL() << "an interrupted download went through";
  } catch (const CommandError& error) {
    EXPECT_NE(std::string(error.what())
                  .find(std::string("interrupted by ") + signal + "; " + path.string() +
                        " was not written"),
              std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST(FileDownload, ASignalDuringTheDownloadCancelsItAndLeavesNoFileBehind) {
  const fs::path path = fresh("interrupted.ply");
  const InterruptionGuard guard;
  grpc::ClientContext context;
  const CallInterruption interruption(context, OnSignal::kCancel);
  ScriptedReader reader = cancelled_after({"ab"});
  reader.at_end = [&] {
    ASSERT_EQ(raise(SIGINT), 0);
    wait_until_cancelled(interruption);
  };
  expect_interrupted_without_file(reader, path, interruption, "SIGINT");
}

// A signal while a retry waited for the link, say.
TEST(FileDownload, ASignalBeforeTheDownloadBeganCancelsIt) {
  const fs::path path = fresh("interrupted-early.ply");
  const InterruptionGuard guard;
  ASSERT_EQ(raise(SIGTERM), 0);
  grpc::ClientContext context;
  const CallInterruption interruption(context, OnSignal::kCancel);
  ScriptedReader reader = cancelled_after({"ab"});
  reader.at_end = [&] { wait_until_cancelled(interruption); };
  expect_interrupted_without_file(reader, path, interruption, "SIGTERM");
}

// A mission interrupted saves what the server still has.
TEST(FileDownload, ADownloadThatIsToFinishFinishesWhateverSignalComes) {
  const fs::path path = fresh("salvaged.ply");
  const InterruptionGuard guard;
  grpc::ClientContext context;
  const CallInterruption interruption(context, OnSignal::kFinish);
  ScriptedReader reader{{"abc"}, grpc::Status::OK};
  reader.at_end = [&] {
    ASSERT_EQ(raise(SIGTERM), 0);
    // Longer than a cancelling watcher would take.
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  };
  Patient patient;
  EXPECT_EQ(save_stream(reader, path.string(), "GetMesh", interruption, patient.stall), 3u);
  EXPECT_EQ(interruption.cancelled_by(), nullptr);
  EXPECT_EQ(fs::file_size(path), 3u);
}

}  // namespace
}  // namespace ipp::client
