#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace ipp::testing {

// A TCP relay on loopback between clients and a server whose connections
// can be dropped, as an unreliable radio link drops them: both ends see
// their connection reset.
class LinkCutter {
 public:
  // `upstream`: the server's 127.0.0.1:PORT.
  explicit LinkCutter(const std::string& upstream);
  ~LinkCutter();
  LinkCutter(const LinkCutter&) = delete;
  LinkCutter& operator=(const LinkCutter&) = delete;

  // 127.0.0.1:PORT to connect to instead of the server.
  const std::string& address() const { return address_; }
  // Resets every connection relayed or stalled now; returns once they are
  // closed.
  void cut();
  // Stops relaying on every connection now, leaving it open: a radio out of
  // range, which resets nothing. New connections are relayed.
  void stall();
  // While down, new connections are reset as soon as they arrive.
  void set_down(bool down) { down_ = down; }
  // From now until the next cut, what the server sends is read and thrown
  // away, as on a link that loses answers on their way; connections stay
  // open. The cut ends it in the same step, so that the client's new
  // connections are relayed whole, and no answer slips through before it.
  void lose_answers_until_cut() { answers_lost_ = true; }
  // Connections reset by cut() so far.
  int connections_cut() const { return connections_cut_; }

 private:
  void relay(std::stop_token stop);
  void accept_client();
  // Copies what `from` has to `to`, or only reads it when `lose`; false
  // once either end is gone.
  static bool forward(int from, int to, bool lose = false);
  void reset_all();
  void wake() const;
  // Has the relay thread act on `asked` (a cut or a stall) and waits for it.
  void ask(std::atomic<int>& asked);

  int upstream_port_ = 0;
  int listener_ = -1;
  int wake_read_ = -1;
  int wake_write_ = -1;
  std::string address_;
  std::atomic<bool> down_{false};
  std::atomic<bool> answers_lost_{false};
  std::atomic<int> connections_cut_{0};
  std::mutex cut_mutex_;
  std::atomic<int> cuts_asked_{0};
  std::atomic<int> stalls_asked_{0};
  // By the relay thread.
  int cuts_done_ = 0;
  int stalls_done_ = 0;
  std::atomic<int> requests_done_{0};
  // (client, server) sockets of each connection relayed, and of those
  // stalled.
  std::vector<std::pair<int, int>> connections_;
  std::vector<std::pair<int, int>> stalled_;
  std::jthread thread_;
};

}  // namespace ipp::testing
