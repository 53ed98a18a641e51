// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatJson.h
 * @brief JSON output of the wsplat CLI through VTK's jsoncpp (vtk_jsoncpp.h), so that every
 * string (file names with quotes, backslashes, non-ASCII) is escaped and every document parses.
 */
#ifndef wsplatJson_h
#define wsplatJson_h

#include <vtk_jsoncpp.h>

#include <cmath>
#include <memory>
#include <ostream>

namespace wsplatcli
{
/// A JSON number; NaN and infinities, which JSON cannot hold, become null.
inline Json::Value JsonNumber(double v)
{
  return std::isfinite(v) ? Json::Value(v) : Json::Value();
}

/// One JSON document on one line (numbers with 10 significant digits), then a newline.
inline void PrintJson(std::ostream& os, const Json::Value& v)
{
  Json::StreamWriterBuilder b;
  b["indentation"] = "";
  b["precision"] = 10;
  b["emitUTF8"] = true;
  std::unique_ptr<Json::StreamWriter> w(b.newStreamWriter());
  w->write(v, &os);
  os << "\n";
}
} // namespace wsplatcli
#endif
