#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ipp::service {

// The bearer tokens a server accepts, each naming the client it was given
// to, from a file of lines "TOKEN [CLIENT NAME]" (and comment lines that
// start with '#'). A token without a name is a client of its own, "unnamed "
// and the first 12 hex digits of the token's SHA-256, which no line may name.
// A call carries its token as the metadata "authorization: Bearer TOKEN".
// With no tokens file every call is let through: a server on loopback, or
// behind a proxy that authenticates for it.
class AccessTokens {
 public:
  AccessTokens() = default;
  // Throws std::runtime_error naming `origin` and the line: tokens shorter
  // than kMinTokenLength or with characters outside printable ASCII, a token
  // given twice, or no token at all (which would let every call through).
  static AccessTokens parse(const std::string& text, const std::string& origin);
  static AccessTokens load(const std::string& path);

  bool required() const { return !clients_.empty(); }
  std::size_t size() const { return clients_.size(); }
  // The client a call's `authorization` metadata (absent: nullopt) belongs
  // to, "" when no token is required; throws RequestError(UNAUTHENTICATED)
  // naming `rpc` when it carries no accepted token.
  std::string authenticate(std::optional<std::string_view> authorization, const char* rpc) const;

  static constexpr std::size_t kMinTokenLength = 16;

 private:
  struct Client {
    std::string token;
    std::string name;
  };
  std::vector<Client> clients_;
};

}  // namespace ipp::service
