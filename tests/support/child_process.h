#pragma once
// A program the tests start, read from and stop: the real `mcvr-server` or
// a real peer such as nginx, run as a child process.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace mcvr::test {

/// What a program that ran to its end printed, and how it ended.
struct ProgramRun {
    int exitCode = -1;   ///< -1 when it did not exit normally
    std::string output;  ///< standard output and error
};

/// Runs the shell command `exe args` to its end.
inline ProgramRun runProgram(const std::string& exe, const std::string& args) {
    ProgramRun r;
    FILE* p = popen((exe + " " + args + " 2>&1").c_str(), "r");
    if (!p) return r;
    char buffer[4096];
    size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) r.output.append(buffer, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

/// A running child; `err` reads what it writes to standard error.
struct Child {
    pid_t pid = -1;
    FILE* err = nullptr;
};

/// In a forked child: becomes `exe` with `args`, or exits 127.
[[noreturn]] inline void execChild(const std::string& exe, const std::vector<std::string>& args) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
}

/// Starts `exe` with `args`, its standard error piped to `Child::err`.
inline Child startChild(const std::string& exe, const std::vector<std::string>& args) {
    int pipeFds[2];
    if (pipe(pipeFds) != 0) throw std::runtime_error("pipe() failed");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork() failed");
    if (pid == 0) {
        dup2(pipeFds[1], 2);
        close(pipeFds[0]);
        execChild(exe, args);
    }
    close(pipeFds[1]);
    return {pid, fdopen(pipeFds[0], "r")};
}

/// Starts `exe` with `args`, its standard output and error appended to the
/// file `log`, which the test reads while the child runs (a pipe nobody
/// reads would stop a child that writes much); `Child::err` is null.
inline Child startChildLogged(const std::string& exe, const std::vector<std::string>& args,
                              const std::string& log) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(log + ": cannot be opened for the child's output");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork() failed");
    if (pid == 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        execChild(exe, args);
    }
    close(fd);
    return {pid, nullptr};
}

/// The next line of `f` that contains `text`, or "" at end of input.
inline std::string readLineWith(FILE* f, const std::string& text) {
    char line[4096];
    while (std::fgets(line, sizeof line, f))
        if (std::string(line).find(text) != std::string::npos) return line;
    return "";
}

/// Waits for the child to exit: its exit code, -1 if a signal ended it, or
/// -2 if it was still running after `limit` (it is then killed).
inline int waitExit(pid_t pid, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid)
            return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    return -2;
}

}  // namespace mcvr::test
