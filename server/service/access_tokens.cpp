#include "access_tokens.h"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "request_error.h"
#include "text_file.h"

namespace ipp::service {
namespace {

constexpr std::string_view kBearer = "bearer ";

// The scheme's name in any case (RFC 7235).
bool names_bearer(std::string_view authorization) {
  return authorization.size() >= kBearer.size() &&
         std::equal(kBearer.begin(), kBearer.end(), authorization.begin(),
                    [](char expected, char c) {
                      return std::tolower(static_cast<unsigned char>(c)) == expected;
                    });
}

[[noreturn]] void refuse(const char* rpc, const std::string& problem) {
  throw RequestError(grpc::StatusCode::UNAUTHENTICATED,
                     std::string(rpc) + ": metadata authorization: " + problem);
}

bool printable_ascii(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return c > ' ' && c < 0x7f; });
}

// Takes as long for every token of a length, wherever it differs, so that
// timing tells an attacker nothing about how much of a guess was right.
bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    difference |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return difference == 0;
}

// The client of a token without a name: its own, under a name that stays the
// same wherever the line moves in the file and tells nothing of the token.
constexpr std::string_view kUnnamed = "unnamed ";
std::string unnamed_client(std::string_view token) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_Digest(token.data(), token.size(), digest.data(), &length, EVP_sha256(), nullptr);
  std::string name(kUnnamed);
  for (int i = 0; i < 6; ++i) {
    std::array<char, 3> hex{};
    std::snprintf(hex.data(), hex.size(), "%02x", digest[i]);
    name += hex.data();
  }
  return name;
}

std::string_view trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

}  // namespace

AccessTokens AccessTokens::parse(const std::string& text, const std::string& origin) {
  AccessTokens tokens;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const std::string where = origin + ":" + std::to_string(number) + ": ";
    const std::string_view content = trimmed(line);
    if (content.empty() || content.front() == '#') continue;
    const auto space = content.find_first_of(" \t");
    const std::string_view token = content.substr(0, space);
    if (token.size() < kMinTokenLength || !printable_ascii(token)) {
      throw std::runtime_error(where + "a token must be at least " +
                               std::to_string(kMinTokenLength) +
                               " printable ASCII characters without spaces");
    }
    for (const Client& client : tokens.clients_) {
      if (client.token == token) {
        throw std::runtime_error(where + "the token of '" + client.name + "' again");
      }
    }
    const std::string_view name =
        space == std::string_view::npos ? std::string_view{} : trimmed(content.substr(space));
    if (name.starts_with(kUnnamed)) {
      throw std::runtime_error(where + "names that start with '" + std::string(kUnnamed) +
                               "' are those of tokens without a name");
    }
    tokens.clients_.push_back(
        {std::string(token), name.empty() ? unnamed_client(token) : std::string(name)});
  }
  if (tokens.clients_.empty()) {
    throw std::runtime_error(origin + ": no tokens (without tokens_file every call is let in)");
  }
  return tokens;
}

AccessTokens AccessTokens::load(const std::string& path) {
  const auto text = read_text_file(path);
  if (!text) throw std::runtime_error(path + ": cannot read");
  return parse(*text, path);
}

std::string AccessTokens::authenticate(std::optional<std::string_view> authorization,
                                       const char* rpc) const {
  if (!required()) return {};
  if (!authorization) refuse(rpc, "missing; send 'Bearer TOKEN' (ipp --token-file)");
  if (!names_bearer(*authorization)) refuse(rpc, "not 'Bearer TOKEN'");
  const std::string_view token = authorization->substr(kBearer.size());
  const Client* found = nullptr;
  // Every token is compared, so that the time taken does not tell which one
  // came closest.
  for (const Client& client : clients_) {
    if (same_secret(client.token, token)) found = &client;
  }
  if (found == nullptr) refuse(rpc, "token not accepted");
  return found->name;
}

}  // namespace ipp::service
