#include "service/session_registry.h"

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "service/request_error.h"

namespace ipp::service {
namespace {

ipp::v1::Session for_vehicle(const std::string& vehicle) {
  ipp::v1::Session description;
  description.set_vehicle_id(vehicle);
  return description;
}

ServerLimits with_max_sessions(uint32_t count) {
  ServerLimits limits;
  limits.max_sessions = count;
  return limits;
}

grpc::StatusCode code_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const RequestError& e) {
    return e.code();
  }
  return grpc::StatusCode::OK;
}

TEST(SessionRegistry, CreatesDistinctIdsAndFindsThem) {
  SessionRegistry registry(with_max_sessions(8));
  std::set<std::string> ids;
  for (int i = 0; i < 5; ++i) {
    const auto session = registry.create(for_vehicle("mav-" + std::to_string(i))).session;
    EXPECT_EQ(registry.get(session->id(), "")->vehicle_id(), "mav-" + std::to_string(i));
    EXPECT_EQ(session->describe().session_id(), session->id());
    ids.insert(session->id());
  }
  EXPECT_EQ(ids.size(), 5u);
  EXPECT_EQ(registry.list().size(), 5u);
}

TEST(SessionRegistry, IdsCarry128BitsAndAreNotRepeatedByAnotherRegistry) {
  // Ids from a seeded generator repeat when two servers draw the same seed;
  // 128 drawn bits do not, in practice.
  std::set<std::string> ids;
  for (int server = 0; server < 2; ++server) {
    SessionRegistry registry(with_max_sessions(64));
    for (int i = 0; i < 64; ++i) {
      const std::string id = registry.create(for_vehicle("mav-" + std::to_string(i))).session->id();
      ASSERT_EQ(id.size(), 2u + 32u) << id;
      EXPECT_EQ(id.substr(0, 2), "s-");
      EXPECT_EQ(id.find_first_not_of("0123456789abcdef", 2), std::string::npos) << id;
      ids.insert(id);
    }
  }
  EXPECT_EQ(ids.size(), 128u);
}

TEST(SessionRegistry, OneSessionPerVehicleOfAClient) {
  SessionRegistry registry(with_max_sessions(8));
  registry.create(for_vehicle("mav"));
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("mav")); }),
            grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(registry.size(), 1u);
  // Another client's vehicle of the same name is another vehicle.
  ipp::v1::Session theirs = for_vehicle("mav");
  theirs.set_client("other fleet");
  const auto other = registry.create(theirs).session;
  EXPECT_EQ(other->client(), "other fleet");
  EXPECT_EQ(code_of([&] { registry.create(theirs); }), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(registry.size(), 2u);
}

TEST(SessionRegistry, AnEqualRequestWithItsRequestIdGetsTheSessionBack) {
  SessionRegistry registry(with_max_sessions(1));
  ipp::v1::Session asked = for_vehicle("mav");
  asked.set_request_id("create-1");
  asked.set_created_unix_s(100.0);
  const auto created = registry.create(asked);
  EXPECT_FALSE(created.repeated);
  // Again, a moment later, at the session limit.
  asked.set_created_unix_s(101.0);
  const auto again = registry.create(asked);
  EXPECT_TRUE(again.repeated);
  EXPECT_EQ(again.session, created.session);
  EXPECT_EQ(registry.size(), 1u);

  ipp::v1::Session other_seed = asked;
  other_seed.set_seed(asked.seed() + 1);
  EXPECT_EQ(code_of([&] { registry.create(other_seed); }), grpc::StatusCode::ALREADY_EXISTS);
  ipp::v1::Session other_id = asked;
  other_id.set_request_id("create-2");
  EXPECT_EQ(code_of([&] { registry.create(other_id); }), grpc::StatusCode::ALREADY_EXISTS);
  ipp::v1::Session no_id = asked;
  no_id.clear_request_id();
  EXPECT_EQ(code_of([&] { registry.create(no_id); }), grpc::StatusCode::ALREADY_EXISTS);
  // Another client's request with the id is another request.
  ipp::v1::Session theirs = asked;
  theirs.set_client("other fleet");
  EXPECT_EQ(code_of([&] { registry.create(theirs); }), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST(SessionRegistry, LimitIsResourceExhaustedAndFreedByRemove) {
  SessionRegistry registry(with_max_sessions(2));
  const auto first = registry.create(for_vehicle("a")).session;
  registry.create(for_vehicle("b"));
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("c")); }),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(registry.size(), 2u);
  const std::shared_ptr<Session> removed = registry.remove(first->id());
  EXPECT_EQ(removed, first);
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("c")); }), grpc::StatusCode::OK);
}

TEST(SessionRegistry, AtTheLimitTheSessionIdleLongestPastTheExpiryMakesRoom) {
  ServerLimits limits = with_max_sessions(2);
  limits.session_idle_expiry_s = 1.0;
  SessionRegistry registry(limits);
  const std::string a = registry.create(for_vehicle("a")).session->id();
  const std::string b = registry.create(for_vehicle("b")).session->id();
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("c")); }),
            grpc::StatusCode::RESOURCE_EXHAUSTED)
      << "none idle long enough yet";
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  registry.get(b, "");  // a call for b
  // Another client's call for a, refused, is no activity of a's.
  EXPECT_EQ(code_of([&] { registry.get(a, "intruder"); }), grpc::StatusCode::PERMISSION_DENIED);
  auto creation = registry.create(for_vehicle("c"));
  ASSERT_NE(creation.ended, nullptr);
  EXPECT_EQ(creation.ended->id(), a);
  EXPECT_EQ(creation.ended.use_count(), 1) << "it ends with the caller, not under the registry";
  EXPECT_EQ(code_of([&] { registry.get(a, ""); }), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(code_of([&] { registry.get(b, ""); }), grpc::StatusCode::OK);
  EXPECT_EQ(registry.size(), 2u);
}

ipp::v1::Session of_client(const std::string& client, const std::string& vehicle) {
  ipp::v1::Session description = for_vehicle(vehicle);
  description.set_client(client);
  return description;
}

TEST(SessionRegistry, AClientBeyondItsShareIsRefusedWhileOthersAreNot) {
  ServerLimits limits = with_max_sessions(4);
  limits.max_sessions_per_client = 2;
  SessionRegistry registry(limits);
  registry.create(of_client("station-1", "a"));
  ipp::v1::Session second = of_client("station-1", "b");
  second.set_request_id("create-b");
  const auto created = registry.create(second).session;
  try {
    registry.create(of_client("station-1", "c"));
    FAIL() << "a third session for a share of two";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(std::string(e.what()),
              "client 'station-1' holds its share of 2 sessions "
              "(limits.max_sessions_per_client), none idle for over 1800 s "
              "(limits.session_idle_expiry_s)");
  }
  EXPECT_EQ(registry.size(), 2u) << "the refusal changed nothing";
  // A repeated request at the share gets its session back.
  EXPECT_EQ(registry.create(second).session, created);
  registry.create(of_client("station-2", "a"));
  registry.create(of_client("station-2", "b"));
  EXPECT_EQ(code_of([&] { registry.create(of_client("station-2", "c")); }),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(registry.size(), 4u);
}

TEST(SessionRegistry, AtItsShareAClientsOwnSessionIdlePastTheExpiryMakesRoom) {
  ServerLimits limits = with_max_sessions(8);
  limits.max_sessions_per_client = 2;
  limits.session_idle_expiry_s = 1.0;
  SessionRegistry registry(limits);
  const std::string others = registry.create(of_client("station-2", "a")).session->id();
  const std::string a = registry.create(of_client("station-1", "a")).session->id();
  const std::string b = registry.create(of_client("station-1", "b")).session->id();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  registry.get(b, "station-1");
  auto creation = registry.create(of_client("station-1", "c"));
  ASSERT_NE(creation.ended, nullptr);
  EXPECT_EQ(creation.ended->id(), a) << "its own idle session, not the other client's idler one";
  EXPECT_EQ(code_of([&] { registry.get(others, "station-2"); }), grpc::StatusCode::OK);
  EXPECT_EQ(registry.size(), 3u);
}

TEST(SessionRegistry, WithoutAShareOneClientMayHoldEverySession) {
  SessionRegistry registry(with_max_sessions(3));
  for (const char* vehicle : {"a", "b", "c"}) registry.create(of_client("station-1", vehicle));
  EXPECT_EQ(code_of([&] { registry.create(of_client("station-2", "a")); }),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST(SessionRegistry, AVehiclesSessionIdlePastTheExpiryMakesWayForItsNewOne) {
  ServerLimits limits = with_max_sessions(4);
  limits.session_idle_expiry_s = 1.0;
  SessionRegistry registry(limits);
  const std::string old = registry.create(for_vehicle("a")).session->id();
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("a")); }), grpc::StatusCode::ALREADY_EXISTS);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  // Its client crashed and starts again.
  auto creation = registry.create(for_vehicle("a"));
  ASSERT_NE(creation.ended, nullptr);
  EXPECT_EQ(creation.ended->id(), old);
  EXPECT_NE(creation.session->id(), old);
  EXPECT_EQ(registry.size(), 1u);
}

TEST(SessionRegistry, WithoutAnExpiryNoSessionMakesRoom) {
  ServerLimits limits = with_max_sessions(1);
  limits.session_idle_expiry_s = 0.0;
  SessionRegistry registry(limits);
  registry.create(for_vehicle("a"));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("b")); }),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(code_of([&] { registry.create(for_vehicle("a")); }), grpc::StatusCode::ALREADY_EXISTS);
}

TEST(SessionRegistry, ARemovedSessionEndsWithItsCallerNotUnderTheRegistry) {
  SessionRegistry registry(with_max_sessions(2));
  const std::string id = registry.create(for_vehicle("a")).session->id();
  registry.create(for_vehicle("b"));
  std::shared_ptr<Session> removed = registry.remove(id);
  // The last owner is the caller: dropping it, the worker's join and the
  // map's release happen outside the registry's lock.
  EXPECT_EQ(removed.use_count(), 1);
  const std::weak_ptr<Session> watched = removed;
  removed.reset();
  EXPECT_TRUE(watched.expired());
  EXPECT_EQ(registry.size(), 1u);
  EXPECT_EQ(code_of([&] { registry.get(id, ""); }), grpc::StatusCode::NOT_FOUND);
}

TEST(SessionRegistry, UnknownIdsAreNotFound) {
  SessionRegistry registry(with_max_sessions(2));
  EXPECT_EQ(code_of([&] { registry.get("s-nope", ""); }), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(code_of([&] { (void)registry.remove("s-nope"); }), grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace ipp::service
