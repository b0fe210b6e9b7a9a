#pragma once

#include <cstdint>
#include <string>

#include "server_limits.h"

namespace ipp::service {

// Settings of one ipp-server process, read from YAML:
//
//   listen: 127.0.0.1:50051
//   log_level: info            # trace, debug, info, warn, error, critical, off
//   drain_period_s: 1.0        # NOT_SERVING before shutdown, for load balancers
//   shutdown_deadline_s: 10.0  # in-flight calls are cancelled after this
//   keepalive_time_s: 30.0     # every connection pinged this often, and
//   keepalive_timeout_s: 10.0  # closed, its calls ended, unanswered this long
//   limits: {max_sessions: 16, max_message_bytes: 33554432, ...}
//   auth: {tokens_file: /etc/ipp/tokens}   # AccessTokens; none: every call let in
//   tls: {cert_file: server.crt, key_file: server.key,   # PEM; none: plaintext
//         client_ca_file: clients.crt,  # optional: clients need a certificate it signed,
//                                       # whose common name names them without tokens
//         reload_interval_s: 60}   # how often the files are read again
struct ServerConfig {
  std::string listen = "127.0.0.1:50051";
  std::string log_level = "info";
  double drain_period_s = 1.0;
  double shutdown_deadline_s = 10.0;
  // A client gone silent (out of radio range: nothing resets the
  // connection) holds a server thread for each of its calls until then.
  double keepalive_time_s = 30.0;
  double keepalive_timeout_s = 10.0;
  ServerLimits limits;
  std::string tokens_file;
  // Both or neither.
  std::string tls_cert_file;
  std::string tls_key_file;
  // With TLS: clients must present a certificate one of these signed
  // (mutual TLS); empty: clients need none.
  std::string tls_client_ca_file;
  // A renewed certificate is served without a restart (which would lose
  // every session) once this long has passed.
  uint32_t tls_reload_interval_s = 60;
};

bool is_log_level(const std::string& name);

// Throws std::runtime_error "server config: KEY: PROBLEM".
[[noreturn]] void fail_setting(const std::string& key, const std::string& problem);

// `config` with the keys the YAML sets (so that files can be layered, a
// deployment's security settings over its limits, say). Throws
// std::runtime_error naming the key on unknown keys, mistyped or
// out-of-range values.
ServerConfig parse_server_config(const std::string& yaml_text, ServerConfig config = {});
ServerConfig load_server_config(const std::string& path, ServerConfig config = {});

// Throws as above, naming a limit that others make useless: a trajectory,
// frame or file chunk that it lets through but max_message_bytes does not.
// For the settings once every file is read, as one file may lower
// max_message_bytes and the next the limits it bounds: PlannerServer checks
// the settings it is given.
void check_limits_agree(const ServerLimits& limits);

}  // namespace ipp::service
