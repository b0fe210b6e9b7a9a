#include "session_registry.h"

#include <fmt/format.h>
#include <google/protobuf/util/message_differencer.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "request_error.h"

namespace ipp::service {
namespace {

// Whether two descriptions ask for the same session: all but what the
// server adds when it creates one.
bool same_request(ipp::v1::Session a, ipp::v1::Session b) {
  for (auto* description : {&a, &b}) {
    description->clear_session_id();
    description->clear_created_unix_s();
  }
  return google::protobuf::util::MessageDifferencer::Equals(a, b);
}

}  // namespace

SessionRegistry::SessionRegistry(const ServerLimits& limits) : limits_(limits) {}

std::string SessionRegistry::new_id() {
  // Ids are not part of any planning run, so they need not be reproducible;
  // they should not be guessable from one another, which a seeded generator's
  // are once a few hundred have been seen: each is drawn from the system's
  // entropy source.
  const auto draw = [this] { return uint64_t{id_source_()} << 32 | id_source_(); };
  // A repeat within a few draws means the source is broken, not unlucky.
  for (int attempt = 0; attempt < 4; ++attempt) {
    std::string id = fmt::format("s-{:016x}{:016x}", draw(), draw());
    if (!sessions_.contains(id)) return id;
  }
  throw RequestError(grpc::StatusCode::INTERNAL,
                     "the system's entropy source gave the id of a session held already");
}

SessionRegistry::Creation SessionRegistry::create(ipp::v1::Session description) {
  std::lock_guard lock(mutex_);
  // The session to end to make room, and why: ended only once the new one
  // exists, so that a failure to create it (at a thread limit, say) ends none.
  Sessions::iterator making_room = sessions_.end();
  const char* why = nullptr;
  for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
    const auto& [id, session] = *it;
    // Per client, so that the refusal tells nothing of other clients' fleets.
    if (session->vehicle_id() != description.vehicle_id() ||
        session->client() != description.client()) {
      continue;
    }
    const std::string& request_id = description.request_id();
    if (request_id.empty() || request_id != session->creation().request_id()) {
      // The vehicle's client crashed, or lost its link for good, and asks
      // again: the old session makes way.
      if (idle_past_expiry(*session)) {
        making_room = it;
        why = "for a new one of the same vehicle";
        break;
      }
      throw RequestError(grpc::StatusCode::ALREADY_EXISTS,
                         fmt::format("vehicle_id: vehicle '{}' already has session {}",
                                     description.vehicle_id(), id));
    }
    if (!same_request(session->creation(), description)) {
      throw RequestError(
          grpc::StatusCode::ALREADY_EXISTS,
          fmt::format("request_id: '{}' created session {} from another request", request_id, id));
    }
    return {session, true, nullptr};
  }
  if (making_room == sessions_.end() && limits_.max_sessions_per_client > 0 &&
      held_by(description.client()) >= limits_.max_sessions_per_client) {
    making_room = idle_longest(&description.client());
    why = "for a new one of the same client";
    if (making_room == sessions_.end()) {
      throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                         fmt::format("client '{}' holds its share of {} sessions "
                                     "(limits.max_sessions_per_client), none idle for over {} s "
                                     "(limits.session_idle_expiry_s)",
                                     description.client(), limits_.max_sessions_per_client,
                                     limits_.session_idle_expiry_s));
    }
  }
  if (making_room == sessions_.end() && sessions_.size() >= limits_.max_sessions) {
    making_room = idle_longest();
    why = "for a new one";
    if (making_room == sessions_.end()) {
      throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                         fmt::format("the server holds its limit of {} sessions, none idle for "
                                     "over {} s (limits.session_idle_expiry_s)",
                                     limits_.max_sessions, limits_.session_idle_expiry_s));
    }
  }
  description.set_session_id(new_id());
  auto session = std::make_shared<Session>(std::move(description), limits_);
  std::shared_ptr<Session> ended =
      making_room == sessions_.end() ? nullptr : take(making_room, why);
  sessions_.emplace(session->id(), session);
  return {session, false, std::move(ended)};
}

std::shared_ptr<Session> SessionRegistry::get(const std::string& session_id,
                                              const std::string& client) const {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(session_id);
  if (it == sessions_.end()) {
    throw RequestError(grpc::StatusCode::NOT_FOUND,
                       fmt::format("session_id: no session '{}'", session_id));
  }
  if (it->second->client() != client) {
    throw RequestError(grpc::StatusCode::PERMISSION_DENIED,
                       "session_id: " + session_id + " belongs to another client");
  }
  it->second->touch();
  return it->second;
}

bool SessionRegistry::idle_past_expiry(const Session& session) const {
  return limits_.session_idle_expiry_s > 0.0 &&
         std::chrono::duration<double>(session.idle_for()).count() > limits_.session_idle_expiry_s;
}

std::shared_ptr<Session> SessionRegistry::take(Sessions::iterator it, const char* why) {
  spdlog::warn("session {} of vehicle '{}' ended after {:.0f} s idle, to make room {}", it->first,
               it->second->vehicle_id(),
               std::chrono::duration<double>(it->second->idle_for()).count(), why);
  std::shared_ptr<Session> taken = std::move(it->second);
  sessions_.erase(it);
  taken->end();
  return taken;
}

std::size_t SessionRegistry::held_by(const std::string& client) const {
  return static_cast<std::size_t>(
      std::count_if(sessions_.begin(), sessions_.end(),
                    [&](const auto& entry) { return entry.second->client() == client; }));
}

SessionRegistry::Sessions::iterator SessionRegistry::idle_longest(const std::string* client) {
  auto idlest = sessions_.end();
  for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
    if (client != nullptr && it->second->client() != *client) continue;
    if (idlest == sessions_.end() || it->second->idle_for() > idlest->second->idle_for()) {
      idlest = it;
    }
  }
  if (idlest == sessions_.end() || !idle_past_expiry(*idlest->second)) return sessions_.end();
  return idlest;
}

std::vector<std::shared_ptr<Session>> SessionRegistry::list() const {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<Session>> out;
  out.reserve(sessions_.size());
  for (const auto& [id, session] : sessions_) out.push_back(session);
  return out;
}

std::shared_ptr<Session> SessionRegistry::remove(const std::string& session_id) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(session_id);
  if (it == sessions_.end()) {
    throw RequestError(grpc::StatusCode::NOT_FOUND,
                       fmt::format("session_id: no session '{}'", session_id));
  }
  std::shared_ptr<Session> removed = std::move(it->second);
  sessions_.erase(it);
  removed->end();
  return removed;
}

std::size_t SessionRegistry::size() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace ipp::service
