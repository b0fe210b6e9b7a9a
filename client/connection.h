#pragma once

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>
#include <grpcpp/support/status.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace ipp::client {

inline constexpr const char* kDefaultServer = "127.0.0.1:50051";

// Pings while calls are under way, and how long an answer may take.
inline constexpr int kKeepaliveTime_ms = 10000;
inline constexpr int kKeepaliveTimeout_ms = 5000;
// How long keepalive may take to find a silent link: three rounds of ping
// and answer. A stream's stall limit is never below it, as a silent link is
// an outage to ride out rather than a hung server.
inline constexpr int kKeepaliveNotices_ms = 3 * (kKeepaliveTime_ms + kKeepaliveTimeout_ms);

// How the CLI reaches a secured server (ipp-server's tls and auth settings).
struct ClientCredentials {
  // TLS, trusting the certificates of tls_ca_file, or the system's when
  // that is empty; a tls_ca_file, tls_server_name or tls_cert_file means TLS.
  bool tls = false;
  std::string tls_ca_file;
  // The name the server's certificate must carry when it is not the host
  // dialled (an address, or a name that a tunnel or proxy forwards).
  std::string tls_server_name;
  // The certificate (PEM, its chain) and key the CLI shows a server that
  // asks clients for one (tls.client_ca_file); both or neither, and either
  // means TLS.
  std::string tls_cert_file;
  std::string tls_key_file;
  // Sent with every call as "authorization: Bearer TOKEN"; empty: none.
  std::string token;
  // The file the token was read from (--token-file), for missions a series
  // starts.
  std::string token_file;

  bool uses_tls() const {
    return tls || !tls_ca_file.empty() || !tls_server_name.empty() || !tls_cert_file.empty();
  }
};

// Throws CommandError naming `origin` unless `token` can be sent: one word
// of printable ASCII.
void check_token(const std::string& token, const std::string& origin);
// The token in `path`: its first line that is neither empty nor a comment.
// Throws CommandError when there is none, or it cannot be sent.
std::string read_token_file(const std::string& path);

// Options every command shares.
struct ClientOptions {
  // HOST:PORT; empty means kDefaultServer (missions start their own then).
  std::string server;
  bool json = false;
  double timeout_s = 30.0;
  // How long calls that are safe to repeat go on being tried while the
  // server cannot be reached (0: not at all).
  double reconnect_s = 30.0;
  int max_message_bytes = 32 << 20;
  ClientCredentials credentials;
};

// An error to report to the user; the CLI prints it and exits non-zero.
class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A call the server refused or could not be reached for.
class RpcError : public CommandError {
 public:
  RpcError(const std::string& rpc, const grpc::Status& status);
  // `error` with `addition` at the end of its message.
  RpcError(const RpcError& error, const std::string& addition);
  grpc::StatusCode code() const { return code_; }

 private:
  grpc::StatusCode code_;
};

std::shared_ptr<grpc::Channel> open_channel(const ClientOptions& options);

// Whether a gRPC target names this machine, where plaintext does not leave
// it: a unix socket, localhost, or an address in 127.0.0.0/8 or ::1, with
// or without a port or an ipv4:, ipv6: or dns:/// scheme.
bool is_loopback(const std::string& server);

// A context whose deadline is the command timeout, plus `work_s` for a call
// the server may work on that long before it answers.
std::unique_ptr<grpc::ClientContext> make_context(const ClientOptions& options,
                                                  double work_s = 0.0);
// A context without a deadline, for a stream that lasts the whole mission.
std::unique_ptr<grpc::ClientContext> make_stream_context(const ClientOptions& options);

// Throws RpcError "RPC failed (CODE): server message" unless OK.
void check_status(const grpc::Status& status, const std::string& rpc);

std::string status_code_name(grpc::StatusCode code);

}  // namespace ipp::client
