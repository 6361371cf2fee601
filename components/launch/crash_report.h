#pragma once
// Last words of a process that dies abnormally: an uncaught exception (from
// any thread, Fast DDS's included) or a fatal signal prints its message and a
// backtrace to stderr before the process dies as it would have. The launcher
// then reports "killed by signal N before writing its result"; the lines
// before it in its log say why.

namespace sbw {

// Installs std::set_terminate and handlers for SIGABRT, SIGSEGV, SIGBUS,
// SIGFPE and SIGILL (each re-raised with the default action after the report).
void install_crash_report();

}  // namespace sbw
