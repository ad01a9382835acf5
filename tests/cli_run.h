// Running the handrig command (and other command lines) from tests: exit status and output.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <thread>

namespace handrig::test {

struct CommandRun {
  int code = -1;       // exit status (-1: did not exit normally, or could not start)
  std::string output;  // stdout + stderr
};

// Runs a shell line, its stdout into `out`; the exit status (-1: did not exit normally, or could
// not start).
inline int ReadCommand(const std::string& shell_line, std::string& out) {
  FILE* p = popen(shell_line.c_str(), "r");
  if (!p) return -1;
  std::array<char, 65536> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs a shell command line; stderr is folded into the output.
inline CommandRun RunShell(const std::string& command_line) {
  CommandRun r;
  r.code = ReadCommand(command_line + " 2>&1", r.output);
  return r;
}

struct SplitRun {
  int exit_code = -1;  // as CommandRun::code
  std::string out;     // stdout
  std::string err;     // stderr
};

// Runs a shell command line with stdout and stderr kept apart (stderr through the file `err_path`).
inline SplitRun RunShellSplit(const std::string& command_line, const std::string& err_path) {
  SplitRun r;
  r.exit_code = ReadCommand(command_line + " 2>'" + err_path + "'", r.out);
  std::ifstream err(err_path);
  r.err.assign(std::istreambuf_iterator<char>(err), {});
  return r;
}

// The handrig binary as a shell prefix, with the tests' pipeline cache; `validation` also puts
// the child under the Khronos layers (synchronization validation included).
inline std::string HandrigCommand(bool validation = false) {
  return std::string(validation ? "HANDRIG_VALIDATION=1 " : "") + "HANDRIG_PIPELINE_CACHE=" + HANDRIG_TEST_PIPELINE_CACHE +
         " " + HANDRIG_BIN_PATH;
}

inline CommandRun RunHandrig(const std::string& args, bool validation = false) {
  return RunShell(HandrigCommand(validation) + " " + args);
}

// The port in `handrig serve`'s ready line ("... at http://127.0.0.1:PORT/"), 0 if absent.
inline uint16_t ServedPort(const std::string& log) {
  std::smatch m;
  return std::regex_search(log, m, std::regex("at http://127\\.0\\.0\\.1:([0-9]+)/")) ? static_cast<uint16_t>(std::stoi(m[1])) : 0;
}

// A command line running in the background (a server), stdout + stderr into a log file.
class BackgroundCommand {
 public:
  BackgroundCommand(const std::string& command_line, const std::string& log_path) : log_(log_path) {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      const std::string sh = "exec env " + command_line + " >'" + log_path + "' 2>&1";
      execl("/bin/sh", "sh", "-c", sh.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~BackgroundCommand() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  BackgroundCommand(const BackgroundCommand&) = delete;
  BackgroundCommand& operator=(const BackgroundCommand&) = delete;

  std::string log() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // Waits until the log contains `text` (true) or the command exits or the timeout passes.
  bool WaitFor(const std::string& text, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (log().find(text) != std::string::npos) return true;
      if (!running()) return log().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  bool running() {
    if (exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return !exited_;
  }
  // Sends `sig` and waits up to `timeout` for the exit status (-1: killed or still running).
  int Stop(int sig = SIGTERM, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    if (running()) kill(pid_, sig);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return exited_ ? code_ : -1;
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

}  // namespace handrig::test
