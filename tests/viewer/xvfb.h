// A private X server for window tests: Xvfb picks a free display number itself (-displayfd) and is stopped
// when this object goes away, also when a test fails.
#pragma once
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace skelgi::test {

class Xvfb {
public:
    Xvfb() {
        for (const char* c : {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"})
            if (std::filesystem::exists(c)) exe_ = c;
        if (exe_.empty()) {
            why_ = "Xvfb is not installed (package xvfb, tools/setup.sh installs it)";
            return;
        }
        int fds[2];
        if (pipe(fds) != 0) {
            why_ = "pipe() failed";
            return;
        }
        const pid_t pid = fork();
        if (pid == 0) {
            close(fds[0]);
            const std::string fd = std::to_string(fds[1]);
            execl(exe_.c_str(), exe_.c_str(), "-displayfd", fd.c_str(), "-screen", "0", "1024x768x24", "-nolisten", "tcp",
                  static_cast<char*>(nullptr));
            _exit(127);
        }
        close(fds[1]);
        if (pid < 0) {
            close(fds[0]);
            why_ = "fork() failed";
            return;
        }
        pid_ = pid;
        // Xvfb writes the display number and a newline once it accepts connections.
        std::string number;
        pollfd p{fds[0], POLLIN, 0};
        while (poll(&p, 1, 10000) > 0) {
            char c = 0;
            if (read(fds[0], &c, 1) != 1 || c == '\n') break;
            number += c;
        }
        close(fds[0]);
        if (number.empty()) {
            why_ = "Xvfb did not report a display within 10 s";
            stop();
            return;
        }
        display_ = ":" + number;
    }
    ~Xvfb() { stop(); }
    Xvfb(const Xvfb&) = delete;
    Xvfb& operator=(const Xvfb&) = delete;

    const std::string& display() const { return display_; }  // empty when it did not start
    bool installed() const { return !exe_.empty(); }
    const std::string& why_not() const { return why_; }

private:
    void stop() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            waitpid(pid_, nullptr, 0);
            pid_ = -1;
        }
    }
    std::string exe_, display_, why_;
    pid_t pid_ = -1;
};

}  // namespace skelgi::test
