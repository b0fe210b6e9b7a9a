#include "mission/local_server.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace ipp::client {
namespace {

std::string log_path(const std::string& name) {
  const auto path = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove(path);
  return path.string();
}

// What starting `binary` logging to `log` fails with.
std::string start_failure(const std::string& binary, const std::string& log) {
  try {
    LocalServer server(binary, log);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "started";
}

// A server that cannot start says why, as far as its exit tells: a log it
// points to may be empty, or not there at all.
TEST(LocalServer, AServerThatCannotStartSaysWhy) {
  EXPECT_EQ(start_failure("/nonexistent/ipp-server", log_path("missing.log"))
                .rfind("/nonexistent/ipp-server could not be run (exit 127", 0),
            0u);
  const std::string log = log_path("false.log");
  EXPECT_EQ(start_failure("/bin/false", log),
            "/bin/false exited at start with status 1; see " + log);
  const std::string unwritable = log_path("no-such-directory") + "/server.log";
  EXPECT_EQ(start_failure("/bin/false", unwritable),
            "/bin/false could not be started: cannot write its log " + unwritable);
}

}  // namespace
}  // namespace ipp::client
