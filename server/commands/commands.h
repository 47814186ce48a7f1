#pragma once
// The subcommands of mcvr-server (eval and eval-bytes are eval/eval_commands.h). Each parses its
// own arguments (argv[0] is the subcommand's name) and returns the process exit code; errors reach
// the caller as mcvr::Error.

namespace mcvr {

int runPreprocess(int argc, char** argv);
int runRender(int argc, char** argv);
int runInfo(int argc, char** argv);
int runBench(int argc, char** argv);
int runServe(int argc, char** argv);

}  // namespace mcvr
