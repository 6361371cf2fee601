#include "launch/crash_report.h"

#include <execinfo.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <typeinfo>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SBW_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define SBW_SANITIZED 1
#endif
#endif

namespace sbw {
namespace {

void write_stderr(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

// Async-signal-safe: backtrace_symbols_fd writes without malloc (backtrace
// itself is loaded before any crash, below).
void write_backtrace() {
  void* frames[64];
  const int n = ::backtrace(frames, 64);
  ::backtrace_symbols_fd(frames, n, STDERR_FILENO);
}

extern "C" void on_fatal_signal(int sig) {
  char line[96];
  std::snprintf(line, sizeof line, "sbw[%d]: fatal signal %d (%s), backtrace:\n", static_cast<int>(::getpid()), sig,
                ::strsignal(sig));
  write_stderr(line);
  write_backtrace();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void on_terminate() {
  std::fprintf(stderr, "sbw[%d]: terminate called", static_cast<int>(::getpid()));
  if (const std::exception_ptr current = std::current_exception()) {
    try {
      std::rethrow_exception(current);
    } catch (const std::exception& e) {
      std::fprintf(stderr, " after an uncaught %s: %s", typeid(e).name(), e.what());
    } catch (...) {
      std::fprintf(stderr, " after an uncaught exception of unknown type");
    }
  }
  std::fprintf(stderr, "\n");
  std::fflush(stderr);
  std::abort();  // SIGABRT: on_fatal_signal adds the backtrace
}

}  // namespace

void install_crash_report() {
  void* warm_up[1];
  ::backtrace(warm_up, 1);  // loads libgcc now, not inside a signal handler
  std::set_terminate(on_terminate);
  struct sigaction sa {};
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGABRT, &sa, nullptr);
#ifndef SBW_SANITIZED
  // A sanitizer reports these itself, better.
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) sigaction(sig, &sa, nullptr);
#endif
}

}  // namespace sbw
