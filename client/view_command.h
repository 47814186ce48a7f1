#pragma once
// `mcvr-client view URL [options]`: stream a volume's cloud from a server
// and refine its image progressively (view_command.cpp has the options).

namespace mcvr::client {

/// Runs the command with argv[0] = "view"; returns the exit code. Throws
/// Error for bad options, an unreachable server or a failed stream.
int runView(int argc, char** argv);

}  // namespace mcvr::client
