#include "core/util/arg_parser.h"

#include <cstdio>
#include <sstream>

#include "core/util/error.h"

namespace mcvr {

ArgParser::ArgParser(std::string usage, std::string description)
    : usage_(std::move(usage)), description_(std::move(description)) {
    flag("help", "show this help and exit");
}

void ArgParser::positional(const std::string& name, const std::string& help) {
    positionals_.emplace_back(name, help);
}

void ArgParser::option(const std::string& name, const std::string& value, const std::string& help,
                       std::optional<std::string> defaultValue) {
    specs_.push_back({name, value, help, std::move(defaultValue), true});
}

void ArgParser::options(std::initializer_list<Option> table) {
    for (const Option& o : table) option(o.name, o.value, o.help, o.defaultValue);
}

void ArgParser::flag(const std::string& name, const std::string& help) {
    specs_.push_back({name, "", help, std::nullopt, false});
}

void ArgParser::alias(char letter, const std::string& name) {
    aliases_[letter] = name;
}

const ArgParser::Spec* ArgParser::spec(const std::string& name) const {
    for (const auto& s : specs_)
        if (s.name == name) return &s;
    return nullptr;
}

bool ArgParser::parse(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg.size() == 2 && arg[0] == '-' && aliases_.count(arg[1]))
            arg = "--" + aliases_.at(arg[1]);
        if (arg.rfind("--", 0) != 0 || arg == "--") {
            positionalValues_.push_back(arg);
            continue;
        }
        std::string name = arg.substr(2), value;
        bool inlineValue = false;
        if (const auto eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inlineValue = true;
        }
        const Spec* s = spec(name);
        if (!s) throw ArgumentError("unknown option --" + name + " (see --help)");
        if (name == "help") {
            std::fputs(help().c_str(), stdout);
            return false;
        }
        if (s->takesValue && !inlineValue) {
            if (i + 1 >= argc) throw ArgumentError("--" + name + " needs a value: " + s->value);
            value = argv[++i];
        } else if (!s->takesValue && inlineValue) {
            throw ArgumentError("--" + name + " takes no value");
        }
        values_[name] = value;
        repeated_[name].push_back(value);
    }
    if (positionalValues_.size() < positionals_.size())
        throw ArgumentError("missing " + positionals_[positionalValues_.size()].first +
                            " (usage: " + usage_ + ")");
    if (positionalValues_.size() > positionals_.size())
        throw ArgumentError("unexpected argument '" + positionalValues_[positionals_.size()] +
                            "' (usage: " + usage_ + ")");
    return true;
}

bool ArgParser::has(const std::string& name) const {
    return values_.count(name) != 0;
}

std::optional<std::string> ArgParser::find(const std::string& name) const {
    if (auto it = values_.find(name); it != values_.end()) return it->second;
    if (const Spec* s = spec(name); s && s->defaultValue) return s->defaultValue;
    return std::nullopt;
}

std::vector<std::string> ArgParser::all(const std::string& name) const {
    auto it = repeated_.find(name);
    return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

std::string ArgParser::get(const std::string& name) const {
    if (auto v = find(name)) return *v;
    throw ArgumentError("--" + name + " is required");
}

std::string ArgParser::help() const {
    std::ostringstream out;
    out << "usage: " << usage_ << "\n\n" << description_ << "\n";
    if (!positionals_.empty()) {
        out << "\narguments:\n";
        for (const auto& [name, text] : positionals_)
            out << "  " << name << "\n      " << text << "\n";
    }
    out << "\noptions:\n";
    for (const auto& s : specs_) {
        out << "  ";
        for (const auto& [letter, name] : aliases_)
            if (name == s.name) out << "-" << letter << ", ";
        out << "--" << s.name;
        if (s.takesValue) out << " " << s.value;
        out << "\n      " << s.help;
        if (s.defaultValue) out << " (default " << *s.defaultValue << ")";
        out << "\n";
    }
    return out.str();
}

}  // namespace mcvr
