#pragma once
// A small command-line parser for the project's executables: declared
// options with help text, `--help` on every command, and errors that name
// the option and list what is accepted.

#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mcvr {

class ArgParser {
  public:
    ArgParser(std::string usage, std::string description);

    /// A required positional argument, in declaration order.
    void positional(const std::string& name, const std::string& help);
    /// An option taking a value: --name VALUE (or --name=VALUE).
    void option(const std::string& name, const std::string& value, const std::string& help,
                std::optional<std::string> defaultValue = std::nullopt);
    /// One row of an option table: as option()'s arguments.
    struct Option {
        std::string name, value, help;
        std::optional<std::string> defaultValue = std::nullopt;
    };
    /// Declares the options of a table, in order.
    void options(std::initializer_list<Option> table);
    /// An option without a value: --name.
    void flag(const std::string& name, const std::string& help);
    /// A one-letter spelling of a declared option: -o for --output.
    void alias(char letter, const std::string& name);

    /// Parses argv[first..argc). Returns false when --help was asked for
    /// (the help text is then printed to stdout). Throws ArgumentError for
    /// unknown options, missing values and missing positionals.
    bool parse(int argc, char** argv, int first = 1);

    bool has(const std::string& name) const;
    /// The value given, or the default; throws if neither exists.
    std::string get(const std::string& name) const;
    std::optional<std::string> find(const std::string& name) const;
    /// Every value given for `name`, in order, for an option that may be
    /// repeated (--light); get() and find() return the last. Empty if none.
    std::vector<std::string> all(const std::string& name) const;
    const std::string& positionalValue(size_t index) const { return positionalValues_.at(index); }

    std::string help() const;

  private:
    struct Spec {
        std::string name, value, help;
        std::optional<std::string> defaultValue;
        bool takesValue = true;
    };
    const Spec* spec(const std::string& name) const;

    std::string usage_, description_;
    std::vector<std::pair<std::string, std::string>> positionals_;
    std::vector<Spec> specs_;
    std::map<char, std::string> aliases_;
    std::map<std::string, std::string> values_;
    std::map<std::string, std::vector<std::string>> repeated_;
    std::vector<std::string> positionalValues_;
};

}  // namespace mcvr
