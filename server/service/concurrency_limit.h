#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace ipp::service {

// At most `limit` calls of one kind under way at once, across the server or
// for each client; a call beyond is refused rather than queued, so that what
// each call holds (an export keeps its whole file until streamed, a frame
// stream a server thread) stays bounded. The refusal is UNAVAILABLE: the
// same call goes through once another has ended (a client's own stream
// that outlived its link, say), and clients retry that code after a pause
// (the CLI does).
class ConcurrencyLimit {
 public:
  enum class Scope {
    kServer,
    // Each client's calls counted apart: one client cannot take every slot
    // from the others.
    kEachClient,
  };

  // Refusals name the calls (`calls`, e.g. "exports") and the setting of
  // the limit (e.g. "limits.max_concurrent_exports").
  ConcurrencyLimit(uint32_t limit, std::string calls, std::string setting,
                   Scope scope = Scope::kServer);

  // A call's place, given back when it is destroyed.
  class Slot {
   public:
    Slot(Slot&& other) noexcept : owner_(other.owner_), key_(std::move(other.key_)) {
      other.owner_ = nullptr;
    }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    Slot& operator=(Slot&&) = delete;
    ~Slot();

   private:
    friend class ConcurrencyLimit;
    Slot(ConcurrencyLimit& owner, std::string key) : owner_(&owner), key_(std::move(key)) {}
    ConcurrencyLimit* owner_;
    // What the slot is counted under (key_of).
    std::string key_;
  };

  // Throws RequestError (naming `rpc` and the setting) when `limit` calls
  // hold a slot: across the server, or of `client`.
  [[nodiscard]] Slot acquire(const char* rpc, const std::string& client = {});
  uint32_t in_use(const std::string& client = {}) const;

 private:
  void release(const std::string& key);
  // Slots are counted by client in either scope, the server's under "".
  const std::string& key_of(const std::string& client) const;

  const uint32_t limit_;
  const std::string calls_;
  const std::string setting_;
  const Scope scope_;
  mutable std::mutex mutex_;
  // Only clients holding a slot: as many entries as calls at most.
  std::map<std::string, uint32_t> in_use_;
};

}  // namespace ipp::service
