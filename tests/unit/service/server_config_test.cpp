#include "service/server_config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "ipp/v1/mapping.pb.h"
#include "service/server_limits.h"

namespace ipp::service {
namespace {

std::string error_of(const std::string& text) {
  try {
    check_limits_agree(parse_server_config(text).limits);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST(ServerConfig, DefaultsWhenEmpty) {
  const auto config = parse_server_config("");
  EXPECT_EQ(config.listen, "127.0.0.1:50051");
  EXPECT_EQ(config.limits.max_sessions, 16u);
  EXPECT_EQ(config.limits.max_sessions_per_client, 0u) << "no share: max_sessions";
  EXPECT_EQ(config.limits.max_message_bytes, 32u << 20);
}

TEST(ServerConfig, ReadsEveryKey) {
  const auto config = parse_server_config(R"(
listen: 0.0.0.0:6000
log_level: debug
drain_period_s: 0.5
shutdown_deadline_s: 3
keepalive_time_s: 5
keepalive_timeout_s: 2.5
limits:
  max_sessions: 2
  max_sessions_per_client: 1
  max_message_bytes: 1048576
  max_image_pixels: 1000
  max_query_points: 10
  max_map_extent_m: 50
  max_camera_range_m: 20
  max_range_voxels: 64
  max_frame_blocks: 500
  max_map_blocks: 9000
  max_trajectory_points: 300
  max_pending_frames: 3
  max_sequence_intervals: 40
  file_chunk_bytes: 4096
  max_concurrent_exports: 2
  session_idle_expiry_s: 0
  max_server_threads: 64
  export_stall_s: 2.5
  max_config_yaml_bytes: 1000
  max_budget_expansions: 70
  max_budget_cpu_ms: 800
auth: {tokens_file: /etc/ipp/tokens}
tls: {cert_file: server.crt, key_file: server.key, reload_interval_s: 300}
)");
  EXPECT_EQ(config.listen, "0.0.0.0:6000");
  EXPECT_EQ(config.log_level, "debug");
  EXPECT_DOUBLE_EQ(config.drain_period_s, 0.5);
  EXPECT_DOUBLE_EQ(config.shutdown_deadline_s, 3.0);
  EXPECT_DOUBLE_EQ(config.keepalive_time_s, 5.0);
  EXPECT_DOUBLE_EQ(config.keepalive_timeout_s, 2.5);
  EXPECT_EQ(config.limits.max_sessions, 2u);
  EXPECT_EQ(config.limits.max_sessions_per_client, 1u);
  EXPECT_EQ(config.limits.max_message_bytes, 1048576u);
  EXPECT_EQ(config.limits.max_image_pixels, 1000u);
  EXPECT_EQ(config.limits.max_query_points, 10u);
  EXPECT_DOUBLE_EQ(config.limits.max_map_extent_m, 50.0);
  EXPECT_DOUBLE_EQ(config.limits.max_camera_range_m, 20.0);
  EXPECT_EQ(config.limits.max_range_voxels, 64u);
  EXPECT_EQ(config.limits.max_frame_blocks, 500u);
  EXPECT_EQ(config.limits.max_map_blocks, 9000u);
  EXPECT_EQ(config.limits.max_trajectory_points, 300u);
  EXPECT_EQ(config.limits.max_pending_frames, 3u);
  EXPECT_EQ(config.limits.max_sequence_intervals, 40u);
  EXPECT_EQ(config.limits.file_chunk_bytes, 4096u);
  EXPECT_EQ(config.limits.max_concurrent_exports, 2u);
  EXPECT_DOUBLE_EQ(config.limits.session_idle_expiry_s, 0.0);
  EXPECT_EQ(config.limits.max_server_threads, 64u);
  EXPECT_DOUBLE_EQ(config.limits.export_stall_s, 2.5);
  EXPECT_EQ(config.limits.max_config_yaml_bytes, 1000u);
  EXPECT_EQ(config.limits.max_budget_expansions, 70u);
  EXPECT_DOUBLE_EQ(config.limits.max_budget_cpu_ms, 800.0);
  EXPECT_EQ(config.tokens_file, "/etc/ipp/tokens");
  EXPECT_EQ(config.tls_cert_file, "server.crt");
  EXPECT_EQ(config.tls_key_file, "server.key");
  EXPECT_EQ(config.tls_reload_interval_s, 300u);
  EXPECT_EQ(ServerConfig{}.tls_reload_interval_s, 60u);
}

TEST(ServerConfig, RejectsWithTheKeyNamed) {
  EXPECT_EQ(error_of("lisen: x"), "server config: lisen: unknown key");
  EXPECT_EQ(error_of("limits: {max_session: 3}"), "server config: limits.max_session: unknown key");
  EXPECT_EQ(error_of("limits: {max_sessions: 3, max_sessions: 30}"),
            "server config: limits.max_sessions: given twice");
  EXPECT_NE(error_of("limits: {max_sessions: 0}").find("limits.max_sessions: must be"),
            std::string::npos);
  EXPECT_NE(error_of("limits: {max_sessions: many}").find("limits.max_sessions: cannot read"),
            std::string::npos);
  EXPECT_EQ(error_of("limits: {max_message_bytes: 3000000000}"),
            "server config: limits.max_message_bytes: must be a whole number in [1, 2^31)");
  EXPECT_EQ(error_of("limits: {max_map_extent_m: 1e7}"),
            "server config: limits.max_map_extent_m: must be a number in (0, 1e6]");
  EXPECT_EQ(error_of("limits: {[a]: 1}"), "server config: limits: keys must be names");
  EXPECT_EQ(error_of("limits: {max_tree_nodes: 1000000}"),
            "server config: limits.max_tree_nodes: at up to 96 bytes a node, GetTree's answers "
            "must fit in max_message_bytes");
  EXPECT_EQ(error_of("limits: {max_sessions_per_client: -1}"),
            "server config: limits.max_sessions_per_client: must be a whole number in [0, 2^31)");
  EXPECT_EQ(error_of("limits: {max_sessions: 4, max_sessions_per_client: 5}"),
            "server config: limits.max_sessions_per_client: must be at most max_sessions (4)");
  EXPECT_EQ(error_of("limits: {max_sessions: 4, max_sessions_per_client: 4}"), "");
  EXPECT_EQ(error_of("limits: {max_sessions: 10, max_server_threads: 21}"),
            "server config: limits.max_server_threads: must be at least 2 x max_sessions + 2 (a "
            "frame stream and a call for each session, and gRPC's own)");
  EXPECT_NE(error_of("limits: {export_stall_s: 0}").find("limits.export_stall_s: must be"),
            std::string::npos);
  EXPECT_NE(error_of("limits: {max_message_bytes: 1000000}")
                .find("limits.max_trajectory_points: at up to 100 bytes a point"),
            std::string::npos);
  // gRPC would otherwise refuse the largest frames and chunks unexplained.
  EXPECT_EQ(error_of("limits: {max_message_bytes: 30000000}"),
            "server config: limits.max_image_pixels: frames of as many pixels take up to "
            "33178112 bytes (4 a pixel as FLOAT32_M), over max_message_bytes");
  EXPECT_EQ(error_of("limits: {max_message_bytes: 30000000, max_image_pixels: 7000000}"), "");
  // Judged once files are layered, not file by file.
  const auto smaller_messages = parse_server_config("limits: {max_message_bytes: 30000000}");
  EXPECT_NO_THROW(check_limits_agree(
      parse_server_config("limits: {max_image_pixels: 7000000}", smaller_messages).limits));
  EXPECT_EQ(error_of("limits: {file_chunk_bytes: 33554432}"),
            "server config: limits.file_chunk_bytes: chunks must fit in max_message_bytes");
  EXPECT_EQ(error_of("limits: {max_query_points: 1500000}"),
            "server config: limits.max_query_points: at up to 24 bytes a sample, answers must "
            "fit in max_message_bytes");
  // Answers fit, requests of as many points not.
  EXPECT_EQ(error_of("limits: {max_query_points: 1157044}"),
            "server config: limits.max_query_points: at up to 29 bytes a point, requests must "
            "fit in max_message_bytes");
  EXPECT_EQ(error_of("limits: {max_query_points: 1157043}"), "");
  ipp::v1::QueryMapRequest asked;
  asked.set_session_id(std::string(128, 's'));
  auto* point = asked.add_points_m();
  point->set_x(-1e300);
  point->set_y(1e300);
  point->set_z(-1e300);
  EXPECT_LE(asked.ByteSizeLong(), kQueryPointBytes + kQueryEnvelopeBytes);
  EXPECT_EQ(point->ByteSizeLong() + 2, kQueryPointBytes);
  ipp::v1::QueryMapResponse largest;
  auto* sample = largest.add_samples();
  sample->set_state(ipp::v1::VoxelState_MAX);
  sample->set_distance_m(-1e300);
  sample->set_weight(1e300);
  sample->set_interpolated(true);
  EXPECT_EQ(largest.ByteSizeLong(), kVoxelSampleBytes);
  EXPECT_NE(error_of("drain_period_s: -1").find("drain_period_s: must be"), std::string::npos);
  // "Wait for ever" written as a large number would overflow the deadline
  // into the past, and cancel every call at once.
  EXPECT_EQ(error_of("shutdown_deadline_s: 1e10"),
            "server config: shutdown_deadline_s: must be a number in [0, 1e6]");
  // Pinging without pause would flood every connection.
  EXPECT_EQ(error_of("keepalive_time_s: 0"),
            "server config: keepalive_time_s: must be a number in (0, 1e6]");
  EXPECT_NE(error_of("log_level: loud").find("log_level: unknown level"), std::string::npos);
  EXPECT_NE(error_of("limits: [1]").find("limits: expected a mapping"), std::string::npos);
  EXPECT_NE(error_of("listen: [").find("malformed YAML"), std::string::npos);
  EXPECT_EQ(error_of("auth: {tokens_file: ''}"),
            "server config: auth.tokens_file: must name a file");
  EXPECT_EQ(error_of("tls: {cert_file: server.crt}"),
            "server config: tls.key_file: missing: TLS needs the certificate and its key");
  // A section without its files would be security turned off unnoticed.
  EXPECT_EQ(error_of("auth: {}"), "server config: auth.tokens_file: missing");
  EXPECT_EQ(error_of("auth:"), "server config: auth.tokens_file: missing");
  EXPECT_EQ(error_of("tls: {}"),
            "server config: tls.cert_file: missing: TLS needs the certificate and its key");
  EXPECT_EQ(error_of("tls: {key_file: server.key, ca_file: ca.crt}"),
            "server config: tls.ca_file: unknown key");
  EXPECT_EQ(error_of("tls: {cert_file: a, key_file: b, reload_interval_s: 0}"),
            "server config: tls.reload_interval_s: must be a whole number in [1, 2^31)");
}

TEST(ServerConfig, LoadsFromAFile) {
  const std::string path = ::testing::TempDir() + "/ipp_server_config.yaml";
  std::ofstream(path) << "listen: 127.0.0.1:7000\n";
  EXPECT_EQ(load_server_config(path).listen, "127.0.0.1:7000");
  EXPECT_THROW(load_server_config(path + ".missing"), std::runtime_error);
}

TEST(ServerConfig, LogLevelNames) {
  EXPECT_TRUE(is_log_level("off"));
  EXPECT_TRUE(is_log_level("warn"));
  EXPECT_FALSE(is_log_level("verbose"));
}

TEST(ServerConfig, ALaterFileSetsItsKeysOverAnEarlierOne) {
  const ServerConfig base =
      parse_server_config("listen: 0.0.0.0:7000\nlimits: {max_sessions: 3, max_map_blocks: 99}\n");
  const ServerConfig layered = parse_server_config(
      "limits: {max_sessions: 5}\ntls: {cert_file: a.crt, key_file: a.key}\n", base);
  EXPECT_EQ(layered.listen, "0.0.0.0:7000");
  EXPECT_EQ(layered.limits.max_sessions, 5u);
  EXPECT_EQ(layered.limits.max_map_blocks, 99u);
  EXPECT_EQ(layered.tls_cert_file, "a.crt");
}

}  // namespace
}  // namespace ipp::service
