// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatCommandLine.h
 * @brief The option parser of the wsplat subcommands, on vtksys::CommandLineArguments.
 *
 * Each subcommand declares its options once, in a CommandLine: vtksys parses them (with
 * `--name value` and `--name=value`), and `--help` prints the same table, so the help cannot
 * drift from the parser. Unknown options, missing values and values given to flags are refused
 * with exit code 2 and the option's name. Conversions (Double, Int, Vec3, IntList) check the whole
 * text and name the option in their message.
 *
 * Not thread-safe; one CommandLine per subcommand call.
 */
#ifndef wsplatCommandLine_h
#define wsplatCommandLine_h

#include <glm/vec3.hpp>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace wsplatcli
{
/// A failure the CLI reports on stderr ("wsplat: error: Message") and exits with Code.
struct Failure
{
  std::string Message;
  int Code;
};

/// Throw a Failure: 2 for usage errors, 1 for everything else.
[[noreturn]] void Fail(const std::string& message, int code = 1);

using Clock = std::chrono::steady_clock;
/// Seconds since t.
double Since(Clock::time_point t);

bool EndsWith(const std::string& s, const std::string& suffix);

/// Create DIR and its parents; Fail when it cannot be made a directory.
void MakeDirs(const std::string& dir);

/**
 * @class CommandLine
 * @brief Options of one subcommand: declaration, parsing, typed access, --help.
 */
class CommandLine
{
public:
  /// `command`: the subcommand ("render"); `usage`: the first help line(s); `description`: the
  /// text between the usage and the option table.
  CommandLine(std::string command, std::string usage, std::string description = std::string());

  /// An option that takes a value; `meta` names the value in the help ("N", "x,y,z").
  CommandLine& Value(const std::string& name, const std::string& meta, const std::string& help);
  /// An option without a value.
  CommandLine& Flag(const std::string& name, const std::string& help);
  /// Text after the option table.
  CommandLine& Epilog(const std::string& text);

  /// Parse argv[first..argc): options and positional arguments; Fail(…, 2) on bad usage.
  /// Returns false when --help was given (the help is printed on stdout).
  bool Parse(int argc, char** argv, int first);

  bool Has(const std::string& name) const;
  std::string Get(const std::string& name, const std::string& fallback = std::string()) const;
  double Double(const std::string& name, double fallback) const;
  int Int(const std::string& name, int fallback) const;
  glm::dvec3 Vec3(const std::string& name, const glm::dvec3& fallback) const;
  std::vector<int> IntList(const std::string& name, const std::string& fallback) const;
  std::vector<std::string> StringList(const std::string& name, const std::string& fallback) const;
  const std::vector<std::string>& Positional() const { return this->Arguments; }

  /// Refuse the options `names` together with `option` ("--sparse renders level 0 only").
  void Excludes(const std::string& option, const std::vector<std::string>& names, const std::string& why) const;

  /// Refuse `option` without `needed` ("--view-angle needs --camera-distance").
  void Requires(const std::string& option, const std::string& needed) const;

  /// Usage, description and the option table, as --help prints them.
  std::string Help() const;
  const std::string& Command() const { return this->Name; }

private:
  struct Option
  {
    std::string Name, Meta, Help;
    bool TakesValue;
  };
  std::string Name, Usage, Description, Trailer;
  std::vector<Option> Options;
  std::map<std::string, std::string> Values;
  std::vector<std::string> Arguments;
};

/// Number conversions that check the whole string; `what` names the option in the message.
double ToDouble(const std::string& s, const std::string& what);
int ToInt(const std::string& s, const std::string& what);
glm::dvec3 ToVec3(const std::string& s, const std::string& what);
} // namespace wsplatcli
#endif
