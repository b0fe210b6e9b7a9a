#include "server_config.h"

#include <spdlog/common.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "text_file.h"

namespace ipp::service {
namespace {

using Reader = std::function<void(const YAML::Node&, const std::string&)>;

template <typename T>
T read_scalar(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail_setting(key, "expected a scalar");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail_setting(key, "cannot read '" + node.Scalar() + "'");
  }
}

// Below 2^31: gRPC takes some of the counts as int.
Reader count_from(int64_t least, uint32_t& target) {
  return [least, &target](const YAML::Node& node, const std::string& key) {
    const auto value = read_scalar<int64_t>(node, key);
    if (value < least || value > INT32_MAX) {
      fail_setting(key, "must be a whole number in [" + std::to_string(least) + ", 2^31)");
    }
    target = static_cast<uint32_t>(value);
  };
}
Reader positive_count(uint32_t& target) {
  return count_from(1, target);
}

// Lengths at most kMaxLength metres keep voxel indices far from overflowing;
// the same bound keeps a time in milliseconds countable in microseconds.
constexpr double kMaxLength = 1e6;

// A trajectory point on the wire: a time, two vectors, a yaw and a yaw rate,
// with their tags.
constexpr uint64_t kTrajectoryPointBytes = 100;

// At most kMaxLength seconds too: a deadline of system_clock nanoseconds
// overflows from about 9e9 s on, into the past.
Reader positive_seconds(double& target) {
  return [&target](const YAML::Node& node, const std::string& key) {
    const auto value = read_scalar<double>(node, key);
    if (!std::isfinite(value) || value < 0.0 || value > kMaxLength) {
      fail_setting(key, "must be a number in [0, 1e6]");
    }
    target = value;
  };
}

Reader positive_length(double& target) {
  return [&target](const YAML::Node& node, const std::string& key) {
    const auto value = read_scalar<double>(node, key);
    if (!std::isfinite(value) || value <= 0.0 || value > kMaxLength) {
      fail_setting(key, "must be a number in (0, 1e6]");
    }
    target = value;
  };
}

Reader file_path(std::string& target) {
  return [&target](const YAML::Node& node, const std::string& key) {
    target = read_scalar<std::string>(node, key);
    if (target.empty()) fail_setting(key, "must name a file");
  };
}

void read_mapping(const YAML::Node& node, const std::string& prefix,
                  const std::map<std::string, Reader>& readers) {
  if (node.IsNull()) return;
  if (!node.IsMap()) fail_setting(prefix.empty() ? "<root>" : prefix, "expected a mapping");
  // yaml-cpp keeps both of a key given twice; the later would win unseen.
  std::set<std::string> given;
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) {
      fail_setting(prefix.empty() ? "<root>" : prefix, "keys must be names");
    }
    const auto key = entry.first.as<std::string>();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (!given.insert(key).second) fail_setting(path, "given twice");
    const auto reader = readers.find(key);
    if (reader == readers.end()) fail_setting(path, "unknown key");
    reader->second(entry.second, path);
  }
}

}  // namespace

void fail_setting(const std::string& key, const std::string& problem) {
  throw std::runtime_error("server config: " + key + ": " + problem);
}

bool is_log_level(const std::string& name) {
  // from_str maps every unknown name to off.
  return name == "off" || spdlog::level::from_str(name) != spdlog::level::off;
}

ServerConfig parse_server_config(const std::string& yaml_text, ServerConfig config) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("server config: malformed YAML: " + std::string(e.what()));
  }
  auto& limits = config.limits;
  const std::map<std::string, Reader> limit_readers = {
      {"max_sessions", positive_count(limits.max_sessions)},
      {"max_sessions_per_client", count_from(0, limits.max_sessions_per_client)},
      {"session_idle_expiry_s", positive_seconds(limits.session_idle_expiry_s)},
      {"max_server_threads", positive_count(limits.max_server_threads)},
      {"max_message_bytes", positive_count(limits.max_message_bytes)},
      {"max_image_pixels", positive_count(limits.max_image_pixels)},
      {"max_query_points", positive_count(limits.max_query_points)},
      {"max_map_extent_m", positive_length(limits.max_map_extent_m)},
      {"max_camera_range_m", positive_length(limits.max_camera_range_m)},
      {"max_range_voxels", positive_count(limits.max_range_voxels)},
      {"max_frame_blocks", positive_count(limits.max_frame_blocks)},
      {"max_map_blocks", positive_count(limits.max_map_blocks)},
      {"max_trajectory_points", positive_count(limits.max_trajectory_points)},
      {"max_pending_frames", positive_count(limits.max_pending_frames)},
      {"max_waiting_calls", positive_count(limits.max_waiting_calls)},
      {"max_sequence_intervals", positive_count(limits.max_sequence_intervals)},
      {"file_chunk_bytes", positive_count(limits.file_chunk_bytes)},
      {"max_concurrent_exports", positive_count(limits.max_concurrent_exports)},
      // Not 0, which would cancel every export at once.
      {"export_stall_s", positive_length(limits.export_stall_s)},
      {"frame_stream_idle_s", positive_length(limits.frame_stream_idle_s)},
      {"max_frame_streams_per_client", count_from(0, limits.max_frame_streams_per_client)},
      {"max_config_yaml_bytes", positive_count(limits.max_config_yaml_bytes)},
      {"max_budget_expansions", positive_count(limits.max_budget_expansions)},
      {"max_budget_cpu_ms", positive_length(limits.max_budget_cpu_ms)},
      {"max_tree_nodes", positive_count(limits.max_tree_nodes)},
      {"max_best_path_rechecks", count_from(0, limits.max_best_path_rechecks)},
  };
  const std::map<std::string, Reader> readers = {
      {"listen",
       [&](const YAML::Node& node, const std::string& key) {
         config.listen = read_scalar<std::string>(node, key);
       }},
      {"log_level",
       [&](const YAML::Node& node, const std::string& key) {
         config.log_level = read_scalar<std::string>(node, key);
         if (!is_log_level(config.log_level)) {
           fail_setting(key, "unknown level '" + config.log_level + "'");
         }
       }},
      {"drain_period_s", positive_seconds(config.drain_period_s)},
      {"shutdown_deadline_s", positive_seconds(config.shutdown_deadline_s)},
      {"keepalive_time_s", positive_length(config.keepalive_time_s)},
      {"keepalive_timeout_s", positive_length(config.keepalive_timeout_s)},
      {"limits", [&](const YAML::Node& node,
                     const std::string& key) { read_mapping(node, key, limit_readers); }},
      // A section without its files is an error, not security turned off.
      {"auth",
       [&](const YAML::Node& node, const std::string& key) {
         read_mapping(node, key, {{"tokens_file", file_path(config.tokens_file)}});
         if (config.tokens_file.empty()) fail_setting(key + ".tokens_file", "missing");
       }},
      {"tls",
       [&](const YAML::Node& node, const std::string& key) {
         read_mapping(node, key,
                      {{"cert_file", file_path(config.tls_cert_file)},
                       {"key_file", file_path(config.tls_key_file)},
                       {"client_ca_file", file_path(config.tls_client_ca_file)},
                       {"reload_interval_s", positive_count(config.tls_reload_interval_s)}});
         for (const auto& [file, name] : {std::pair(&config.tls_cert_file, "cert_file"),
                                          std::pair(&config.tls_key_file, "key_file")}) {
           if (file->empty()) {
             fail_setting(key + "." + name, "missing: TLS needs the certificate and its key");
           }
         }
       }},
  };
  read_mapping(root, "", readers);
  return config;
}

void check_limits_agree(const ServerLimits& limits) {
  // A segment the planner hands out must fit one response: it is too late
  // to refuse it once the tree's root has moved.
  if (uint64_t{limits.max_trajectory_points} * kTrajectoryPointBytes > limits.max_message_bytes) {
    fail_setting("limits.max_trajectory_points",
                 "at up to " + std::to_string(kTrajectoryPointBytes) +
                     " bytes a point, segments must fit in max_message_bytes");
  }
  // gRPC would refuse a frame or chunk over it before the service saw it,
  // naming no limit.
  const uint64_t largest_frame =
      uint64_t{limits.max_image_pixels} * kMaxDepthPixelBytes + kFrameEnvelopeBytes;
  if (largest_frame > limits.max_message_bytes) {
    fail_setting("limits.max_image_pixels",
                 "frames of as many pixels take up to " + std::to_string(largest_frame) +
                     " bytes (4 a pixel as FLOAT32_M), over max_message_bytes");
  }
  if (limits.file_chunk_bytes + kFileChunkEnvelopeBytes > limits.max_message_bytes) {
    fail_setting("limits.file_chunk_bytes", "chunks must fit in max_message_bytes");
  }
  // Otherwise gRPC refuses the answer after the work is done, or a request
  // of as many points, naming no limit.
  if (uint64_t{limits.max_query_points} * kVoxelSampleBytes > limits.max_message_bytes) {
    fail_setting("limits.max_query_points",
                 "at up to " + std::to_string(kVoxelSampleBytes) +
                     " bytes a sample, answers must fit in max_message_bytes");
  }
  if (uint64_t{limits.max_query_points} * kQueryPointBytes + kQueryEnvelopeBytes >
      limits.max_message_bytes) {
    fail_setting("limits.max_query_points",
                 "at up to " + std::to_string(kQueryPointBytes) +
                     " bytes a point, requests must fit in max_message_bytes");
  }
  if (uint64_t{limits.max_tree_nodes} * kMaxTreeNodeBytes > limits.max_message_bytes) {
    fail_setting("limits.max_tree_nodes",
                 "at up to " + std::to_string(kMaxTreeNodeBytes) +
                     " bytes a node, GetTree's answers must fit in max_message_bytes");
  }
  if (limits.max_sessions_per_client > limits.max_sessions) {
    fail_setting("limits.max_sessions_per_client",
                 "must be at most max_sessions (" + std::to_string(limits.max_sessions) + ")");
  }
  // gRPC keeps a thread waiting for new calls, and refuses calls (with a
  // message of its own) when it can start no other: each session's vehicle
  // holds a frame stream open and makes one call at a time.
  if (uint64_t{limits.max_server_threads} < 2 * uint64_t{limits.max_sessions} + 2) {
    fail_setting("limits.max_server_threads",
                 "must be at least 2 x max_sessions + 2 (a frame stream and a call for each "
                 "session, and gRPC's own)");
  }
}

ServerConfig load_server_config(const std::string& path, ServerConfig config) {
  const auto text = read_text_file(path);
  if (!text) throw std::runtime_error("server config: cannot read " + path);
  return parse_server_config(*text, std::move(config));
}

}  // namespace ipp::service
