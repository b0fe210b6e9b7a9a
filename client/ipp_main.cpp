// ipp: the command-line client of ipp-server.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>
#include <vector>

#include "connection.h"
#include "health_command.h"
#include "map_commands.h"
#include "mission_commands.h"
#include "number_range.h"
#include "session_commands.h"
#include "world_command.h"

int main(int argc, char** argv) {
  CLI::App app{"ipp: online informative path planning client"};
  app.require_subcommand(1);
  ipp::client::ClientOptions options;
  if (const char* server = std::getenv("IPP_SERVER"); server != nullptr && *server != '\0') {
    options.server = server;
  }
  // Shared options may stand before or after the subcommand.
  app.fallthrough();
  app.add_option("--server", options.server,
                 "Server HOST:PORT (env IPP_SERVER; default 127.0.0.1:50051, except that a "
                 "mission without one starts its own local server)");
  app.add_flag("--json", options.json, "Print JSON for scripts");
  app.add_option("--timeout-s", options.timeout_s,
                 fmt::format("Deadline of each call (a lock-step NextTrajectory gets the server's "
                             "time limit on planning budgets more, as its session says), of a "
                             "download between two pieces of its file, and of a mission's frame "
                             "stream between two frames taken or acknowledged (at least {} s)",
                             ipp::client::kKeepaliveNotices_ms / 1000))
      ->capture_default_str()
      ->check(ipp::client::number_in(0.001, 1e6));
  // The options of the link to --server, which a mission without one leaves
  // out.
  std::vector<const CLI::Option*> link_options;
  link_options.push_back(
      app.add_option("--reconnect-s", options.reconnect_s,
                     "How long a lost link to --server is ridden out: calls (all but health) are "
                     "tried again, and a mission sends unacknowledged frames again, until the "
                     "server answers (0: fail at once)")
          ->capture_default_str()
          ->check(ipp::client::number_in(0.0, 1e6)));

  auto& credentials = options.credentials;
  link_options.push_back(
      app.add_flag("--tls", credentials.tls,
                   "Reach the server over TLS, trusting the system's certificate authorities"));
  link_options.push_back(
      app.add_option("--tls-ca", credentials.tls_ca_file,
                     "Reach the server over TLS, trusting the certificates in this PEM file")
          ->check(CLI::ExistingFile));
  link_options.push_back(
      app.add_option("--tls-server-name", credentials.tls_server_name,
                     "Reach the server over TLS, checking that its certificate names this host "
                     "rather than the one --server dials (an address, a tunnel)"));
  const auto client_certificate =
      app.add_option("--tls-cert", credentials.tls_cert_file,
                     "Reach the server over TLS, showing it this certificate (PEM, with its chain) "
                     "when it asks clients for one (its tls.client_ca_file); needs --tls-key")
          ->check(CLI::ExistingFile);
  const auto client_key = app.add_option("--tls-key", credentials.tls_key_file,
                                         "The private key of --tls-cert (PEM, no passphrase)")
                              ->check(CLI::ExistingFile);
  client_certificate->needs(client_key);
  client_key->needs(client_certificate);
  link_options.push_back(client_certificate);
  link_options.push_back(client_key);
  link_options.push_back(
      app.add_option("--token-file", credentials.token_file,
                     "Send the token in this file (its first line that is not a # comment) with "
                     "every call, as the server's auth.tokens_file asks (env IPP_TOKEN: the token "
                     "itself; this file wins over it)")
          ->check(CLI::ExistingFile));
  // Before any command runs.
  app.parse_complete_callback([&] {
    if (!credentials.token_file.empty()) {
      credentials.token = ipp::client::read_token_file(credentials.token_file);
    } else if (const char* token = std::getenv("IPP_TOKEN"); token != nullptr && *token != '\0') {
      credentials.token = token;
      ipp::client::check_token(credentials.token, "IPP_TOKEN");
    }
    // Only where it can be read on the way; a mission without --server keeps
    // the token to itself.
    if (!credentials.token.empty() && !credentials.uses_tls() && !options.server.empty() &&
        !ipp::client::is_loopback(options.server)) {
      std::cerr << "warning: the token goes to " << options.server
                << " in plaintext; add --tls or --tls-ca unless a tunnel or proxy encrypts the "
                   "link\n";
    }
  });

  ipp::client::add_health_command(app, options);
  ipp::client::add_session_commands(app, options);
  ipp::client::add_map_commands(app, options);
  ipp::client::add_mission_commands(app, options, link_options);
  ipp::client::add_world_command(app, options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
