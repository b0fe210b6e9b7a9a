#pragma once

#include <grpcpp/create_channel.h>

#include <memory>

#include "ipp/v1/planner_service.grpc.pb.h"
#include "service/planner_server.h"

namespace ipp::testing {

// A real server on a free loopback port and a stub talking to it.
struct LoopbackServer {
  explicit LoopbackServer(service::ServerConfig config = {}) {
    config.listen = "127.0.0.1:0";
    server = std::make_unique<service::PlannerServer>(config);
    server->start();
    grpc::ChannelArguments arguments;
    arguments.SetMaxSendMessageSize(64 << 20);
    arguments.SetMaxReceiveMessageSize(64 << 20);
    channel =
        grpc::CreateCustomChannel(server->address(), grpc::InsecureChannelCredentials(), arguments);
    stub = ipp::v1::PlannerService::NewStub(channel);
  }

  std::unique_ptr<service::PlannerServer> server;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<ipp::v1::PlannerService::Stub> stub;
};

}  // namespace ipp::testing
