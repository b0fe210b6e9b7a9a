#include "service/access_tokens.h"

#include <gtest/gtest.h>

#include "service/request_error.h"

namespace ipp::service {
namespace {

constexpr const char* kGroundStation = "0123456789abcdef-ground";
constexpr const char* kDrone = "fedcba9876543210-drone";

std::string parse_error(const std::string& text) {
  try {
    AccessTokens::parse(text, "tokens");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

// The status and message of a refused call; OK when let in.
grpc::Status outcome(const AccessTokens& tokens, std::optional<std::string_view> authorization) {
  try {
    tokens.authenticate(authorization, "GetStats");
  } catch (const RequestError& e) {
    return e.status();
  }
  return grpc::Status::OK;
}

TEST(AccessTokens, ReadsTokensWithTheirClientsSkippingCommentsAndBlankLines) {
  const auto tokens = AccessTokens::parse(
      std::string("# fleet A\n\n") + kGroundStation + "  ground station 1 \n" + kDrone +
          "\n  # a drone without a name, and a name with a #\n" + kDrone + "x drone #2\n",
      "tokens");
  EXPECT_TRUE(tokens.required());
  EXPECT_EQ(tokens.size(), 3u);
  EXPECT_EQ(tokens.authenticate(std::string("Bearer ") + kGroundStation, "GetStats"),
            "ground station 1");
  const std::string unnamed = tokens.authenticate(std::string("Bearer ") + kDrone, "GetStats");
  EXPECT_EQ(unnamed.rfind("unnamed ", 0), 0u) << unnamed;
  EXPECT_EQ(unnamed.size(), 8u + 12u);
  EXPECT_EQ(unnamed.find(kDrone), std::string::npos) << "the name tells nothing of the token";
  EXPECT_EQ(tokens.authenticate(std::string("Bearer ") + kDrone + "x", "GetStats"), "drone #2");
}

TEST(AccessTokens, ATokenWithoutANameKeepsItsClientWhereverItsLineMoves) {
  // Revoking the first token must not hand its sessions to the next one.
  const std::string first = std::string(kGroundStation) + "\n" + kDrone + "\n";
  const std::string revoked = std::string("# revoked\n") + kDrone + "\n";
  const auto before = AccessTokens::parse(first, "tokens");
  const auto after = AccessTokens::parse(revoked, "tokens");
  const std::string drone = std::string("Bearer ") + kDrone;
  EXPECT_EQ(before.authenticate(drone, "GetStats"), after.authenticate(drone, "GetStats"));
  EXPECT_NE(before.authenticate(drone, "GetStats"),
            before.authenticate(std::string("Bearer ") + kGroundStation, "GetStats"));
  // Nor may a named line take an unnamed token's client.
  EXPECT_EQ(parse_error(std::string(kDrone) + " unnamed 0123456789ab\n"),
            "tokens:1: names that start with 'unnamed ' are those of tokens without a name");
}

TEST(AccessTokens, RefusesWeakRepeatedOrMissingTokensNamingTheLine) {
  EXPECT_EQ(parse_error("short-token\n"),
            "tokens:1: a token must be at least 16 printable ASCII characters without spaces");
  EXPECT_EQ(parse_error("# x\n0123456789abcdef\xc3\xa9\n").substr(0, 9), "tokens:2:");
  EXPECT_EQ(parse_error(std::string(kDrone) + " a\n" + kDrone + " b\n"),
            "tokens:2: the token of 'a' again");
  // An empty file would otherwise let every call in.
  EXPECT_EQ(parse_error("# all revoked\n"),
            "tokens: no tokens (without tokens_file every call is let in)");
  EXPECT_THROW(AccessTokens::load("/nonexistent/tokens"), std::runtime_error);
}

TEST(AccessTokens, LetsInOnlyBearersOfATokenItHolds) {
  const auto tokens = AccessTokens::parse(std::string(kDrone) + " drone\n", "tokens");
  EXPECT_TRUE(outcome(tokens, std::string("Bearer ") + kDrone).ok());
  // The scheme's name in any case (RFC 7235), the token exactly.
  EXPECT_TRUE(outcome(tokens, std::string("BEARER ") + kDrone).ok());
  const auto refused = [&](std::optional<std::string_view> authorization) {
    const grpc::Status status = outcome(tokens, authorization);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << status.error_message();
    return status.error_message();
  };
  EXPECT_EQ(refused(std::nullopt),
            "GetStats: metadata authorization: missing; send 'Bearer TOKEN' (ipp --token-file)");
  EXPECT_EQ(refused(kDrone), "GetStats: metadata authorization: not 'Bearer TOKEN'");
  EXPECT_EQ(refused(std::string("Bearer ") + kGroundStation),
            "GetStats: metadata authorization: token not accepted");
  // A prefix or an extension of a token is another token.
  EXPECT_EQ(refused(std::string("Bearer ") + std::string(kDrone).substr(1)),
            "GetStats: metadata authorization: token not accepted");
  EXPECT_EQ(refused(std::string("Bearer ") + kDrone + "x"),
            "GetStats: metadata authorization: token not accepted");
}

TEST(AccessTokens, WithoutTokensEveryCallIsLetIn) {
  const AccessTokens none;
  EXPECT_FALSE(none.required());
  EXPECT_TRUE(outcome(none, std::nullopt).ok());
  EXPECT_TRUE(outcome(none, "Bearer anything").ok());
}

}  // namespace
}  // namespace ipp::service
