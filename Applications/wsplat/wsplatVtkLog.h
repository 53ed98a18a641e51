// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatVtkLog.h
 * @brief VTK's own messages (errors, warnings, text of vtkOutputWindow and vtkLogger) kept out of
 * the terminal: collected, so that the CLI prints its one line `wsplat: error: FILE: what` first
 * and VTK's log below it only with --verbose, and so that a reader's error or warning becomes a
 * failure that names the file.
 *
 * Thread safety: Install once from the main thread; messages from any thread are collected
 * under a lock.
 */
#ifndef wsplatVtkLog_h
#define wsplatVtkLog_h

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace wsplatcli
{
namespace vtklog
{
/// Route VTK's output window and vtkLogger's stderr into the collection (idempotent).
void Install();
/// Number of messages collected so far (a mark for ErrorsSince).
std::size_t Count();
/// The first error or warning collected after `mark`, without VTK's "In FILE, line N" and
/// "vtkClass (0x...): " prefixes, on one line; empty when there is none.
std::string FirstProblemSince(std::size_t mark);
/// A VTK message on one line, without its "In FILE, line N" and "vtkClass (0x...): " prefixes.
std::string Clean(const std::string& text);
/// Every message collected, as VTK would have printed it.
void Dump(std::FILE* out);
} // namespace vtklog
} // namespace wsplatcli
#endif
