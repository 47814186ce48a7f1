#pragma once
// The python3 that can draw the chart scripts' figures, for the tests that
// run them; they skip with this reason when there is none.

#include <cstdlib>
#include <optional>
#include <string>

namespace mcvr::test {

inline constexpr const char* kNoPlottingPython =
    "no python3 with matplotlib (apt-get install python3-matplotlib)";

/// python3 or /usr/bin/python3, whichever imports matplotlib, or nothing.
inline std::optional<std::string> plottingPython() {
    for (const char* py : {"python3", "/usr/bin/python3"})
        if (std::system((std::string(py) + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0)
            return py;
    return std::nullopt;
}

}  // namespace mcvr::test
