// SPDX-License-Identifier: BSD-3-Clause
// Helpers of the VTK-level tests: an observer that collects the error messages of an algorithm
// (and of its executive), so that a test can check that bad input got a clear error.
#ifndef wsplatTestVTK_h
#define wsplatTestVTK_h

#include "vtkCommand.h"

#include <string>

namespace wsplat
{
namespace test
{
class ErrorCounter : public vtkCommand
{
public:
  static ErrorCounter* New() { return new ErrorCounter; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    ++this->Count;
    this->Text += data ? static_cast<const char*>(data) : "";
  }
  int Count = 0;
  std::string Text; ///< all messages, concatenated
};
} // namespace test
} // namespace wsplat
#endif
