#include "health_command.h"

#include <iostream>

#include "grpc/health/v1/health.grpc.pb.h"
#include "output.h"

namespace ipp::client {

void add_health_command(CLI::App& app, const ClientOptions& options) {
  auto* command = app.add_subcommand("health", "Check that a server is up and serving");
  auto service = std::make_shared<std::string>();
  command->add_option("--service", *service, "Service to check; empty means the whole server")
      ->default_str("");
  command->callback([&options, service] {
    auto stub = grpc::health::v1::Health::NewStub(open_channel(options));
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(*service);
    grpc::health::v1::HealthCheckResponse response;
    const auto context = make_context(options);
    check_status(stub->Check(context.get(), request, &response), "Health.Check");
    const std::string status =
        grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
    if (options.json) {
      std::cout << to_json(response) << "\n";
    } else {
      std::cout << (options.server.empty() ? kDefaultServer : options.server) << " "
                << (service->empty() ? "" : *service + " ") << status << "\n";
    }
    if (response.status() != grpc::health::v1::HealthCheckResponse::SERVING) {
      throw CommandError("server is " + status);
    }
  });
}

}  // namespace ipp::client
