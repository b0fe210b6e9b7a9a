#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "server_limits.h"
#include "session.h"

namespace ipp::service {

// The live sessions of a server, at most one per vehicle of a client.
// Thread-safe.
class SessionRegistry {
 public:
  explicit SessionRegistry(const ServerLimits& limits);

  struct Creation {
    std::shared_ptr<Session> session;
    // Created before, by an equal request with the same request_id.
    bool repeated = false;
    // The session ended to make room, if one was: the caller lets it go
    // once the registry's lock is released (see remove()).
    std::shared_ptr<Session> ended;
  };
  // Assigns the session id. A description whose request_id the client's
  // vehicle's session was created with, and otherwise equal to what it was
  // created with, gets that session back. At the session limit, the session
  // idle longest makes room if it has been idle for over
  // limits.session_idle_expiry_s (a client that crashed or lost its link for
  // good would otherwise hold it for ever). Throws RequestError:
  // ALREADY_EXISTS when the client's vehicle has a session otherwise,
  // RESOURCE_EXHAUSTED at the session limit with none idle that long.
  Creation create(ipp::v1::Session description);
  // For a call to the session, which counts as its latest activity. Throws
  // RequestError(NOT_FOUND).
  std::shared_ptr<Session> get(const std::string& session_id) const;
  std::vector<std::shared_ptr<Session>> list() const;
  // Takes the session out and hands it to the caller, so that its end (its
  // worker joined, its map freed) comes after the registry's lock is
  // released rather than stalling every other session's calls. Throws
  // RequestError(NOT_FOUND).
  [[nodiscard]] std::shared_ptr<Session> remove(const std::string& session_id);
  std::size_t size() const;

 private:
  std::string new_id();
  // Out of the registry, the session idle longest if it has been idle for
  // over the expiry; null otherwise. With the lock held.
  std::shared_ptr<Session> take_idle_longest();

  const ServerLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::mt19937_64 id_generator_;
};

}  // namespace ipp::service
