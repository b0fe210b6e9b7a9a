#include "link_cutter.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <stdexcept>

namespace ipp::testing {
namespace {

sockaddr_in loopback(int port) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return address;
}

// Closes with a reset rather than an orderly shutdown, as a dropped link
// looks to both ends.
void reset_socket(int fd) {
  const linger abort{1, 0};
  setsockopt(fd, SOL_SOCKET, SO_LINGER, &abort, sizeof abort);
  close(fd);
}

bool write_all(int fd, const char* data, ssize_t size) {
  while (size > 0) {
    const ssize_t written = send(fd, data, static_cast<std::size_t>(size), MSG_NOSIGNAL);
    if (written <= 0) return false;
    data += written;
    size -= written;
  }
  return true;
}

}  // namespace

LinkCutter::LinkCutter(const std::string& upstream) {
  const auto colon = upstream.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("upstream: no port in " + upstream);
  upstream_port_ = std::stoi(upstream.substr(colon + 1));
  listener_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const sockaddr_in any_port = loopback(0);
  if (listener_ < 0 ||
      bind(listener_, reinterpret_cast<const sockaddr*>(&any_port), sizeof any_port) != 0 ||
      listen(listener_, 16) != 0) {
    if (listener_ >= 0) close(listener_);
    throw std::runtime_error("LinkCutter: cannot listen on loopback");
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  getsockname(listener_, reinterpret_cast<sockaddr*>(&bound), &length);
  address_ = "127.0.0.1:" + std::to_string(ntohs(bound.sin_port));
  std::array<int, 2> pipe_ends{};
  if (pipe2(pipe_ends.data(), O_CLOEXEC | O_NONBLOCK) != 0) {
    close(listener_);
    throw std::runtime_error("LinkCutter: no pipe");
  }
  wake_read_ = pipe_ends[0];
  wake_write_ = pipe_ends[1];
  thread_ = std::jthread([this](std::stop_token stop) { relay(stop); });
}

LinkCutter::~LinkCutter() {
  thread_.request_stop();
  wake();
  thread_.join();
  reset_all();
  close(listener_);
  close(wake_read_);
  close(wake_write_);
}

void LinkCutter::cut() {
  ask(cuts_asked_);
}

void LinkCutter::stall() {
  ask(stalls_asked_);
}

void LinkCutter::ask(std::atomic<int>& asked) {
  const std::lock_guard lock(cut_mutex_);
  ++asked;
  const int total = cuts_asked_ + stalls_asked_;
  wake();
  while (requests_done_ < total) std::this_thread::yield();
}

void LinkCutter::wake() const {
  const char byte = 1;
  [[maybe_unused]] const auto ignored = write(wake_write_, &byte, 1);
}

void LinkCutter::relay(std::stop_token stop) {
  std::vector<pollfd> watched;
  while (!stop.stop_requested()) {
    // One request at a time: ask() waits for each.
    if (cuts_done_ < cuts_asked_) {
      connections_cut_ += static_cast<int>(connections_.size() + stalled_.size());
      reset_all();
      answers_lost_ = false;
      ++cuts_done_;
    }
    if (stalls_done_ < stalls_asked_) {
      stalled_.insert(stalled_.end(), connections_.begin(), connections_.end());
      connections_.clear();
      ++stalls_done_;
    }
    requests_done_ = cuts_done_ + stalls_done_;
    watched.assign({{listener_, POLLIN, 0}, {wake_read_, POLLIN, 0}});
    for (const auto& [client, server] : connections_) {
      watched.push_back({client, POLLIN, 0});
      watched.push_back({server, POLLIN, 0});
    }
    if (poll(watched.data(), watched.size(), 1000) <= 0) continue;
    if (watched[1].revents != 0) {
      char drained[64];
      while (read(wake_read_, drained, sizeof drained) > 0) {
      }
    }
    // Backwards, so that closing a connection leaves the indices before it.
    for (std::size_t c = connections_.size(); c-- > 0;) {
      const auto [client, server] = connections_[c];
      const bool alive =
          (watched[2 + 2 * c].revents == 0 || forward(client, server)) &&
          (watched[3 + 2 * c].revents == 0 || forward(server, client, answers_lost_));
      if (!alive) {
        reset_socket(client);
        reset_socket(server);
        connections_.erase(connections_.begin() + static_cast<std::ptrdiff_t>(c));
      }
    }
    if (watched[0].revents != 0) accept_client();
  }
}

void LinkCutter::accept_client() {
  const int client = accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
  if (client < 0) return;
  if (down_) {
    reset_socket(client);
    return;
  }
  const int server = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const sockaddr_in upstream = loopback(upstream_port_);
  if (server < 0 ||
      connect(server, reinterpret_cast<const sockaddr*>(&upstream), sizeof upstream) != 0) {
    if (server >= 0) close(server);
    reset_socket(client);
    return;
  }
  const int no_delay = 1;
  setsockopt(client, IPPROTO_TCP, TCP_NODELAY, &no_delay, sizeof no_delay);
  setsockopt(server, IPPROTO_TCP, TCP_NODELAY, &no_delay, sizeof no_delay);
  connections_.emplace_back(client, server);
}

bool LinkCutter::forward(int from, int to, bool lose) {
  std::array<char, 1 << 16> buffer{};
  const ssize_t size = recv(from, buffer.data(), buffer.size(), 0);
  return size > 0 && (lose || write_all(to, buffer.data(), size));
}

void LinkCutter::reset_all() {
  for (auto* list : {&connections_, &stalled_}) {
    for (const auto& [client, server] : *list) {
      reset_socket(client);
      reset_socket(server);
    }
    list->clear();
  }
}

}  // namespace ipp::testing
