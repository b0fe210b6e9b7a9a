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

// Options every command shares.
struct ClientOptions {
  // HOST:PORT; empty means kDefaultServer (missions start their own then).
  std::string server;
  bool json = false;
  double timeout_s = 30.0;
  // How long calls that are safe to repeat go on being tried while the
  // server cannot be reached (missions only; 0: not at all).
  double reconnect_s = 30.0;
  int max_message_bytes = 32 << 20;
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

// A context whose deadline is the command timeout, plus `work_s` for a call
// the server may work on that long before it answers.
std::unique_ptr<grpc::ClientContext> make_context(const ClientOptions& options,
                                                  double work_s = 0.0);

// Throws RpcError "RPC failed (CODE): server message" unless OK.
void check_status(const grpc::Status& status, const std::string& rpc);

std::string status_code_name(grpc::StatusCode code);

}  // namespace ipp::client
