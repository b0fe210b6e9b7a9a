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
  // created with, gets that session back. A session idle for over
  // limits.session_idle_expiry_s (its client crashed, or lost its link for
  // good, and would otherwise hold it for ever) makes way for a new one of
  // its vehicle, at the client's share of sessions the client's one idle
  // longest, and at the session limit the one idle longest for anyone's.
  // Throws RequestError: ALREADY_EXISTS when the client's vehicle has a
  // session otherwise, RESOURCE_EXHAUSTED at the client's share or the
  // session limit with none idle that long.
  Creation create(ipp::v1::Session description);
  // For a call of `client` to the session, which counts as its latest
  // activity. Throws RequestError: NOT_FOUND, or PERMISSION_DENIED for
  // another client's session, which that call leaves as idle as it was (or
  // a client could keep another's abandoned session from expiring).
  std::shared_ptr<Session> get(const std::string& session_id, const std::string& client) const;
  std::vector<std::shared_ptr<Session>> list() const;
  // Takes the session out and hands it to the caller, so that its end (its
  // worker joined, its map freed) comes after the registry's lock is
  // released rather than stalling every other session's calls. Throws
  // RequestError(NOT_FOUND).
  [[nodiscard]] std::shared_ptr<Session> remove(const std::string& session_id);
  std::size_t size() const;

 private:
  using Sessions = std::map<std::string, std::shared_ptr<Session>>;

  std::string new_id();
  bool idle_past_expiry(const Session& session) const;
  // The sessions `client` holds; with the lock held, as below.
  std::size_t held_by(const std::string& client) const;
  // Out of the registry, logged with `why`; with the lock held, as below.
  std::shared_ptr<Session> take(Sessions::iterator it, const char* why);
  // The session idle longest (of `client` only, when given) if it has been
  // idle past the expiry; end() otherwise.
  Sessions::iterator idle_longest(const std::string* client = nullptr);

  const ServerLimits limits_;
  mutable std::mutex mutex_;
  Sessions sessions_;
  // The kernel's, rather than the processor's random instructions, which
  // some processors' firmware has broken.
  std::random_device id_source_{"/dev/urandom"};
};

}  // namespace ipp::service
