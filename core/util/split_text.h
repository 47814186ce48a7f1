#pragma once
// The parts of an option's or a parameter's text between separators, for the
// lists the commands, the queries and the headers take ("1,2,3", "4x5x6").

#include <string>
#include <string_view>
#include <vector>

namespace mcvr {

/// The parts of `text` between any of the characters of `separators`, in
/// order, empty ones included: "a,,b" gives {"a", "", "b"}, "" gives {""}.
std::vector<std::string> splitText(std::string_view text, std::string_view separators);

}  // namespace mcvr
