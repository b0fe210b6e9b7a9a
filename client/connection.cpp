#include "connection.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>

#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <string_view>

#include "text_file.h"

namespace ipp::client {

namespace {

// What gRPC's own refusals, which name no setting, come from on ipp-server.
std::string setting_behind(const grpc::Status& status) {
  // gRPC's synchronous server answers so while every thread it may start is
  // serving a call.
  if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
      status.error_message() == "Server Threadpool Exhausted") {
    return " (the server is serving as many calls at once as its limits.max_server_threads "
           "allows, open frame streams included; retry once some have ended)";
  }
  return "";
}

}  // namespace

RpcError::RpcError(const std::string& rpc, const grpc::Status& status)
    : CommandError(rpc + " failed (" + status_code_name(status.error_code()) +
                   "): " + status.error_message() + setting_behind(status)),
      code_(status.error_code()) {}

RpcError::RpcError(const RpcError& error, const std::string& addition)
    : CommandError(error.what() + addition), code_(error.code_) {}

namespace {

std::shared_ptr<grpc::ChannelCredentials> channel_credentials(
    const ClientCredentials& credentials) {
  if (!credentials.uses_tls()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  if (!credentials.tls_ca_file.empty()) {
    ssl.pem_root_certs = read_text_file(credentials.tls_ca_file);
  }
  if (!credentials.tls_cert_file.empty()) {
    ssl.pem_cert_chain = read_text_file(credentials.tls_cert_file);
    ssl.pem_private_key = read_text_file(credentials.tls_key_file);
  }
  return grpc::SslCredentials(ssl);
}

// Metadata rather than gRPC's call credentials, which are never sent over
// plaintext: a server behind a proxy or mesh that encrypts for it may still
// want the token.
std::unique_ptr<grpc::ClientContext> authorized_context(const ClientOptions& options) {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!options.credentials.token.empty()) {
    context->AddMetadata("authorization", "Bearer " + options.credentials.token);
  }
  return context;
}

}  // namespace

void check_token(const std::string& token, const std::string& origin) {
  // gRPC aborts on metadata outside printable ASCII, printing it; the
  // message names where the token came from, never the token.
  const bool printable =
      std::all_of(token.begin(), token.end(), [](char c) { return c > ' ' && c < 0x7f; });
  if (token.empty() || !printable) {
    throw CommandError(origin +
                       ": a token is one word of printable ASCII characters (the first line "
                       "of a token file that is not a # comment)");
  }
}

std::string read_token_file(const std::string& path) {
  std::istringstream lines(read_text_file(path));
  std::string line;
  while (std::getline(lines, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string token = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    check_token(token, "--token-file " + path);
    return token;
  }
  throw CommandError("--token-file " + path + ": holds no token");
}

std::shared_ptr<grpc::Channel> open_channel(const ClientOptions& options) {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(options.max_message_bytes);
  arguments.SetMaxSendMessageSize(options.max_message_bytes);
  // A dropped connection is tried again within a second, not after gRPC's
  // default backoff of up to two minutes, so that a mission riding out an
  // outage resumes as soon as the link is back. (The minimum backoff, which
  // gRPC takes as the time a connection attempt may take, stays at 20 s:
  // a slow radio link needs it.)
  arguments.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  arguments.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
  // A link that goes silent (a radio out of range resets nothing) fails the
  // calls under way within kKeepaliveTime_ms + kKeepaliveTimeout_ms, rather
  // than leaving a frame stream waiting for ever; ipp-server accepts pings
  // this often.
  arguments.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, kKeepaliveTime_ms);
  arguments.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, kKeepaliveTimeout_ms);
  arguments.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  if (!options.credentials.tls_server_name.empty()) {
    arguments.SetSslTargetNameOverride(options.credentials.tls_server_name);
  }
  return grpc::CreateCustomChannel(options.server.empty() ? kDefaultServer : options.server,
                                   channel_credentials(options.credentials), arguments);
}

bool is_loopback(const std::string& server) {
  std::string_view target = server;
  if (target.starts_with("unix:") || target.starts_with("unix-abstract:")) return true;
  for (const std::string_view scheme : {"dns:///", "ipv4:", "ipv6:"}) {
    if (target.starts_with(scheme)) {
      target.remove_prefix(scheme.size());
      break;
    }
  }
  // Several addresses, or a DNS server named: taken as leaving the machine.
  if (target.find_first_of(",/") != std::string_view::npos) return false;
  std::string host;
  if (target.starts_with('[')) {
    const auto close = target.find(']');
    if (close == std::string_view::npos) return false;
    host = target.substr(1, close - 1);
  } else {
    // HOST:PORT, or a host alone (an IPv6 address has colons of its own).
    const auto colon = target.find(':');
    const bool one_colon =
        colon != std::string_view::npos && target.find(':', colon + 1) == std::string_view::npos;
    host = one_colon ? target.substr(0, colon) : target;
  }
  if (host == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) != 1) return false;
  return IN6_IS_ADDR_LOOPBACK(&v6) || (IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127);
}

std::unique_ptr<grpc::ClientContext> make_stream_context(const ClientOptions& options) {
  return authorized_context(options);
}

std::unique_ptr<grpc::ClientContext> make_context(const ClientOptions& options, double work_s) {
  auto context = authorized_context(options);
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::duration_cast<std::chrono::system_clock::duration>(
                            std::chrono::duration<double>(options.timeout_s + work_s)));
  return context;
}

std::string status_code_name(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "CODE_" + std::to_string(static_cast<int>(code));
  }
}

void check_status(const grpc::Status& status, const std::string& rpc) {
  if (!status.ok()) throw RpcError(rpc, status);
}

}  // namespace ipp::client
