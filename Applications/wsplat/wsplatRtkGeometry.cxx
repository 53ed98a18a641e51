// SPDX-License-Identifier: BSD-3-Clause
// `wsplat render INPUT --rtk-geometry FILE.xml`: the projections of an RTK
// ThreeDCircularProjectionGeometry file as poses with a "projection_matrix" each. The parameters
// are read as RTK writes them (a value stored once before the first <Projection> holds for every
// projection; one inside a <Projection> for that one), the matrix follows RTK's formula
// (wsplat::RtkProjectionMatrix), and a <Matrix> in the file must agree with it, as RTK's reader
// checks. The detector is the request's --size W,H and --pixel du,dv, its centre at the
// detector's physical origin (0, 0), as RTK's applications centre a projection stack by default.
#include "wsplatRender.h"

#include "vtkNew.h"
#include "vtkXMLDataElement.h"
#include "vtkXMLDataParser.h"

#include "wsplatDeviceGeometry.h"

#include <sys/stat.h>

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace wsplatcli
{
namespace
{
const char* const Parameters[] = { "SourceToIsocenterDistance", "SourceToDetectorDistance", "GantryAngle",
  "OutOfPlaneAngle", "InPlaneAngle", "SourceOffsetX", "SourceOffsetY", "ProjectionOffsetX", "ProjectionOffsetY",
  "RadiusCylindricalDetector" };

bool IsParameter(const std::string& name)
{
  for (const char* p : Parameters)
    if (name == p)
      return true;
  return false;
}

/// The numbers of an element's text ("1000", or a matrix's 12 numbers).
std::vector<double> NumbersOf(vtkXMLDataElement* e, const std::string& file)
{
  const char* text = e->GetCharacterData();
  std::istringstream in(text ? text : "");
  std::vector<double> v;
  std::string word;
  while (in >> word)
  {
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(x))
    {
      Fail("'" + file + "': <" + e->GetName() + "> holds '" + word + "', not a finite number");
    }
    v.push_back(x);
  }
  return v;
}

double ScalarOf(vtkXMLDataElement* e, const std::string& file)
{
  const std::vector<double> v = NumbersOf(e, file);
  if (v.size() != 1)
  {
    Fail("'" + file + "': <" + e->GetName() + "> must hold one number");
  }
  return v[0];
}

wsplat::RtkProjection ProjectionOf(const std::map<std::string, double>& p)
{
  wsplat::RtkProjection r;
  auto get = [&](const char* k, double fallback) {
    const auto it = p.find(k);
    return it == p.end() ? fallback : it->second;
  };
  r.SourceToIsocenter = get("SourceToIsocenterDistance", 0);
  r.SourceToDetector = get("SourceToDetectorDistance", 0);
  r.GantryAngle = get("GantryAngle", 0);
  r.OutOfPlaneAngle = get("OutOfPlaneAngle", 0);
  r.InPlaneAngle = get("InPlaneAngle", 0);
  r.SourceOffsetX = get("SourceOffsetX", 0);
  r.SourceOffsetY = get("SourceOffsetY", 0);
  r.ProjectionOffsetX = get("ProjectionOffsetX", 0);
  r.ProjectionOffsetY = get("ProjectionOffsetY", 0);
  return r;
}
} // namespace

Json::Value RtkGeometryPoses(const RenderRequest& q)
{
  const std::string& file = q.RtkGeometry;
  struct stat st;
  if (stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
  {
    Fail("'" + file + "': cannot read the RTK geometry file (--rtk-geometry)");
  }
  if (st.st_size > (std::int64_t(1) << 28))
  {
    Fail("'" + file + "': " + std::to_string(st.st_size) + " bytes is too large for an RTK geometry file");
  }
  vtkNew<vtkXMLDataParser> parser;
  vtkNew<ErrorObserver> errors;
  parser->AddObserver(vtkCommand::ErrorEvent, errors);
  parser->SetFileName(file.c_str());
  if (!parser->Parse() || errors->Failed || !parser->GetRootElement())
  {
    Fail("'" + file + "': not an XML file" + (errors->Failed ? ": " + errors->Message : std::string()));
  }
  vtkXMLDataElement* root = parser->GetRootElement();
  if (std::string(root->GetName()) != "RTKThreeDCircularGeometry")
  {
    Fail("'" + file + "': the root element is <" + root->GetName() + ">, not RTK's <RTKThreeDCircularGeometry>");
  }
  std::map<std::string, double> global;
  const double du = q.Pixel, dv = q.PixelV;
  const double originU = -0.5 * (q.Width - 1) * du, originV = -0.5 * (q.Height - 1) * dv;
  Json::Value poses(Json::arrayValue);
  for (int k = 0; k < root->GetNumberOfNestedElements(); ++k)
  {
    vtkXMLDataElement* e = root->GetNestedElement(k);
    const std::string name = e->GetName();
    if (IsParameter(name))
    {
      global[name] = ScalarOf(e, file);
      continue;
    }
    if (name != "Projection")
    {
      Fail("'" + file + "': unknown element <" + name + "> in <RTKThreeDCircularGeometry>");
    }
    std::map<std::string, double> p = global;
    std::vector<double> matrix;
    for (int m = 0; m < e->GetNumberOfNestedElements(); ++m)
    {
      vtkXMLDataElement* x = e->GetNestedElement(m);
      const std::string xn = x->GetName();
      if (IsParameter(xn))
        p[xn] = ScalarOf(x, file);
      else if (xn == "Matrix")
        matrix = NumbersOf(x, file);
      else
        Fail("'" + file + "': unknown element <" + xn + "> in <Projection> " + std::to_string(poses.size()));
    }
    const std::string where = "'" + file + "': projection " + std::to_string(poses.size());
    if (p.count("RadiusCylindricalDetector") && p["RadiusCylindricalDetector"] != 0)
    {
      Fail(where + ": cylindrical detectors (RadiusCylindricalDetector != 0) are not supported; flat panels only");
    }
    if (!(p["SourceToIsocenterDistance"] > 0))
    {
      Fail(where + ": SourceToIsocenterDistance must be positive");
    }
    wsplat::ProjectionMatrix physical;
    try
    {
      physical = wsplat::RtkProjectionMatrix(ProjectionOf(p));
    }
    catch (const std::invalid_argument& ex)
    {
      Fail(where + ": " + ex.what());
    }
    if (!matrix.empty())
    {
      // RTK's reader checks the stored matrix against the parameters; so does this one.
      double worst = 0, scale = 0;
      if (matrix.size() != 12)
      {
        Fail(where + ": <Matrix> must hold 12 numbers (3 x 4)");
      }
      for (int i = 0; i < 12; ++i)
      {
        worst = std::max(worst, std::fabs(matrix[i] - physical[i]));
        scale = std::max(scale, std::fabs(physical[i]));
      }
      if (worst > 1e-6 * scale)
      {
        Fail(where + ": its <Matrix> disagrees with its parameters (by " + std::to_string(worst) + ")");
      }
    }
    const wsplat::ProjectionMatrix pixels = wsplat::DetectorPixelMatrix(physical, originU, originV, du, dv);
    Json::Value pose(Json::objectValue);
    for (double m : pixels)
    {
      pose["projection_matrix"].append(m); // full precision: the pose is parsed again, not printed
    }
    poses.append(pose);
  }
  if (poses.empty())
  {
    Fail("'" + file + "': no <Projection> in the RTK geometry file");
  }
  return poses;
}
} // namespace wsplatcli
