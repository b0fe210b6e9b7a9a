// ipp-server with TLS and bearer tokens (its tls and auth settings), reached
// by the ipp CLI with --tls-ca and --token-file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <thread>

#include "integration/child_process.h"
#include "integration/loopback_server.h"
#include "integration/sensor_frames.h"
#include "integration/server_process.h"
#include "service/text_file.h"
#include "support/temp_file.h"

namespace ipp::testing {
namespace {

using namespace std::chrono_literals;

constexpr const char* kToken = "a-token-for-the-test-fleet-0001";

std::string text_of(const std::string& file) {
  return service::read_text_file(file).value_or("");
}

// A certificate for 127.0.0.1, signed by itself so that the client can
// trust it as its authority, the tokens the server accepts, the token the
// client sends, and a server that needs TLS and a token.
class SecuredServer : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_);
    make_certificate("key.pem", "cert.pem");
    std::ofstream(path("tokens")) << "# the test fleet\n" << kToken << " test fleet\n";
    std::ofstream(path("client_token")) << kToken << "\n";
    server_ = std::make_unique<ServerProcess>(settings(path("tokens"), path("key.pem")));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void make_certificate(const std::string& key, const std::string& cert) const {
    const auto made = run_command(
        {"/usr/bin/openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt",
         "ec_paramgen_curve:prime256v1", "-nodes", "-days", "2", "-subj", "/CN=ipp-test", "-addext",
         "subjectAltName=IP:127.0.0.1,DNS:planner.test", "-keyout", path(key), "-out", path(cert)});
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  // The server reads its certificate and key again every second.
  // With `client_ca`, clients need a certificate it signed.
  std::string settings(const std::string& tokens, const std::string& key,
                       const std::string& cert = "cert.pem",
                       const std::string& client_ca = "") const {
    return "drain_period_s: 0\nauth: {tokens_file: " + tokens +
           "}\ntls: {cert_file: " + path(cert) + ", key_file: " + key +
           (client_ca.empty() ? "" : ", client_ca_file: " + client_ca) +
           ", reload_interval_s: 1}\n";
  }
  // ipp-server --check-config on the settings with these tokens, key and
  // certificate.
  CommandResult check_config(const std::string& tokens, const std::string& key,
                             const std::string& cert = "cert.pem") const {
    std::ofstream(path("checked.yaml")) << settings(tokens, key, cert);
    return run_command({kServer, "--check-config", "--config", path("checked.yaml")});
  }
  // Replaces `to` by a copy of `from` at once, as a renewal should.
  void install_copy(const std::string& from, const std::string& to) const {
    std::filesystem::copy_file(path(from), path(to + ".new"));
    std::filesystem::rename(path(to + ".new"), path(to));
  }
  // The CLI against the server, trusting its certificate.
  CommandResult cli(std::vector<std::string> args, std::chrono::seconds timeout = 30s) const {
    args.insert(args.begin(), {kCli, "--server", server_->address(), "--tls-ca", path("cert.pem")});
    return run_command(args, timeout);
  }

  const std::filesystem::path dir_ =
      std::filesystem::path(::testing::TempDir()) / ("ipp_secured_" + std::to_string(getpid()));
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(SecuredServer, TheCliWithTheAuthorityAndTheTokenIsServed) {
  const auto listed = cli({"--token-file", path("client_token"), "session", "list"});
  EXPECT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(listed.out.find("no sessions"), std::string::npos) << listed.out;
  const auto created = cli({"--token-file", path("client_token"), "session", "create", "--vehicle",
                            "mav-1", "--bounds", "-5,-5,0,5,5,3"});
  EXPECT_EQ(created.exit_code, 0) << created.err;
  EXPECT_NE(created.out.find("vehicle  mav-1 (client test fleet)"), std::string::npos)
      << created.out;
  // Health needs no token: probes and load balancers send none.
  const auto health = cli({"health"});
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_NE(health.out.find("SERVING"), std::string::npos);
}

TEST_F(SecuredServer, CallsWithoutAnAcceptedTokenAreUnauthenticated) {
  const auto without = cli({"session", "list"});
  EXPECT_EQ(without.exit_code, 1);
  EXPECT_NE(without.err.find("ListSessions failed (UNAUTHENTICATED): ListSessions: metadata "
                             "authorization: missing"),
            std::string::npos)
      << without.err;
  std::ofstream(path("other_token")) << "# revoked\n  another-token-of-16-chars \n";
  const auto wrong = cli({"--token-file", path("other_token"), "session", "create", "--vehicle",
                          "intruder", "--bounds", "-5,-5,0,5,5,3"});
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("token not accepted"), std::string::npos) << wrong.err;
  EXPECT_NE(cli({"--token-file", path("client_token"), "session", "list"}).out.find("no sessions"),
            std::string::npos);
}

TEST_F(SecuredServer, SighupReloadsTheTokensAndKeepsThemWhenTheFileIsBad) {
  const auto list_with = [&](const std::string& token) {
    std::ofstream(path("sent_token")) << token << "\n";
    return cli({"--token-file", path("sent_token"), "session", "list"});
  };
  const auto replace_tokens = [&](const std::string& text) {
    // Written aside and renamed, as an operator should, so that the server
    // never reads half a file.
    std::ofstream(path("tokens.new")) << text;
    std::filesystem::rename(path("tokens.new"), path("tokens"));
    server_->process().send_signal(SIGHUP);
  };
  constexpr const char* kRenewed = "the-renewed-token-of-the-fleet-02";
  replace_tokens(std::string(kRenewed) + " test fleet\n");
  ASSERT_TRUE(server_->process().wait_for_stderr_line("tokens reloaded", 10s));
  const auto revoked = list_with(kToken);
  EXPECT_EQ(revoked.exit_code, 1);
  EXPECT_NE(revoked.err.find("token not accepted"), std::string::npos) << revoked.err;
  EXPECT_EQ(list_with(kRenewed).exit_code, 0);

  replace_tokens("too-short\n");
  const auto refused = server_->process().wait_for_stderr_line("not reloaded", 10s);
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("the tokens in use stay"), std::string::npos) << *refused;
  const auto kept = list_with(kRenewed);
  EXPECT_EQ(kept.exit_code, 0) << kept.err;
  // The server still stops on SIGTERM, after the SIGHUPs.
  server_->process().send_signal(SIGTERM);
  EXPECT_EQ(server_->process().wait_for_exit(10s), 0);
}

TEST_F(SecuredServer, ARenewedCertificateIsServedWithoutARestart) {
  const auto health_trusting = [&](const std::string& authority) {
    return run_command({kCli, "--server", server_->address(), "--tls-ca", path(authority),
                        "--timeout-s", "3", "health"});
  };
  // Whether health trusting `authority` comes to succeed (or fail) within
  // 10 s: gRPC reads the files every second.
  const auto within_10s = [&](const std::string& authority, bool served) {
    for (int attempt = 0; attempt < 40; ++attempt) {
      if ((health_trusting(authority).exit_code == 0) == served) return true;
      std::this_thread::sleep_for(250ms);
    }
    return false;
  };
  std::filesystem::copy_file(path("cert.pem"), path("first_cert.pem"));
  std::filesystem::copy_file(path("key.pem"), path("first_key.pem"));
  make_certificate("renewed_key.pem", "renewed_cert.pem");
  const auto created = cli({"--token-file", path("client_token"), "session", "create", "--vehicle",
                            "mav-1", "--bounds", "-5,-5,0,5,5,3"});
  ASSERT_EQ(created.exit_code, 0) << created.err;

  // One file after the other, so that gRPC may read the new key with the old
  // certificate in between, as it may when an operator renews by hand: the
  // pair it reads next is right.
  install_copy("renewed_key.pem", "key.pem");
  install_copy("renewed_cert.pem", "cert.pem");
  ASSERT_TRUE(within_10s("renewed_cert.pem", true));
  EXPECT_NE(health_trusting("first_cert.pem").exit_code, 0);
  // The sessions lived on.
  const auto listed =
      run_command({kCli, "--server", server_->address(), "--tls-ca", path("renewed_cert.pem"),
                   "--token-file", path("client_token"), "session", "list"});
  EXPECT_NE(listed.out.find("mav-1"), std::string::npos) << listed.out << listed.err;

  const auto renewal = server_->process().wait_for_stderr_line("or its key changed", 10s);
  ASSERT_TRUE(renewal);
  EXPECT_NE(renewal->find("valid until"), std::string::npos) << *renewal;

  // A key that is not the certificate's: said plainly, handshakes fail, and
  // the renewed pair is served again once the files are right.
  install_copy("first_key.pem", "key.pem");
  const auto complaint = server_->process().wait_for_stderr_line("is not the key", 10s);
  ASSERT_TRUE(complaint);
  EXPECT_NE(complaint->find("tls.key_file: " + path("key.pem")), std::string::npos) << *complaint;
  EXPECT_TRUE(within_10s("renewed_cert.pem", false));
  install_copy("renewed_key.pem", "key.pem");
  ASSERT_TRUE(within_10s("renewed_cert.pem", true));
}

TEST_F(SecuredServer, AMissingKeyLeavesThePairInUseServed) {
  std::filesystem::rename(path("key.pem"), path("moved_key.pem"));
  const auto complaint = server_->process().wait_for_stderr_line("cannot read", 10s);
  ASSERT_TRUE(complaint);
  EXPECT_NE(complaint->find(path("key.pem") + "; the pair in use stays"), std::string::npos)
      << *complaint;
  // Past gRPC's next reads of the files, new handshakes still succeed.
  std::this_thread::sleep_for(2500ms);
  const auto served = cli({"--timeout-s", "3", "health"});
  EXPECT_EQ(served.exit_code, 0) << served.err;
  std::filesystem::rename(path("moved_key.pem"), path("key.pem"));
  EXPECT_TRUE(server_->process().wait_for_stderr_line("readable again, unchanged", 10s));
}

TEST_F(SecuredServer, TheServerNameIsTheOneTheCertificateMustCarry) {
  const auto named = cli({"--tls-server-name", "planner.test", "health"});
  EXPECT_EQ(named.exit_code, 0) << named.err;
  // A name the certificate lacks, dialled as another it holds.
  const std::string port = server_->address().substr(server_->address().rfind(':'));
  const auto tunnelled =
      run_command({kCli, "--server", "localhost" + port, "--tls-ca", path("cert.pem"),
                   "--tls-server-name", "planner.test", "--timeout-s", "3", "health"});
  EXPECT_EQ(tunnelled.exit_code, 0) << tunnelled.err;
  const auto unnamed = run_command({kCli, "--server", "localhost" + port, "--tls-ca",
                                    path("cert.pem"), "--timeout-s", "3", "health"});
  EXPECT_EQ(unnamed.exit_code, 1);
  const auto misnamed = cli({"--tls-server-name", "elsewhere.test", "--timeout-s", "3", "health"});
  EXPECT_EQ(misnamed.exit_code, 1);
  EXPECT_NE(misnamed.err.find("UNAVAILABLE"), std::string::npos) << misnamed.err;
}

TEST(PlaintextToken, ATokenForAnotherMachineInPlaintextIsWarnedAbout) {
  const TempFile file("ipp_plaintext_token_" + std::to_string(getpid()));
  const std::string& token_file = file.path();
  std::ofstream(token_file) << kToken << "\n";
  // A documentation address (TEST-NET-1): nothing answers there.
  const auto remote = run_command({kCli, "--server", "192.0.2.1:50051", "--token-file", token_file,
                                   "--timeout-s", "1", "--reconnect-s", "0", "session", "list"});
  EXPECT_EQ(remote.exit_code, 1);
  EXPECT_NE(remote.err.find("warning: the token goes to 192.0.2.1:50051 in plaintext"),
            std::string::npos)
      << remote.err;
  const auto encrypted =
      run_command({kCli, "--server", "192.0.2.1:50051", "--tls", "--token-file", token_file,
                   "--timeout-s", "1", "--reconnect-s", "0", "session", "list"});
  EXPECT_EQ(encrypted.err.find("warning: the token"), std::string::npos) << encrypted.err;
}

TEST_F(SecuredServer, APlaintextClientIsNotAnswered) {
  // Refused at every attempt, as UNAVAILABLE: --reconnect-s 0 spares the
  // test the window of attempts.
  const auto plaintext =
      run_command({kCli, "--server", server_->address(), "--token-file", path("client_token"),
                   "--timeout-s", "3", "--reconnect-s", "0", "session", "list"});
  EXPECT_EQ(plaintext.exit_code, 1);
  EXPECT_NE(plaintext.err.find("UNAVAILABLE"), std::string::npos) << plaintext.err;
  // On loopback, plaintext stays on the machine: no warning.
  EXPECT_EQ(plaintext.err.find("warning: the token"), std::string::npos) << plaintext.err;
}

TEST_F(SecuredServer, WithClientAuthoritiesOnlyClientsWithACertificateTheySignedAreServed) {
  make_certificate("client_key.pem", "client_cert.pem");
  make_certificate("stranger_key.pem", "stranger_cert.pem");
  const std::string with_authority =
      settings(path("tokens"), path("key.pem"), "cert.pem", path("client_cert.pem"));
  const ServerProcess mutual(with_authority);
  const auto cli_as = [&](std::vector<std::string> identity, std::vector<std::string> command) {
    std::vector<std::string> args = {
        kCli,           "--server",           mutual.address(), "--tls-ca", path("cert.pem"),
        "--token-file", path("client_token"), "--reconnect-s",  "0"};
    args.insert(args.end(), identity.begin(), identity.end());
    args.insert(args.end(), command.begin(), command.end());
    return run_command(args, 180s);
  };
  const auto list_as = [&](std::vector<std::string> identity) {
    return cli_as(std::move(identity), {"session", "list"});
  };
  const auto trusted =
      list_as({"--tls-cert", path("client_cert.pem"), "--tls-key", path("client_key.pem")});
  EXPECT_EQ(trusted.exit_code, 0) << trusted.err;
  EXPECT_NE(trusted.out.find("no sessions"), std::string::npos) << trusted.out;
  const auto anonymous = list_as({});
  EXPECT_EQ(anonymous.exit_code, 1);
  EXPECT_NE(anonymous.err.find("UNAVAILABLE"), std::string::npos) << anonymous.err;
  const auto stranger =
      list_as({"--tls-cert", path("stranger_cert.pem"), "--tls-key", path("stranger_key.pem")});
  EXPECT_EQ(stranger.exit_code, 1);
  EXPECT_NE(stranger.err.find("UNAVAILABLE"), std::string::npos) << stranger.err;
  // A series passes the certificate on to its runs.
  const auto series =
      cli_as({"--tls-cert", path("client_cert.pem"), "--tls-key", path("client_key.pem")},
             {"mission", "series", std::string(IPP_SOURCE_DIR) + "/missions/maze-exploration.yaml",
              "--seeds", "1", "--duration-s", "3", "--out", path("mutual_series")});
  EXPECT_EQ(series.exit_code, 0) << series.out << series.err;
  EXPECT_TRUE(std::filesystem::exists(path("mutual_series/exploration/seed-1/summary.json")))
      << text_of(path("mutual_series/exploration/seed-1/mission.log"));
  // A certificate without its key is a usage error, before any call.
  const auto half = list_as({"--tls-cert", path("client_cert.pem")});
  EXPECT_NE(half.exit_code, 0);
  EXPECT_NE(half.err.find("--tls-key"), std::string::npos) << half.err;

  std::ofstream(path("mutual.yaml")) << with_authority;
  const auto checked = run_command({kServer, "--check-config", "--config", path("mutual.yaml")});
  EXPECT_EQ(checked.exit_code, 0) << checked.err;
  EXPECT_NE(checked.out.find("client certificates required, signed by one of 1 authorities"),
            std::string::npos)
      << checked.out;
  std::ofstream(path("no_authority.yaml"))
      << settings(path("tokens"), path("key.pem"), "cert.pem", path("client_key.pem"));
  const auto refused =
      run_command({kServer, "--check-config", "--config", path("no_authority.yaml")});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("tls.client_ca_file: " + path("client_key.pem") +
                             " holds no PEM CERTIFICATE"),
            std::string::npos)
      << refused.err;
}

TEST_F(SecuredServer, WithClientCertificatesAndNoTokensEachCertificateNamesItsClient) {
  // An authority that signs two clients' certificates.
  const auto openssl = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "/usr/bin/openssl");
    const auto done = run_command(args);
    EXPECT_EQ(done.exit_code, 0) << done.err;
  };
  const std::vector<std::string> ec_key = {"-newkey", "ec", "-pkeyopt",
                                           "ec_paramgen_curve:prime256v1", "-nodes"};
  const auto with_key = [&](std::vector<std::string> args) {
    args.insert(args.begin() + 1, ec_key.begin(), ec_key.end());
    return args;
  };
  openssl(with_key({"req", "-x509", "-days", "2", "-subj", "/CN=ipp-test-clients", "-addext",
                    "basicConstraints=critical,CA:true", "-keyout", path("ca_key.pem"), "-out",
                    path("ca.pem")}));
  int serial = 1;
  for (const std::string subject : {"/CN=fleet-a", "/CN=fleet-b", "/O=ground station"}) {
    const std::string name = "client_" + std::to_string(serial);
    openssl(with_key({"req", "-subj", subject, "-keyout", path(name + "_key.pem"), "-out",
                      path(name + ".csr")}));
    openssl({"x509", "-req", "-in", path(name + ".csr"), "-CA", path("ca.pem"), "-CAkey",
             path("ca_key.pem"), "-set_serial", std::to_string(serial++), "-days", "2", "-out",
             path(name + "_cert.pem")});
  }
  const std::string untokened = "drain_period_s: 0\ntls: {cert_file: " + path("cert.pem") +
                                ", key_file: " + path("key.pem") +
                                ", client_ca_file: " + path("ca.pem") + "}\n";
  const ServerProcess mutual(untokened);
  const auto as = [&](int client, std::vector<std::string> command) {
    const std::string name = "client_" + std::to_string(client);
    std::vector<std::string> args = {kCli,
                                     "--server",
                                     mutual.address(),
                                     "--tls-ca",
                                     path("cert.pem"),
                                     "--tls-cert",
                                     path(name + "_cert.pem"),
                                     "--tls-key",
                                     path(name + "_key.pem"),
                                     "--reconnect-s",
                                     "0"};
    args.insert(args.end(), command.begin(), command.end());
    return run_command(args);
  };
  const std::vector<std::string> create = {"session", "create",   "--vehicle",
                                           "mav-1",   "--bounds", "-5,-5,0,5,5,3"};
  const auto first = as(1, create);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("vehicle  mav-1 (client fleet-a)"), std::string::npos) << first.out;
  const std::string id = first.out.substr(9, first.out.find('\n') - 9);

  // Another certificate is another client: it sees and reaches none of the
  // first one's sessions, and has a vehicle of the same name of its own.
  const auto listed = as(2, {"session", "list"});
  EXPECT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(listed.out.find("no sessions"), std::string::npos) << listed.out;
  const auto taken = as(2, {"session", "delete", id});
  EXPECT_EQ(taken.exit_code, 1);
  EXPECT_NE(taken.err.find(id + " belongs to another client"), std::string::npos) << taken.err;
  const auto second = as(2, create);
  EXPECT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("vehicle  mav-1 (client fleet-b)"), std::string::npos) << second.out;
  // Without a common name, the whole subject names the client.
  const auto third = as(3, create);
  EXPECT_EQ(third.exit_code, 0) << third.err;
  EXPECT_NE(third.out.find("(client O=ground station)"), std::string::npos) << third.out;
  EXPECT_EQ(as(1, {"session", "delete", id}).exit_code, 0);

  std::ofstream(path("untokened.yaml")) << untokened;
  const auto checked = run_command({kServer, "--check-config", "--config", path("untokened.yaml")});
  EXPECT_NE(checked.out.find("no tokens required: clients named by their certificates"),
            std::string::npos)
      << checked.out;
}

TEST_F(SecuredServer, AMissionFliesOverTlsWithItsToken) {
  const auto flown = cli({"--token-file", path("client_token"), "mission", "run",
                          std::string(IPP_SOURCE_DIR) + "/missions/maze-exploration.yaml",
                          "--duration-s", "3", "--out", path("mission"), "--quiet"},
                         120s);
  EXPECT_EQ(flown.exit_code, 0) << flown.err;
  EXPECT_TRUE(std::filesystem::exists(path("mission/summary.json")));
  EXPECT_TRUE(std::filesystem::exists(path("mission/mesh.ply")));
}

TEST_F(SecuredServer, ASeriesPassesTheCredentialsOnToEachRun) {
  // Dialled by a name its certificate lacks: each run is served only with the
  // authority, the name it must check and the token of the series.
  const std::string port = server_->address().substr(server_->address().rfind(':'));
  const auto series = run_command(
      {kCli, "--server", "localhost" + port, "--tls-ca", path("cert.pem"), "--tls-server-name",
       "planner.test", "--token-file", path("client_token"), "mission", "series",
       std::string(IPP_SOURCE_DIR) + "/missions/maze-exploration.yaml", "--seeds", "1",
       "--duration-s", "3", "--out", path("series")},
      180s);
  EXPECT_EQ(series.exit_code, 0) << series.out << series.err;
  const std::string run = path("series/exploration/seed-1");
  EXPECT_TRUE(std::filesystem::exists(run + "/summary.json")) << text_of(run + "/mission.log");
}

TEST_F(SecuredServer, ASeriesWhoseRunsFailEndsInErrorNamingTheirLogs) {
  const auto series =
      cli({"mission", "series", std::string(IPP_SOURCE_DIR) + "/missions/maze-exploration.yaml",
           "--seeds", "2", "--duration-s", "3", "--out", path("tokenless")},
          180s);
  EXPECT_EQ(series.exit_code, 1);
  EXPECT_NE(
      series.err.find("2 of 2 runs failed (see " + path("tokenless/exploration/seed-1") +
                      "/mission.log, " + path("tokenless/exploration/seed-2") +
                      "/mission.log); the tables in " + path("tokenless") + " leave them out"),
      std::string::npos)
      << series.err;
  EXPECT_NE(series.out.find("| exploration | 0 | 0 | 2 |"), std::string::npos) << series.out;
  const std::string log = text_of(path("tokenless/exploration/seed-1/mission.log"));
  EXPECT_NE(log.find("UNAUTHENTICATED"), std::string::npos) << log;
  EXPECT_TRUE(std::filesystem::exists(path("tokenless/series.csv")));
}

TEST_F(SecuredServer, CheckConfigReadsTheTokensAndTheCertificate) {
  const auto valid = check_config(path("tokens"), path("key.pem"));
  EXPECT_EQ(valid.exit_code, 0) << valid.err;
  EXPECT_TRUE(std::regex_search(
      valid.out, std::regex(R"(TLS \(certificate valid until \w+ +\d+ [\d:]+ \d{4} GMT\), )"
                            "bearer tokens required")))
      << valid.out;

  std::ofstream(path("weak_tokens")) << "short\n";
  make_certificate("other_key.pem", "other_cert.pem");
  // Certificates valid for a day in 2020 and in 2099, signed by themselves.
  std::ofstream(path("ca.cnf"))
      << "[ca]\ndefault_ca = test\n[test]\ndatabase = " << path("index.txt")
      << "\nnew_certs_dir = " << dir_.string() << "\nserial = " << path("serial")
      << "\ndefault_md = sha256\nunique_subject = no\npolicy = any\n[any]\n"
         "commonName = supplied\n";
  std::ofstream(path("index.txt"));
  std::ofstream(path("serial")) << "01\n";
  ASSERT_EQ(run_command({"/usr/bin/openssl", "req", "-new", "-newkey", "ec", "-pkeyopt",
                         "ec_paramgen_curve:prime256v1", "-nodes", "-subj", "/CN=ipp-test",
                         "-keyout", path("expired_key.pem"), "-out", path("expired.csr")})
                .exit_code,
            0);
  const auto sign_for = [&](const std::string& from, const std::string& to,
                            const std::string& out) {
    return run_command({"/usr/bin/openssl", "ca", "-batch", "-config", path("ca.cnf"), "-selfsign",
                        "-keyfile", path("expired_key.pem"), "-in", path("expired.csr"),
                        "-startdate", from, "-enddate", to, "-out", path(out)})
        .exit_code;
  };
  ASSERT_EQ(sign_for("20200101000000Z", "20200102000000Z", "expired.pem"), 0);
  ASSERT_EQ(sign_for("20990101000000Z", "20990102000000Z", "future.pem"), 0);
  ASSERT_EQ(run_command({"/usr/bin/openssl", "pkey", "-in", path("key.pem"), "-aes256", "-passout",
                         "pass:secret", "-out", path("encrypted_key.pem")})
                .exit_code,
            0);
  const std::pair<CommandResult, std::string> refused[] = {
      {check_config(path("weak_tokens"), path("key.pem")),
       "auth.tokens_file: " + path("weak_tokens") + ":1: a token must be"},
      {check_config(path("tokens"), path("cert.pem")),
       "tls.key_file: " + path("cert.pem") + " holds no PEM PRIVATE KEY"},
      {check_config(path("tokens"), path("other_key.pem")),
       "tls.key_file: " + path("other_key.pem") + " is not the key of tls.cert_file " +
           path("cert.pem")},
      {check_config(path("tokens"), path("expired_key.pem"), "expired.pem"),
       "tls.cert_file: " + path("expired.pem") + " expired on Jan  2 00:00:00 2020 GMT"},
      {check_config(path("tokens"), path("expired_key.pem"), "future.pem"),
       "tls.cert_file: " + path("future.pem") + " is not valid before Jan  1 00:00:00 2099 GMT"},
      {check_config(path("tokens"), path("missing_key.pem")),
       "tls.key_file: cannot read " + path("missing_key.pem")},
      // gRPC cannot use a key with a passphrase.
      {check_config(path("tokens"), path("encrypted_key.pem")),
       "tls.key_file: " + path("encrypted_key.pem") + " holds no private key without a passphrase"},
  };
  for (const auto& [result, message] : refused) {
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
}

TEST_F(SecuredServer, IppTokenIsSentWhenNoTokenFileIsGiven) {
  const auto from_environment = [&](const std::string& token, std::vector<std::string> args) {
    args.insert(args.begin(), {"/usr/bin/env", "IPP_TOKEN=" + token, kCli, "--server",
                               server_->address(), "--tls-ca", path("cert.pem")});
    return run_command(args);
  };
  EXPECT_EQ(from_environment(kToken, {"session", "list"}).exit_code, 0);
  // The file wins over the environment.
  EXPECT_EQ(from_environment("not-the-token-at-all",
                             {"--token-file", path("client_token"), "session", "list"})
                .exit_code,
            0);
  const auto unsendable = from_environment("two words", {"session", "list"});
  EXPECT_EQ(unsendable.exit_code, 1);
  EXPECT_NE(unsendable.err.find("IPP_TOKEN: a token is one word of printable ASCII"),
            std::string::npos)
      << unsendable.err;
  EXPECT_EQ(unsendable.err.find("two words"), std::string::npos) << "the token was printed";
}

TEST_F(SecuredServer, ALocalMissionSaysItLeavesTheLinkOptionsOut) {
  // --timeout-s is for the local server's calls too.
  const auto flown = run_command(
      {kCli, "--tls-ca", path("cert.pem"), "--token-file", path("client_token"), "--timeout-s",
       "30", "mission", "run", std::string(IPP_SOURCE_DIR) + "/missions/maze-exploration.yaml",
       "--duration-s", "1", "--out", path("local"), "--quiet", "--reconnect-s", "5"},
      120s);
  EXPECT_EQ(flown.exit_code, 0) << flown.err;
  const std::string warning =
      "warning: --reconnect-s, --tls-ca, --token-file are for the link to --server; this "
      "mission starts its own local server, plaintext and without tokens, and leaves them out\n";
  const std::size_t at = flown.err.find(warning);
  EXPECT_NE(at, std::string::npos) << flown.err;
  EXPECT_EQ(flown.err.find("warning", at + warning.size()), std::string::npos)
      << "one warning: " << flown.err;
  EXPECT_EQ(flown.err.find("unused"), std::string::npos) << flown.err;
}

using Stub = ipp::v1::PlannerService::Stub;

// A unary RPC called without metadata and with an empty request.
template <typename Request, typename Response>
grpc::Status call_with_empty_request(Stub& stub,
                                     grpc::Status (Stub::*rpc)(grpc::ClientContext*, const Request&,
                                                               Response*)) {
  grpc::ClientContext context;
  Response response;
  return (stub.*rpc)(&context, Request{}, &response);
}

// The RPCs of the contract, read from it.
std::set<std::string> declared_rpcs() {
  std::ifstream contract(std::string(IPP_SOURCE_DIR) + "/proto/ipp/v1/planner_service.proto");
  std::set<std::string> declared;
  const std::regex rpc_line(R"(^\s*rpc (\w+)\()");
  for (std::string line; std::getline(contract, line);) {
    std::smatch match;
    if (std::regex_search(line, match, rpc_line)) declared.insert(match[1]);
  }
  return declared;
}

// Every RPC of the service, called without a token, is refused before it
// looks at its request; a new RPC must join this list.
// An in-process server (plaintext) with the tokens of two clients, one of
// which has two (an old one and its replacement).
class TokensRequired : public ::testing::Test {
 protected:
  static constexpr const char* kAlpha = "alpha-token-0000000001";
  static constexpr const char* kAlphaRenewed = "alpha-token-0000000002";
  static constexpr const char* kBeta = "beta-token-00000000001";

  service::ServerConfig config() const {
    std::ofstream(tokens_.path()) << kAlpha << " alpha\n"
                                  << kAlphaRenewed << " alpha\n"
                                  << kBeta << " beta\n";
    service::ServerConfig config;
    config.tokens_file = tokens_.path();
    return config;
  }
  static std::unique_ptr<grpc::ClientContext> as(const char* token) {
    auto context = std::make_unique<grpc::ClientContext>();
    context->AddMetadata("authorization", std::string("Bearer ") + token);
    return context;
  }

  const TempFile tokens_{"ipp_tokens_" + std::to_string(getpid())};
  LoopbackServer loopback{config()};
  Stub& stub = *loopback.stub;
};

TEST_F(TokensRequired, EveryPlannerServiceCallWithoutATokenIsUnauthenticated) {
  const auto streamed = [&](const auto& open) {
    grpc::ClientContext context;
    return open(context)->Finish();
  };
  const std::vector<std::pair<std::string, grpc::Status>> calls = {
      {"CreateSession", call_with_empty_request(stub, &Stub::CreateSession)},
      {"GetSession", call_with_empty_request(stub, &Stub::GetSession)},
      {"ListSessions", call_with_empty_request(stub, &Stub::ListSessions)},
      {"DeleteSession", call_with_empty_request(stub, &Stub::DeleteSession)},
      {"IntegrateFrame", call_with_empty_request(stub, &Stub::IntegrateFrame)},
      {"StreamFrames", streamed([&](grpc::ClientContext& context) {
         auto stream = stub.StreamFrames(&context);
         stream->Write({});
         stream->WritesDone();
         return stream;
       })},
      {"NextTrajectory", call_with_empty_request(stub, &Stub::NextTrajectory)},
      {"GetTree", call_with_empty_request(stub, &Stub::GetTree)},
      {"QueryMap", call_with_empty_request(stub, &Stub::QueryMap)},
      {"GetMesh",
       streamed([&](grpc::ClientContext& context) { return stub.GetMesh(&context, {}); })},
      {"GetOccupancyMap",
       streamed([&](grpc::ClientContext& context) { return stub.GetOccupancyMap(&context, {}); })},
      {"GetStats", call_with_empty_request(stub, &Stub::GetStats)},
  };
  std::set<std::string> called;
  for (const auto& entry : calls) called.insert(entry.first);
  EXPECT_EQ(called, declared_rpcs());
  for (const auto& [rpc, status] : calls) {
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << rpc;
    EXPECT_EQ(status.error_message(), rpc +
                                          ": metadata authorization: missing; send 'Bearer "
                                          "TOKEN' (ipp --token-file)");
  }
  ipp::v1::ListSessionsResponse sessions;
  EXPECT_TRUE(stub.ListSessions(as(kBeta).get(), {}, &sessions).ok());
}

TEST_F(TokensRequired, AClientReachesOnlyTheSessionsItsTokensCreated) {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id("alpha-1");
  *request.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
  ipp::v1::Session created;
  ASSERT_TRUE(stub.CreateSession(as(kAlpha).get(), request, &created).ok());
  EXPECT_EQ(created.client(), "alpha");

  ipp::v1::GetSessionRequest get;
  get.set_session_id(created.session_id());
  ipp::v1::Session got;
  const grpc::Status foreign = stub.GetSession(as(kBeta).get(), get, &got);
  EXPECT_EQ(foreign.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(foreign.error_message(),
            "session_id: " + created.session_id() + " belongs to another client");
  ipp::v1::GetStatsRequest stats_request;
  stats_request.set_session_id(created.session_id());
  ipp::v1::SessionStats stats;
  EXPECT_EQ(stub.GetStats(as(kBeta).get(), stats_request, &stats).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  ipp::v1::DeleteSessionRequest remove;
  remove.set_session_id(created.session_id());
  ipp::v1::DeleteSessionResponse removed;
  EXPECT_EQ(stub.DeleteSession(as(kBeta).get(), remove, &removed).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  ipp::v1::ListSessionsResponse beta_sees;
  ASSERT_TRUE(stub.ListSessions(as(kBeta).get(), {}, &beta_sees).ok());
  EXPECT_EQ(beta_sees.sessions_size(), 0);
  // Nor does the vehicle's name: beta's own alpha-1 is another vehicle.
  ipp::v1::Session betas;
  ASSERT_TRUE(stub.CreateSession(as(kBeta).get(), request, &betas).ok());
  EXPECT_EQ(betas.client(), "beta");
  EXPECT_EQ(stub.CreateSession(as(kAlphaRenewed).get(), request, &got).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  // The same client under its renewed token: the session is there and its own.
  EXPECT_TRUE(stub.GetSession(as(kAlphaRenewed).get(), get, &got).ok());
  ipp::v1::ListSessionsResponse alpha_sees;
  ASSERT_TRUE(stub.ListSessions(as(kAlphaRenewed).get(), {}, &alpha_sees).ok());
  ASSERT_EQ(alpha_sees.sessions_size(), 1);
  EXPECT_EQ(alpha_sees.sessions(0).client(), "alpha");
  EXPECT_TRUE(stub.DeleteSession(as(kAlphaRenewed).get(), remove, &removed).ok());
}

// Every RPC that names a session, called by another client with that
// session's id, is refused before it reads or changes anything of it; a
// new RPC must join this list.
TEST_F(TokensRequired, EveryCallOnAnotherClientsSessionIsDeniedAndChangesNothing) {
  ipp::v1::CreateSessionRequest create;
  create.set_vehicle_id("alpha-1");
  *create.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
  ipp::v1::Session created;
  ASSERT_TRUE(stub.CreateSession(as(kAlpha).get(), create, &created).ok());
  const std::string id = created.session_id();
  const auto as_beta = [&](auto call) { return call(*as(kBeta)); };
  ipp::v1::SensorFrame frame;
  frame.set_session_id(id);
  frame.set_sequence_number(1);
  const std::vector<std::pair<std::string, grpc::Status>> calls = {
      {"GetSession", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::GetSessionRequest request;
         request.set_session_id(id);
         ipp::v1::Session response;
         return stub.GetSession(&context, request, &response);
       })},
      {"DeleteSession", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::DeleteSessionRequest request;
         request.set_session_id(id);
         ipp::v1::DeleteSessionResponse response;
         return stub.DeleteSession(&context, request, &response);
       })},
      {"IntegrateFrame", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::FrameAck ack;
         return stub.IntegrateFrame(&context, frame, &ack);
       })},
      // A frame refused on its own is acknowledged so, and the stream goes on.
      {"StreamFrames", as_beta([&](grpc::ClientContext& context) {
         auto stream = stub.StreamFrames(&context);
         ipp::v1::FrameAck ack;
         if (!stream->Write(frame) || !stream->Read(&ack)) return stream->Finish();
         stream->WritesDone();
         const grpc::Status ended = stream->Finish();
         EXPECT_TRUE(ended.ok()) << ended.error_message();
         EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_REJECTED);
         return grpc::Status(grpc::StatusCode::PERMISSION_DENIED, ack.message());
       })},
      {"NextTrajectory", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::NextTrajectoryRequest request;
         request.set_session_id(id);
         request.mutable_budget()->set_expansions(10);
         ipp::v1::NextTrajectoryResponse response;
         return stub.NextTrajectory(&context, request, &response);
       })},
      {"GetTree", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::GetTreeRequest request;
         request.set_session_id(id);
         ipp::v1::GetTreeResponse response;
         return stub.GetTree(&context, request, &response);
       })},
      {"QueryMap", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::QueryMapRequest request;
         request.set_session_id(id);
         request.add_points_m();
         ipp::v1::QueryMapResponse response;
         return stub.QueryMap(&context, request, &response);
       })},
      {"GetMesh", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::GetMeshRequest request;
         request.set_session_id(id);
         return stub.GetMesh(&context, request)->Finish();
       })},
      {"GetOccupancyMap", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::GetOccupancyMapRequest request;
         request.set_session_id(id);
         return stub.GetOccupancyMap(&context, request)->Finish();
       })},
      {"GetStats", as_beta([&](grpc::ClientContext& context) {
         ipp::v1::GetStatsRequest request;
         request.set_session_id(id);
         ipp::v1::SessionStats response;
         return stub.GetStats(&context, request, &response);
       })},
  };
  std::set<std::string> called;
  for (const auto& entry : calls) called.insert(entry.first);
  std::set<std::string> naming_a_session = declared_rpcs();
  naming_a_session.erase("CreateSession");
  naming_a_session.erase("ListSessions");
  EXPECT_EQ(called, naming_a_session);
  for (const auto& [rpc, status] : calls) {
    EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED) << rpc;
    EXPECT_NE(status.error_message().find("session_id: " + id + " belongs to another client"),
              std::string::npos)
        << rpc << ": " << status.error_message();
  }
  ipp::v1::GetStatsRequest stats_request;
  stats_request.set_session_id(id);
  ipp::v1::SessionStats stats;
  ASSERT_TRUE(stub.GetStats(as(kAlpha).get(), stats_request, &stats).ok()) << "still there";
  EXPECT_EQ(stats.frames_received(), 0u);
  EXPECT_EQ(stats.tree_size(), 0u);
}

TEST_F(TokensRequired, AClientsShareOfSessionsCountsAllItsTokensAndNoOtherClients) {
  service::ServerConfig shared = config();
  shared.limits.max_sessions = 4;
  shared.limits.max_sessions_per_client = 1;
  LoopbackServer server(shared);
  const auto create = [&](const char* token, const std::string& vehicle) {
    ipp::v1::CreateSessionRequest request;
    request.set_vehicle_id(vehicle);
    *request.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
    ipp::v1::Session created;
    return server.stub->CreateSession(as(token).get(), request, &created);
  };
  ASSERT_TRUE(create(kAlpha, "alpha-1").ok());
  const grpc::Status refused = create(kAlphaRenewed, "alpha-2");
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.error_message().find("client 'alpha' holds its share of 1 sessions "
                                         "(limits.max_sessions_per_client)"),
            std::string::npos)
      << refused.error_message();
  EXPECT_TRUE(create(kBeta, "beta-1").ok());
  ipp::v1::ListSessionsResponse alpha_sees;
  ASSERT_TRUE(server.stub->ListSessions(as(kAlpha).get(), {}, &alpha_sees).ok());
  EXPECT_EQ(alpha_sees.sessions_size(), 1);
}

TEST_F(TokensRequired, ReloadedTokensDecideTheNextCallsAndABadFileChangesNothing) {
  ipp::v1::ListSessionsResponse listed;
  std::ofstream(tokens_.path()) << kBeta << " beta\n";
  loopback.server->reload_tokens();
  EXPECT_EQ(stub.ListSessions(as(kAlpha).get(), {}, &listed).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(stub.ListSessions(as(kBeta).get(), {}, &listed).ok());
  // No tokens at all would let every call in: refused, beta's token stays.
  std::ofstream(tokens_.path()) << "# nobody\n";
  loopback.server->reload_tokens();
  EXPECT_TRUE(loopback.server->security().ends_with("bearer tokens required"));
  EXPECT_EQ(stub.ListSessions(as(kAlpha).get(), {}, &listed).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(stub.ListSessions(as(kBeta).get(), {}, &listed).ok());
}

}  // namespace
}  // namespace ipp::testing
