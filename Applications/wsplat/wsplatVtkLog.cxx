// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatVtkLog.h"

#include "vtkLogger.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"

#include <mutex>
#include <cstring>

namespace wsplatcli
{
namespace vtklog
{
namespace
{
struct Message
{
  bool Problem; // error or warning
  std::string Text;
};
std::mutex Lock;
std::vector<Message>& Messages()
{
  static std::vector<Message> m;
  return m;
}

void Add(bool problem, const char* text)
{
  std::lock_guard<std::mutex> g(Lock);
  Messages().push_back({ problem, text ? text : "" });
}

class CollectingWindow : public vtkOutputWindow
{
public:
  static CollectingWindow* New();
  vtkTypeMacro(CollectingWindow, vtkOutputWindow);
  void DisplayText(const char* t) override { Add(false, t); }
  void DisplayErrorText(const char* t) override { Add(true, t); }
  void DisplayWarningText(const char* t) override { Add(true, t); }
  void DisplayGenericWarningText(const char* t) override { Add(true, t); }
  void DisplayDebugText(const char* t) override { Add(false, t); }
};
vtkStandardNewMacro(CollectingWindow);
} // namespace

void Install()
{
  static bool done = false;
  if (done)
  {
    return;
  }
  done = true;
  vtkNew<CollectingWindow> w;
  vtkOutputWindow::SetInstance(w);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

std::string Clean(const std::string& text)
{
  // "ERROR: In /path/file.cxx, line 12\nvtkClass (0x55...): message\n\n" -> "message"
  std::string t = text;
  for (const char* head : { "ERROR: In ", "Warning: In ", "Generic Warning: In " })
  {
    if (t.compare(0, std::strlen(head), head) == 0)
    {
      const auto eol = t.find('\n');
      t = eol == std::string::npos ? std::string() : t.substr(eol + 1);
      break;
    }
  }
  const auto open = t.find(" (0x");
  const auto close = t.find("): ");
  if (t.compare(0, 3, "vtk") == 0 && open != std::string::npos && close != std::string::npos && open < close &&
    close < 120 && t.find(' ') == open)
  {
    t = t.substr(close + 3);
  }
  if (t.size() > 400)
  {
    t = t.substr(0, 400) + "...";
  }
  for (char& c : t)
  {
    if (c == '\n' || c == '\r' || c == '\t' || static_cast<unsigned char>(c) < 32)
    {
      c = ' ';
    }
  }
  const auto e = t.find_last_not_of(' ');
  return e == std::string::npos ? std::string() : t.substr(0, e + 1);
}

std::size_t Count()
{
  std::lock_guard<std::mutex> g(Lock);
  return Messages().size();
}

std::string FirstProblemSince(std::size_t mark)
{
  std::lock_guard<std::mutex> g(Lock);
  const std::vector<Message>& m = Messages();
  for (std::size_t i = mark; i < m.size(); ++i)
  {
    if (!m[i].Problem)
    {
      continue;
    }
    return Clean(m[i].Text);
  }
  return std::string();
}

void Dump(std::FILE* out)
{
  std::lock_guard<std::mutex> g(Lock);
  for (const Message& m : Messages())
  {
    std::fputs(m.Text.c_str(), out);
    if (!m.Text.empty() && m.Text.back() != '\n')
    {
      std::fputc('\n', out);
    }
  }
}
} // namespace vtklog
} // namespace wsplatcli
