#pragma once
// Typed errors that library code throws at its boundaries. Each message names
// what was found, what was expected and, where there is one, the file, so that
// a command-line tool or a request handler can show it to the user as it is.

#include <stdexcept>
#include <string>

namespace mcvr {

/// Base of every error the project reports to a user.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A volume file that cannot be read as a density (format, size, values).
class VolumeError : public Error {
public:
    using Error::Error;
};

/// A point-cloud file or chunk that is malformed, truncated or corrupted.
class CloudError : public Error {
public:
    using Error::Error;
};

/// A parameter outside what a function accepts (command line, request).
class ArgumentError : public Error {
public:
    using Error::Error;
};

}  // namespace mcvr
