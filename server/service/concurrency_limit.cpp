#include "concurrency_limit.h"

#include <utility>

#include "request_error.h"

namespace ipp::service {
namespace {

const std::string kWholeServer;

}  // namespace

ConcurrencyLimit::ConcurrencyLimit(uint32_t limit, std::string calls, std::string setting,
                                   Scope scope)
    : limit_(limit), calls_(std::move(calls)), setting_(std::move(setting)), scope_(scope) {}

ConcurrencyLimit::Slot::~Slot() {
  if (owner_ != nullptr) owner_->release(key_);
}

const std::string& ConcurrencyLimit::key_of(const std::string& client) const {
  return scope_ == Scope::kServer ? kWholeServer : client;
}

ConcurrencyLimit::Slot ConcurrencyLimit::acquire(const char* rpc, const std::string& client) {
  const std::string& key = key_of(client);
  const std::lock_guard lock(mutex_);
  uint32_t& held = in_use_[key];
  if (held >= limit_) {
    if (held == 0) in_use_.erase(key);
    const std::string whose =
        scope_ == Scope::kServer || client.empty() ? "" : " of client '" + client + "'";
    throw RequestError(grpc::StatusCode::UNAVAILABLE, std::string(rpc) + ": " + calls_ + whose +
                                                          " under way already reach " + setting_ +
                                                          " (" + std::to_string(limit_) +
                                                          "); retry once one has ended");
  }
  ++held;
  return Slot(*this, key);
}

uint32_t ConcurrencyLimit::in_use(const std::string& client) const {
  const std::lock_guard lock(mutex_);
  const auto it = in_use_.find(key_of(client));
  return it == in_use_.end() ? 0 : it->second;
}

void ConcurrencyLimit::release(const std::string& key) {
  const std::lock_guard lock(mutex_);
  const auto it = in_use_.find(key);
  if (--it->second == 0) in_use_.erase(it);
}

}  // namespace ipp::service
