#pragma once

#include <cstdint>
#include <mutex>
#include <string>

namespace ipp::service {

// At most `limit` calls of one kind under way at once, across the server;
// a call beyond is refused rather than queued, so that what each call holds
// (an export keeps its whole file until streamed) stays bounded. The
// refusal is UNAVAILABLE: the same call goes through once another has
// ended, and clients retry that code after a pause (the CLI does).
class ConcurrencyLimit {
 public:
  // Refusals name the calls (`calls`, e.g. "exports") and the setting of
  // the limit (e.g. "limits.max_concurrent_exports").
  ConcurrencyLimit(uint32_t limit, std::string calls, std::string setting);

  // A call's place, given back when it is destroyed.
  class Slot {
   public:
    Slot(Slot&& other) noexcept : owner_(other.owner_) { other.owner_ = nullptr; }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    Slot& operator=(Slot&&) = delete;
    ~Slot();

   private:
    friend class ConcurrencyLimit;
    explicit Slot(ConcurrencyLimit& owner) : owner_(&owner) {}
    ConcurrencyLimit* owner_;
  };

  // Throws RequestError (UNAVAILABLE, naming `rpc` and the setting)
  // when `limit` calls hold a slot.
  [[nodiscard]] Slot acquire(const char* rpc);
  uint32_t in_use() const;

 private:
  void release();

  const uint32_t limit_;
  const std::string calls_;
  const std::string setting_;
  mutable std::mutex mutex_;
  uint32_t in_use_ = 0;
};

}  // namespace ipp::service
