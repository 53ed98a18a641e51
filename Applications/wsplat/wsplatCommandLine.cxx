// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatCommandLine.h"

#include <vtksys/CommandLineArguments.hxx>

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace wsplatcli
{
void Fail(const std::string& message, int code)
{
  throw Failure{ message, code };
}

double Since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

bool EndsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void MakeDirs(const std::string& dir)
{
  std::string cur = !dir.empty() && dir[0] == '/' ? "/" : "";
  std::stringstream ss(dir);
  std::string part;
  while (std::getline(ss, part, '/'))
  {
    if (!part.empty())
    {
      cur += part + "/";
      mkdir(cur.c_str(), 0755);
    }
  }
  struct stat st;
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    Fail("cannot create output directory '" + dir + "'");
  }
}

double ToDouble(const std::string& s, const std::string& what)
{
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
  {
    Fail("invalid number for " + what + ": '" + s + "'", 2);
  }
  return v;
}

int ToInt(const std::string& s, const std::string& what)
{
  const double v = ToDouble(s, what);
  if (v != std::floor(v) || std::fabs(v) > 1e9)
  {
    Fail("invalid integer for " + what + ": '" + s + "'", 2);
  }
  return static_cast<int>(v);
}

glm::dvec3 ToVec3(const std::string& s, const std::string& what)
{
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
  {
    v.push_back(ToDouble(item, what));
  }
  if (v.size() != 3)
  {
    Fail(what + " needs three comma-separated numbers, got '" + s + "'", 2);
  }
  return glm::dvec3(v[0], v[1], v[2]);
}

CommandLine::CommandLine(std::string command, std::string usage, std::string description)
  : Name(std::move(command))
  , Usage(std::move(usage))
  , Description(std::move(description))
{
  this->Flag("--help", "this help");
}

CommandLine& CommandLine::Value(const std::string& name, const std::string& meta, const std::string& help)
{
  this->Options.push_back({ name, meta, help, true });
  return *this;
}

CommandLine& CommandLine::Flag(const std::string& name, const std::string& help)
{
  this->Options.push_back({ name, std::string(), help, false });
  return *this;
}

CommandLine& CommandLine::Epilog(const std::string& text)
{
  this->Trailer = text;
  return *this;
}

namespace
{
struct Store
{
  std::map<std::string, std::string>* Values;
};
int StoreValue(const char* argument, const char* value, void* data)
{
  (*static_cast<Store*>(data)->Values)[argument] = value ? value : "";
  return 1;
}
} // namespace

bool CommandLine::Parse(int argc, char** argv, int first)
{
  const std::string see = " (see 'wsplat " + this->Name + " --help')";
  // vtksys takes `--name value`; `--name=value` is split here, and values given to flags refused.
  std::vector<std::string> words{ "wsplat" };
  for (int i = first; i < argc; ++i)
  {
    std::string s = argv[i];
    const auto eq = s.find('=');
    if (s.compare(0, 2, "--") == 0 && eq != std::string::npos)
    {
      const std::string name = s.substr(0, eq);
      for (const Option& o : this->Options)
      {
        if (o.Name == name && !o.TakesValue)
        {
          Fail("wsplat " + this->Name + ": option '" + name + "' takes no value" + see, 2);
        }
      }
      words.push_back(name);
      words.push_back(s.substr(eq + 1));
      continue;
    }
    words.push_back(s);
  }
  // A value option at the end has no value; vtksys would only say that parsing failed.
  for (const Option& o : this->Options)
  {
    if (o.TakesValue && words.back() == o.Name)
    {
      Fail("wsplat " + this->Name + ": option '" + o.Name + "' needs a value" + see, 2);
    }
  }
  std::vector<char*> ptrs;
  for (std::string& w : words)
  {
    ptrs.push_back(&w[0]);
  }
  vtksys::CommandLineArguments args;
  args.Initialize(static_cast<int>(ptrs.size()), ptrs.data());
  args.StoreUnusedArguments(true);
  Store store{ &this->Values };
  for (const Option& o : this->Options)
  {
    args.AddCallback(o.Name.c_str(),
      o.TakesValue ? vtksys::CommandLineArguments::SPACE_ARGUMENT : vtksys::CommandLineArguments::NO_ARGUMENT,
      StoreValue, &store, o.Help.c_str());
  }
  if (!args.Parse())
  {
    Fail("wsplat " + this->Name + ": cannot parse the options" + see, 2);
  }
  int n = 0;
  char** rest = nullptr;
  args.GetUnusedArguments(&n, &rest);
  std::vector<std::string> unused(rest + 1, rest + n); // rest[0] is the program name
  args.DeleteRemainingArguments(n, &rest);
  if (this->Has("--help"))
  {
    std::cout << this->Help();
    return false;
  }
  for (const std::string& u : unused)
  {
    if (u.size() > 1 && u[0] == '-' && !(u.size() > 1 && (std::isdigit(static_cast<unsigned char>(u[1])) || u[1] == '.')))
    {
      Fail("wsplat " + this->Name + ": unknown option '" + u + "'" + see, 2);
    }
    this->Arguments.push_back(u);
  }
  return true;
}

bool CommandLine::Has(const std::string& name) const
{
  return this->Values.count(name) != 0;
}

std::string CommandLine::Get(const std::string& name, const std::string& fallback) const
{
  const auto it = this->Values.find(name);
  return it == this->Values.end() ? fallback : it->second;
}

double CommandLine::Double(const std::string& name, double fallback) const
{
  return this->Has(name) ? ToDouble(this->Get(name), name) : fallback;
}

int CommandLine::Int(const std::string& name, int fallback) const
{
  return this->Has(name) ? ToInt(this->Get(name), name) : fallback;
}

glm::dvec3 CommandLine::Vec3(const std::string& name, const glm::dvec3& fallback) const
{
  return this->Has(name) ? ToVec3(this->Get(name), name) : fallback;
}

std::vector<std::string> CommandLine::StringList(const std::string& name, const std::string& fallback) const
{
  std::vector<std::string> v;
  std::stringstream ss(this->Get(name, fallback));
  std::string item;
  while (std::getline(ss, item, ','))
  {
    v.push_back(item);
  }
  return v;
}

std::vector<int> CommandLine::IntList(const std::string& name, const std::string& fallback) const
{
  std::vector<int> v;
  for (const std::string& s : this->StringList(name, fallback))
  {
    v.push_back(ToInt(s, name));
  }
  return v;
}

void CommandLine::Requires(const std::string& option, const std::string& needed) const
{
  if (this->Has(option) && !this->Has(needed))
  {
    Fail("wsplat " + this->Name + ": " + option + " needs " + needed, 2);
  }
}

void CommandLine::Excludes(
  const std::string& option, const std::vector<std::string>& names, const std::string& why) const
{
  if (!this->Has(option))
  {
    return;
  }
  for (const std::string& n : names)
  {
    if (this->Has(n))
    {
      Fail("wsplat " + this->Name + ": " + option + " excludes " + n + " (" + why + ")", 2);
    }
  }
}

std::string CommandLine::Help() const
{
  std::ostringstream os;
  os << "Usage: " << this->Usage << "\n";
  if (!this->Description.empty())
  {
    os << "\n" << this->Description;
  }
  os << "\n";
  for (const Option& o : this->Options)
  {
    std::string head = "  " + o.Name + (o.TakesValue ? " " + o.Meta : std::string());
    // The help text may hold its own line breaks; continuation lines are indented to the column.
    std::stringstream lines(o.Help);
    std::string line;
    bool firstLine = true;
    while (std::getline(lines, line))
    {
      if (firstLine)
      {
        os << head << std::string(head.size() < 22 ? 22 - head.size() : 1, ' ') << line << "\n";
        firstLine = false;
      }
      else
      {
        os << std::string(22, ' ') << line << "\n";
      }
    }
  }
  if (!this->Trailer.empty())
  {
    os << "\n" << this->Trailer;
  }
  return os.str();
}
} // namespace wsplatcli
