// mcvr-server: preprocesses volumes into ordered point clouds and renders
// them. Each subcommand lives in server/commands (eval's in eval/); main only dispatches.

#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <exception>

#include "core/util/error.h"
#include "core/util/huge_pages.h"
#include "core/util/interrupt_cleanup.h"
#include "eval/eval_commands.h"
#include "server/commands/commands.h"

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* summary;
};

constexpr Command kCommands[] = {
    {"preprocess", mcvr::runPreprocess, "turn a volume into an ordered point cloud (.mcpc)"},
    {"render", mcvr::runRender, "render an X-ray image of a cloud or a volume"},
    {"info", mcvr::runInfo, "describe a cloud or a volume"},
    {"bench", mcvr::runBench, "measure preprocessing and rendering speed"},
    {"eval", mcvr::runEval, "chart speed against accuracy of every method (results.csv)"},
    {"eval-bytes", mcvr::runEvalBytes, "chart accuracy against the bytes a viewer receives"},
    {"serve", mcvr::runServe, "serve volumes and clouds over HTTP (server/README.md)"},
};

void usage(FILE* out) {
    std::fprintf(out,
                 "usage: mcvr-server COMMAND [options]   (COMMAND --help for its options)\n\n");
    for (const auto& c : kCommands) std::fprintf(out, "  %-11s %s\n", c.name, c.summary);
}

// Keeps freed memory in the process for the next job instead of returning
// it to the system: on virtual machines a fresh page costs a fault that is
// far dearer than the work done on it (core/util/huge_pages.h), and
// preprocessing and rendering allocate the same large buffers again and again.
// malloc keeps blocks up to its largest mmap threshold (32 MiB); the huge-page
// buffers above that are kept up to a bound of their own.
void keepFreedMemory() {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, -1);
    mcvr::keepFreedHugePages(size_t(512) << 20);
}

}  // namespace

int main(int argc, char** argv) {
    keepFreedMemory();
    // An interrupted command leaves no temporary file; serve takes SIGINT and
    // SIGTERM for its graceful stop instead (serve_command.cpp).
    mcvr::removeTemporariesOnInterrupt();
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    for (const auto& c : kCommands) {
        if (std::strcmp(argv[1], c.name) != 0) continue;
        try {
            return c.run(argc - 1, argv + 1);
        } catch (const mcvr::Error& e) {
            std::fprintf(stderr, "mcvr-server %s: %s\n", c.name, e.what());
            return 2;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "mcvr-server %s: unexpected error: %s\n", c.name, e.what());
            return 1;
        }
    }
    std::fprintf(stderr, "mcvr-server: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return 2;
}
