#pragma once
// For the ROS tests: a roscore of the test's own on a free port (its own
// ROS_MASTER_URI, ROS_HOSTNAME=localhost, stopped at the end), the nodes as
// child processes (killed at the end whatever happens), and waiting for a
// condition with a generous wall-clock limit (a failure, never a measurement).

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>

namespace trolleybot::testsupport {

/// A TCP port nobody listens on now.
inline int freePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  close(s);
  return port;
}

/// The value of "key" in a flat JSON object: a string without its quotes, or
/// a number's text ("" when absent).
inline std::string jsonField(const std::string& js, const std::string& key) {
  const size_t k = js.find("\"" + key + "\": ");
  if (k == std::string::npos) return "";
  const size_t b = k + key.size() + 4;
  if (js[b] == '"') return js.substr(b + 1, js.find('"', b + 1) - b - 1);
  return js.substr(b, js.find_first_of(",}\n", b) - b);
}

/// A child process, its output in `log`; stopped (SIGINT, then SIGKILL) when destroyed.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Process() { stop(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  /// Whether it still runs (reaps it when it has ended).
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    const pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      pid_ = -1;
      return false;
    }
    return true;
  }
  /// Waits up to `seconds` for it to end; its exit code, or -1 while it runs.
  int wait(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (running() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return running() ? -1 : status_;
  }
  /// SIGINT, then SIGKILL after `grace` seconds; the exit code.
  int stop(double grace = 5.0) {
    if (pid_ > 0 && running()) {
      kill(-pid_, SIGINT);
      if (wait(grace) < 0) {
        kill(-pid_, SIGKILL);
        wait(5.0);
      }
    }
    return status_;
  }
  std::string output() const {
    std::ifstream f(log_);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  std::string log_;
};

/// Polls `done` (spinning nothing: the caller's AsyncSpinner does) until it
/// holds or `seconds` of wall time have passed; whether it held.
inline bool waitFor(const std::function<bool()>& done, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

/// The test process's roscore and its ROS connection: started once per
/// test process (ctest runs each test in its own), stopped at exit.
class RosMaster : public ::testing::Environment {
 public:
  void SetUp() override {
    port_ = freePort();
    const std::string uri = "http://localhost:" + std::to_string(port_);
    setenv("ROS_MASTER_URI", uri.c_str(), 1);
    setenv("ROS_HOSTNAME", "localhost", 1);
    unsetenv("ROS_IP");
    log_dir_ = "/tmp/trolleybot_roscore_" + std::to_string(getpid());
    std::filesystem::create_directories(log_dir_);
    setenv("ROS_LOG_DIR", log_dir_.c_str(), 1);
    setenv("ROS_HOME", log_dir_.c_str(), 1);
    core_ = std::make_unique<Process>(std::vector<std::string>{"roscore", "-p", std::to_string(port_)},
                                      log_dir_ + "/roscore.log");
    int argc = 0;
    ::ros::init(argc, nullptr, "trolleybot_test_" + std::to_string(getpid()),
                ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName);
    ASSERT_TRUE(waitFor([] { return ::ros::master::check(); }, 30.0)) << "roscore did not come up:\n"
                                                                      << core_->output();
    ::ros::start();
    spinner_ = std::make_unique<::ros::AsyncSpinner>(2);
    spinner_->start();
  }
  void TearDown() override {
    if (spinner_) spinner_->stop();
    ::ros::shutdown();
    core_.reset();
    std::error_code ec;
    std::filesystem::remove_all(log_dir_, ec);
  }

 private:
  int port_ = 0;
  std::string log_dir_;
  std::unique_ptr<Process> core_;
  std::unique_ptr<::ros::AsyncSpinner> spinner_;
};

}  // namespace trolleybot::testsupport
