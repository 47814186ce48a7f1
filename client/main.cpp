// mcvr-client: streams point clouds from an mcvr server and renders them
// progressively. The command lives in the mcvr_client library; main only
// dispatches and reports errors.

#include <cstdio>
#include <cstring>
#include <exception>

#include "client/view_command.h"
#include "core/util/error.h"
#include "core/util/interrupt_cleanup.h"

namespace {

void usage(FILE* out) {
    std::fprintf(out,
                 "usage: mcvr-client COMMAND [options]   (COMMAND --help for its options)\n\n"
                 "  view        stream a volume from a server and refine its image\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (std::strcmp(argv[1], "view") != 0) {
        std::fprintf(stderr, "mcvr-client: unknown command '%s'\n\n", argv[1]);
        usage(stderr);
        return 2;
    }
    mcvr::removeTemporariesOnInterrupt();
    try {
        return mcvr::client::runView(argc - 1, argv + 1);
    } catch (const mcvr::Error& e) {
        std::fprintf(stderr, "mcvr-client view: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mcvr-client view: unexpected error: %s\n", e.what());
        return 1;
    }
}
