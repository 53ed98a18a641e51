// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatCollective.h
 * @brief Agreement across the processes of a parallel render (a VTK bridge: vtkMultiProcessController).
 *
 * Collective wraps the controller of a parallel render: reductions of ints, doubles and vectors
 * over all processes, and All(ok), on which every process agrees whether a collective step
 * succeeded everywhere (so that no process is left waiting after another one failed). With no
 * controller, or a single process, every call is the identity. The mapper (and through it the
 * ParaView representation) and `wsplat render` under mpirun agree through it.
 *
 * Thread safety: collective calls; every process makes the same calls in the same order.
 */
#ifndef wsplatCollective_h
#define wsplatCollective_h

#include "vtkCommunicator.h"
#include "vtkMultiProcessController.h"

#include <vector>

namespace wsplat
{
struct Collective
{
  vtkMultiProcessController* C = nullptr;
  bool Active() const { return this->C && this->C->GetNumberOfProcesses() > 1; }
  int Min(int v) const { return this->Reduce(v, vtkCommunicator::MIN_OP); }
  int Max(int v) const { return this->Reduce(v, vtkCommunicator::MAX_OP); }
  double Max(double v) const { return this->Reduce(v, vtkCommunicator::MAX_OP); }
  /// v = the reduction of v over all processes, element by element.
  void Sum(std::vector<double>& v) const { this->Reduce(v, vtkCommunicator::SUM_OP); }
  void Min(std::vector<double>& v) const { this->Reduce(v, vtkCommunicator::MIN_OP); }
  void Max(std::vector<double>& v) const { this->Reduce(v, vtkCommunicator::MAX_OP); }
  /// All processes agree; false everywhere when one of them failed.
  bool All(bool ok) const { return this->Min(ok ? 1 : 0) != 0; }

private:
  template <class T>
  T Reduce(T v, int op) const
  {
    T r = v;
    if (this->Active())
      this->C->AllReduce(&v, &r, 1, op);
    return r;
  }
  void Reduce(std::vector<double>& v, int op) const
  {
    if (this->Active() && !v.empty())
    {
      std::vector<double> r(v.size());
      this->C->AllReduce(v.data(), r.data(), static_cast<vtkIdType>(v.size()), op);
      v.swap(r);
    }
  }
};
} // namespace wsplat

#endif
