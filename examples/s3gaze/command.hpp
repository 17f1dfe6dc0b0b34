// SPDX-License-Identifier: MIT
// The s3gaze tool's subcommand registry and argument helper.
// Each cmd_<name>.cpp registers itself with S3GAZE_REGISTER_COMMAND; main.cpp dispatches.
#pragma once

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace s3gaze::cli {

/// Exit codes of the tool.
enum exit_code : int { k_exit_ok = 0, k_exit_failure = 1, k_exit_bad_input = 2 };

/// Parsed command line of one subcommand: positional arguments and --options.
/// Options: "--name value", "--name=value", "-o value", or flags ("--help").
class args {
 public:
  args(std::string command, std::vector<std::string> argv) : m_command(std::move(command)) {
    for (std::size_t i = 0; i < argv.size(); ++i) m_raw.push_back(argv[i]);
  }
  const std::string& command() const { return m_command; }
  const std::vector<std::string>& raw() const { return m_raw; }

  /// Declares which options take a value (others are flags). Call before parse().
  /// Returns false and fills err on an unknown option or a missing value.
  bool parse(const std::vector<std::string>& value_options, const std::vector<std::string>& flags,
             std::string& err) {
    for (std::size_t i = 0; i < m_raw.size(); ++i) {
      std::string a = m_raw[i];
      if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (a[1] >= '0' && a[1] <= '9'))) {
        std::string name = a, value;
        bool has_eq = false;
        auto eq = a.find('=');
        if (eq != std::string::npos) {
          name = a.substr(0, eq);
          value = a.substr(eq + 1);
          has_eq = true;
        }
        if (contains(value_options, name)) {
          if (!has_eq) {
            if (i + 1 >= m_raw.size()) {
              err = "option " + name + " needs a value";
              return false;
            }
            value = m_raw[++i];
          }
          m_options[name] = value;
        } else if (contains(flags, name) && !has_eq) {
          m_options[name] = "1";
        } else {
          err = "unknown option " + name;
          return false;
        }
      } else {
        m_positional.push_back(a);
      }
    }
    return true;
  }
  bool has(const std::string& name) const { return m_options.count(name) != 0; }
  std::string get(const std::string& name, const std::string& def = "") const {
    auto it = m_options.find(name);
    return it == m_options.end() ? def : it->second;
  }
  const std::vector<std::string>& positional() const { return m_positional; }

 private:
  static bool contains(const std::vector<std::string>& v, const std::string& s) {
    for (auto& x : v)
      if (x == s) return true;
    return false;
  }
  std::string m_command;
  std::vector<std::string> m_raw;
  std::vector<std::string> m_positional;
  std::map<std::string, std::string> m_options;
};

using command_fn = int (*)(args&);

struct command_info {
  const char* name;
  const char* summary;
  const char* usage;
  command_fn fn;
};

inline std::map<std::string, command_info>& registry() {
  static std::map<std::string, command_info> r;
  return r;
}

struct registrar {
  registrar(const char* name, const char* summary, const char* usage, command_fn fn) {
    registry()[name] = command_info{name, summary, usage, fn};
  }
};

/// Prints "s3gaze: <message>" to stderr and returns k_exit_bad_input.
inline int bad_input(const std::string& message) {
  std::fprintf(stderr, "s3gaze: error: %s\n", message.c_str());
  return k_exit_bad_input;
}

}  // namespace s3gaze::cli

#define S3GAZE_REGISTER_COMMAND(NAME, SUMMARY, USAGE, FN) \
  static ::s3gaze::cli::registrar s3gaze_cmd_registrar_##NAME(#NAME, SUMMARY, USAGE, FN)
