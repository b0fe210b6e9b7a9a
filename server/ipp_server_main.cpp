// ipp-server: hosts planning sessions over gRPC until SIGTERM or SIGINT;
// SIGHUP reloads its tokens file.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <pthread.h>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include "service/planner_server.h"
#include "service/server_config.h"

namespace {

// Blocks the signals the server answers in every thread (gRPC's included) so
// that the main thread alone receives them through sigwait.
sigset_t block_server_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ipp-server: online informative path planning over gRPC"};
  std::vector<std::string> config_paths;
  std::string listen;
  std::string log_level;
  bool check_only = false;
  app.add_option("--config", config_paths,
                 "Server settings (YAML); given again, each file sets the keys it names over "
                 "the files before it")
      ->check(CLI::ExistingFile);
  app.add_option("--listen", listen, "HOST:PORT to bind; port 0 picks a free port");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical or off");
  app.add_flag("--check-config", check_only,
               "Check the settings (the file, the flags above, and the tokens, certificate and key "
               "files they name), say whether they are valid and exit without serving");
  CLI11_PARSE(app, argc, argv);

  spdlog::set_default_logger(spdlog::stderr_color_mt("ipp-server"));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  try {
    ipp::service::ServerConfig config;
    for (const auto& path : config_paths) {
      config = ipp::service::load_server_config(path, std::move(config));
    }
    if (!listen.empty()) config.listen = listen;
    if (!log_level.empty()) config.log_level = log_level;
    if (!ipp::service::is_log_level(config.log_level)) {
      throw std::runtime_error("unknown log level '" + config.log_level + "'");
    }
    spdlog::set_level(spdlog::level::from_str(config.log_level));
    const sigset_t signals = block_server_signals();
    ipp::service::PlannerServer server(config);
    if (check_only) {
      ipp::service::split_host_port(config.listen);
      std::printf("ipp-server: settings valid: listen %s, up to %u sessions, %s\n",
                  config.listen.c_str(), config.limits.max_sessions, server.security().c_str());
      return 0;
    }
    server.start();
    std::fflush(stderr);

    int signal_number = 0;
    while (true) {
      if (const int error = sigwait(&signals, &signal_number); error != 0) {
        throw std::runtime_error(std::string("waiting for signals failed: ") +
                                 std::strerror(error));
      }
      if (signal_number != SIGHUP) break;
      spdlog::info("received SIGHUP");
      server.reload_tokens();
    }
    spdlog::info("received {}, shutting down", signal_number == SIGTERM ? "SIGTERM" : "SIGINT");
    server.begin_drain();
    std::this_thread::sleep_for(std::chrono::duration<double>(config.drain_period_s));
    server.shutdown();
    server.wait();
  } catch (const std::exception& e) {
    // Also with logging off: a server that does not start says why.
    if (spdlog::should_log(spdlog::level::critical)) {
      spdlog::critical("{}", e.what());
    } else {
      std::fprintf(stderr, "ipp-server: %s\n", e.what());
    }
    return 1;
  }
  return 0;
}
