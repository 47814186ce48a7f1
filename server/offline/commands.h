#pragma once
// The offline subcommands of mcvr-server. Each parses its own arguments
// (argv[0] is the subcommand's name) and returns the process exit code;
// errors reach the caller as mcvr::Error.

namespace mcvr {

int runPreprocess(int argc, char** argv);
int runRender(int argc, char** argv);
int runInfo(int argc, char** argv);
int runBench(int argc, char** argv);
int runEval(int argc, char** argv);
int runEvalBytes(int argc, char** argv);
int runServe(int argc, char** argv);

}  // namespace mcvr
