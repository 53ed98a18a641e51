// SPDX-License-Identifier: BSD-3-Clause
// The wsplat subcommands (each parses argv[2..] and returns the exit code; Failure on errors).
#ifndef wsplatCommands_h
#define wsplatCommands_h

namespace wsplatcli
{
int CmdPyramid(int argc, char** argv);
int CmdRender(int argc, char** argv);
int CmdTable1(int argc, char** argv);
int CmdDemo(int argc, char** argv);
int CmdStress(int argc, char** argv);
int CmdBench(int argc, char** argv);
int CmdView(int argc, char** argv);
int CmdFigure2(int argc, char** argv);
} // namespace wsplatcli
#endif
