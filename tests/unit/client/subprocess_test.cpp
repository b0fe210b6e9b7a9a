#include "mission/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

namespace ipp::client {
namespace {

using namespace std::chrono_literals;

std::string log_path(const std::string& name) {
  const auto path = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove(path);
  return path.string();
}

// Gone, or a zombie nobody has reaped yet.
bool is_dead(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string id, name, state;
  stat >> id >> name >> state;
  return state == "Z";
}

TEST(Subprocess, LogsOutputAndReportsTheExitCode) {
  const std::string log = log_path("echo.log");
  const pid_t pid = spawn_logged({"sh", "-c", "echo to-out; echo to-err >&2; exit 3"}, log);
  EXPECT_EQ(wait_for_exit(pid, 10s), 3);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("to-out"), std::string::npos);
  EXPECT_NE(text.find("to-err"), std::string::npos);
}

TEST(Subprocess, AnExitIsWaitedForEvenWhereTheCallerIgnoredSigchld) {
  // A shell's `trap '' CHLD`, inherited: children would be reaped unasked.
  signal(SIGCHLD, SIG_IGN);
  const pid_t pid = spawn_logged({"/bin/sh", "-c", "exit 3"}, log_path("sigchld.log"));
  EXPECT_EQ(wait_for_exit(pid, 10s), 3);
  signal(SIGCHLD, SIG_DFL);
}

TEST(Subprocess, TheChildLeadsAProcessGroupOfItsOwn) {
  // A Ctrl-C at the terminal then reaches the parent alone.
  const std::string log = log_path("group.log");
  const pid_t pid = spawn_logged({"sh", "-c", "cut -d' ' -f5 /proc/self/stat"}, log);
  ASSERT_EQ(wait_for_exit(pid, 10s), 0);
  std::ifstream in(log);
  pid_t group = 0;
  in >> group;
  EXPECT_EQ(group, pid);
  EXPECT_NE(group, getpgrp());
}

TEST(Subprocess, AProgramThatCannotRunExitsWith127) {
  const pid_t pid = spawn_logged({"/nonexistent/program"}, log_path("missing.log"));
  EXPECT_EQ(wait_for_exit(pid, 10s), 127);
}

TEST(Subprocess, WaitingGivesUpOnARunningChild) {
  const pid_t pid = spawn_logged({"sleep", "30"}, log_path("sleep.log"));
  EXPECT_FALSE(wait_for_exit(pid, 50ms).has_value());
  kill(pid, SIGKILL);
  EXPECT_EQ(wait_for_exit(pid, 10s), 128 + SIGKILL);
}

TEST(Subprocess, AStopSentAsSoonAsTheChildIsStartedIsNotLost) {
  // The parent catches SIGTERM, as a series does (InterruptionGuard): a
  // SIGTERM reaching the child before it runs its program found that
  // handler, copied by fork, and was lost; the child then slept on.
  struct sigaction noted {};
  noted.sa_handler = [](int) {};
  sigemptyset(&noted.sa_mask);
  struct sigaction previous {};
  sigaction(SIGTERM, &noted, &previous);
  for (int i = 0; i < 20; ++i) {
    const pid_t pid = spawn_logged({"sleep", "30"}, log_path("stopped.log"));
    kill(pid, SIGTERM);
    const auto code = wait_for_exit(pid, 10s);
    if (!code) kill(pid, SIGKILL);
    ASSERT_EQ(code, 128 + SIGTERM) << "try " << i;
  }
  sigaction(SIGTERM, &previous, nullptr);
}

TEST(Subprocess, ASignalTheParentIgnoresStaysIgnoredInTheChild) {
  // As a shell leaves SIGINT for a job it starts in the background.
  signal(SIGINT, SIG_IGN);
  const pid_t pid = spawn_logged({"sh", "-c", "kill -INT $$; exit 4"}, log_path("ignored.log"));
  EXPECT_EQ(wait_for_exit(pid, 10s), 4);
  signal(SIGINT, SIG_DFL);
}

TEST(Subprocess, AChildDiesWithItsParent) {
  int channel[2];
  ASSERT_EQ(pipe(channel), 0);
  const pid_t parent = fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    // The parent starts a long child and is then killed outright.
    const pid_t child = spawn_logged({"sleep", "30"}, log_path("orphan.log"));
    (void)!write(channel[1], &child, sizeof child);
    raise(SIGKILL);
  }
  pid_t child = -1;
  ASSERT_EQ(read(channel[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  waitpid(parent, nullptr, 0);
  bool dead = false;
  for (int i = 0; i < 200 && !dead; ++i) {
    dead = is_dead(child);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(dead) << "child " << child << " outlived its parent";
  if (!dead) kill(child, SIGKILL);
  close(channel[0]);
  close(channel[1]);
}

}  // namespace
}  // namespace ipp::client
