#pragma once
// The evaluation subcommands, run as `mcvr-server eval` and `mcvr-server
// eval-bytes`. Each parses its own arguments (argv[0] is the subcommand's
// name) and returns the process exit code; errors reach the caller as
// mcvr::Error.

namespace mcvr {

int runEval(int argc, char** argv);
int runEvalBytes(int argc, char** argv);

}  // namespace mcvr
