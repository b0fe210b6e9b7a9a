#include "protobuf_log.h"

#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>

#include <mutex>
#include <string>

namespace ipp::service {
namespace {

void log_to_spdlog(google::protobuf::LogLevel level, const char* file, int line,
                   const std::string& message) {
  using google::protobuf::LogLevel;
  spdlog::level::level_enum spdlog_level = spdlog::level::err;
  if (level == LogLevel::LOGLEVEL_INFO) spdlog_level = spdlog::level::info;
  if (level == LogLevel::LOGLEVEL_WARNING) spdlog_level = spdlog::level::warn;
  if (level == LogLevel::LOGLEVEL_FATAL) spdlog_level = spdlog::level::critical;
  if (level != LogLevel::LOGLEVEL_FATAL && message.find("when parsing") != std::string::npos) {
    spdlog_level = spdlog::level::debug;
  }
  spdlog::log(spdlog_level, "protobuf ({}:{}): {}", file, line, message);
}

}  // namespace

void send_protobuf_log_to_spdlog() {
  static std::once_flag once;
  // SetLogHandler is not thread-safe: once, before the server's threads.
  std::call_once(once, [] { google::protobuf::SetLogHandler(&log_to_spdlog); });
}

}  // namespace ipp::service
