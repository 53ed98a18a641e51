// SPDX-License-Identifier: BSD-3-Clause
// wsplat: the command-line front door of WaveletSplat.
//
//   wsplat demo     [--output DIR]                       built-in phantom, levels 0..4, images + table
//   wsplat pyramid  INPUT --levels J [--degree n] [--double] --output DIR
//   wsplat render   INPUT [view, level, grid options] --output OUT.vti|OUT.png [--json]
//   wsplat table1   [--alpha A --beta B] [--json]
//   wsplat view     INPUT                                 interactive window
//   wsplat figure2 | stress | bench
//
// Every subcommand has --help (generated from the options it parses, wsplatCommandLine.h).
// Errors go to stderr with a non-zero exit status: 2 for usage, 1 for everything else.
#include "wsplatCommandLine.h"
#include "wsplatCommands.h"
#include "wsplatVtkLog.h"

#include <cstring>

#include <exception>
#include <iostream>
#include <string>

#ifndef WSPLAT_VERSION
#define WSPLAT_VERSION "0.1.0"
#endif

namespace
{
const char* MainHelp = R"(wsplat - progressive, error-controlled X-ray volume rendering with wavelet splats

Usage: wsplat <command> [options]

Commands:
  demo      render the built-in phantom at several levels; write images and a time/error table
  pyramid   build the spline wavelet pyramid of a volume and write its levels as .vti files
  render    render the X-ray (line integrals) of a volume from one view
  table1    the paper's Table 1: relative error of least-squares splats per grid degree and step
  figure2   the paper's Figure 2: error against the grid step per grid degree, as a PNG plot
  view      interactive viewer (coarse while dragging, refined when still)
  stress    numerical stress sweep: worst relative error per case class
  bench     run time against error: this mapper beside vtkImageReslice SUM and the GPU mapper

Options:
  --help     this help (also 'wsplat <command> --help')
  --version  print the version
  --verbose  (any command) print VTK's own messages too, after wsplat's error line

INPUT is a .vti, .mha/.mhd, .nii/.nii.gz, .nrrd, .vdb file, a DICOM directory, or a built-in
phantom: phantom:blobs[:M] (Gaussian blobs with closed-form X-ray), phantom:ellipsoid[:M],
         phantom:sparse[:M] (40 small blobs in air), phantom:blob[:M] (one small blob in air) or
         phantom:noise[:M] (smooth noise filling the box).
)";
} // namespace

int main(int argc, char** argv)
{
  using namespace wsplatcli;
  // VTK's messages are collected; a failure prints its one line first and them only with --verbose.
  vtklog::Install();
  bool verbose = false;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--verbose") == 0)
    {
      verbose = true;
      std::copy(argv + i + 1, argv + argc, argv + i);
      --argc;
      --i;
    }
  }
  struct DumpWhenVerbose
  {
    bool On;
    ~DumpWhenVerbose()
    {
      if (this->On)
      {
        vtklog::Dump(stderr);
      }
    }
  } dump{ verbose };
  if (argc < 2)
  {
    std::cerr << MainHelp;
    return 2;
  }
  const std::string cmd = argv[1];
  const struct
  {
    const char* Name;
    int (*Run)(int, char**);
  } commands[] = { { "demo", CmdDemo }, { "pyramid", CmdPyramid }, { "render", CmdRender }, { "table1", CmdTable1 },
    { "view", CmdView }, { "figure2", CmdFigure2 }, { "stress", CmdStress }, { "bench", CmdBench } };
  try
  {
    if (cmd == "--help" || cmd == "-h" || cmd == "help")
    {
      std::cout << MainHelp;
      return 0;
    }
    if (cmd == "--version")
    {
      std::cout << "wsplat " << WSPLAT_VERSION << "\n";
      return 0;
    }
    for (const auto& c : commands)
    {
      if (cmd == c.Name)
      {
        return c.Run(argc, argv);
      }
    }
    std::cerr << "wsplat: unknown command '" << cmd << "' (see 'wsplat --help')\n";
    return 2;
  }
  catch (const Failure& f)
  {
    if (!f.Message.empty()) // empty: already reported (every MPI rank prints its own line)
    {
      std::cerr << "wsplat: error: " << f.Message << "\n";
    }
    return f.Code;
  }
  catch (const std::exception& e)
  {
    std::cerr << "wsplat: error: " << e.what() << "\n";
    return 1;
  }
}
