#include "tls_pair.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <array>
#include <memory>
#include <new>

#include "server_config.h"
#include "text_file.h"

namespace ipp::service {
namespace {

std::string read_pem(const std::string& path, const std::string& key, const std::string& kind) {
  const auto text = read_text_file(path);
  if (!text) fail_setting(key, "cannot read " + path);
  if (text->find("-----BEGIN ") == std::string::npos ||
      text->find(kind + "-----") == std::string::npos) {
    fail_setting(key, path + " holds no PEM " + kind);
  }
  return *text;
}

template <typename T, void (*Free)(T*)>
struct OpenSslDeleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, OpenSslDeleter<BIO, BIO_free_all>>;
using Certificate = std::unique_ptr<X509, OpenSslDeleter<X509, X509_free>>;
using PrivateKey = std::unique_ptr<EVP_PKEY, OpenSslDeleter<EVP_PKEY, EVP_PKEY_free>>;

Bio memory_of(const std::string& text) {
  Bio bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!bio) throw std::bad_alloc();
  return bio;
}

// OpenSSL's reason for the failure, as ": reason" (empty if none): the
// first error queued, the cause, rather than the last, often a generic one.
std::string openssl_reason() {
  const unsigned long code = ERR_peek_error();
  ERR_clear_error();
  if (code == 0) return {};
  std::array<char, 256> text{};
  ERR_error_string_n(code, text.data(), text.size());
  return std::string(": ") + text.data();
}

std::string text_of(const ASN1_TIME* time) {
  const Bio out(BIO_new(BIO_s_mem()));
  if (!out || ASN1_TIME_print(out.get(), time) != 1) return "(unreadable time)";
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

// Refuses a passphrase: OpenSSL would otherwise ask for one on the
// terminal, and gRPC cannot use an encrypted key anyway.
int no_passphrase(char*, int, int, void*) {
  return 0;
}

}  // namespace

std::string check_tls_pair(const std::string& cert_file, const std::string& key_file) {
  const std::string cert_pem = read_pem(cert_file, "tls.cert_file", "CERTIFICATE");
  const std::string key_pem = read_pem(key_file, "tls.key_file", "PRIVATE KEY");
  ERR_clear_error();
  const Certificate certificate(
      PEM_read_bio_X509(memory_of(cert_pem).get(), nullptr, no_passphrase, nullptr));
  if (!certificate) {
    fail_setting("tls.cert_file", cert_file + " holds no certificate" + openssl_reason());
  }
  const PrivateKey key(
      PEM_read_bio_PrivateKey(memory_of(key_pem).get(), nullptr, no_passphrase, nullptr));
  if (!key) {
    fail_setting("tls.key_file",
                 key_file + " holds no private key without a passphrase" + openssl_reason());
  }
  if (X509_check_private_key(certificate.get(), key.get()) != 1) {
    ERR_clear_error();
    fail_setting("tls.key_file", key_file + " is not the key of tls.cert_file " + cert_file);
  }
  const ASN1_TIME* not_after = X509_get0_notAfter(certificate.get());
  const ASN1_TIME* not_before = X509_get0_notBefore(certificate.get());
  // 0: a time OpenSSL cannot compare, which no handshake would accept.
  const int after_end = X509_cmp_current_time(not_after);
  const int before_start = X509_cmp_current_time(not_before);
  if (after_end == 0 || before_start == 0) {
    fail_setting("tls.cert_file", cert_file + " has an unreadable validity period");
  }
  if (after_end < 0) fail_setting("tls.cert_file", cert_file + " expired on " + text_of(not_after));
  if (before_start > 0) {
    fail_setting("tls.cert_file", cert_file + " is not valid before " + text_of(not_before));
  }
  return text_of(not_after);
}

int check_client_authorities(const std::string& ca_file) {
  const std::string pem = read_pem(ca_file, "tls.client_ca_file", "CERTIFICATE");
  const Bio bio = memory_of(pem);
  int count = 0;
  ERR_clear_error();
  while (true) {
    const Certificate certificate(PEM_read_bio_X509(bio.get(), nullptr, no_passphrase, nullptr));
    if (!certificate) break;
    ++count;
  }
  // The loop ends at the end of the file (no PEM start line left) or at a
  // certificate that does not parse.
  const unsigned long error = ERR_peek_last_error();
  const bool at_end =
      ERR_GET_LIB(error) == ERR_LIB_PEM && ERR_GET_REASON(error) == PEM_R_NO_START_LINE;
  if (count == 0 || (error != 0 && !at_end)) {
    fail_setting("tls.client_ca_file",
                 ca_file + " holds a certificate that does not parse" + openssl_reason());
  }
  ERR_clear_error();
  return count;
}

}  // namespace ipp::service
