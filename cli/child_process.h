// A child process (the report generator) run with an argument vector, no shell
// (SPEC 6.5), and the signals that would end quadmr forwarded to it.
#pragma once

#include <string>
#include <vector>

namespace quadmr {

// Runs argv[0] with `argv` and waits for it.  SIGINT, SIGTERM, SIGHUP and SIGQUIT are
// forwarded as themselves (by handlers, installed for the call and then restored; a
// signal quadmr ignores stays ignored); quadmr waits for the child to end (SIGKILL
// after `grace_s` seconds) and returns 128 + the signal, so the child never writes after
// quadmr has exited.  Otherwise the child's exit code (128 + the signal that ended it).
// Throws std::runtime_error when the child cannot be started.
int RunChildForwardingSignals(const std::vector<std::string>& argv, double grace_s = 10.0);

}  // namespace quadmr
