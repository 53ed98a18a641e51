// SPDX-License-Identifier: BSD-3-Clause
// waveletsplat._unlocked: vtkAlgorithm::Update() with the GIL released (issue 27).
//
// VTK 9.1's Python wrapping holds the GIL for the whole of every wrapped call, so an X-ray
// computed in one Python thread stops every other one. update(algorithm) runs the same Update()
// with the GIL released: other Python threads run meanwhile, and the work itself still runs on
// vtkSMPTools threads. VTK's Python observers (vtkPythonCommand) take the GIL back for their
// callbacks, so error and progress observers keep working.
//
// Thread safety: one algorithm must not be updated or changed from two threads at once (give
// every thread its own waveletsplat.Pyramid).
#include "vtkPython.h" // Python.h, as VTK's wrapping includes it
#include "vtkAlgorithm.h"
#include "vtkPythonUtil.h"

namespace
{
PyObject* Update(PyObject*, PyObject* args)
{
  PyObject* object = nullptr;
  if (!PyArg_ParseTuple(args, "O:update", &object))
  {
    return nullptr;
  }
  // Sets a TypeError unless object wraps a vtkAlgorithm.
  vtkObjectBase* base = vtkPythonUtil::GetPointerFromObject(object, "vtkAlgorithm");
  vtkAlgorithm* algorithm = vtkAlgorithm::SafeDownCast(static_cast<vtkObject*>(base));
  if (!algorithm)
  {
    return nullptr;
  }
  Py_INCREF(object); // the algorithm stays alive while the GIL is released
  Py_BEGIN_ALLOW_THREADS
  algorithm->Update();
  Py_END_ALLOW_THREADS
  Py_DECREF(object);
  Py_RETURN_NONE;
}

PyMethodDef Methods[] = {
  { "update", Update, METH_VARARGS,
    "update(algorithm): algorithm.Update() with the GIL released (other Python threads run meanwhile)." },
  { nullptr, nullptr, 0, nullptr },
};

PyModuleDef Module = {
  PyModuleDef_HEAD_INIT,
  "_unlocked",
  "vtkAlgorithm::Update() with the GIL released (VTK 9.1's wrapping holds it in every call).",
  -1,
  Methods,
  nullptr,
  nullptr,
  nullptr,
  nullptr,
};
} // namespace

PyMODINIT_FUNC PyInit__unlocked()
{
  return PyModule_Create(&Module);
}
