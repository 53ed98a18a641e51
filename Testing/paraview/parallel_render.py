# pvbatch script of ParaView.parallel (run by test_parallel.sh under mpirun -np K): shows one
# volume (.nii/.nii.gz through the plugin's NIfTI Image Reader, .vti through ParaView's XML reader,
# *_sparse.vdb through OpenVDBSparseReader, other .vdb through OpenVDBReader) as
# "Wavelet Splat X-ray" with a parallel camera, and writes for a still render and for an
# interactive one (view.InteractiveRender, level 2) the screenshot OUT_still.png / OUT_moving.png,
# the float X-ray OUT_still.vti / OUT_moving.vti (SplatProjectionFileName, from rank 0) and the
# levels and times in OUT.json; OUT_reduced.png is the interactive render at ParaView's default
# image reduction.
# usage: pvbatch parallel_render.py PLUGIN.so INPUT OUT
#    or: python3 parallel_render.py PLUGIN.so INPUT OUT PORT (a client of pvserver on localhost:PORT)
import json, os, sys, time

from paraview.simple import *
from paraview import servermanager
from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
from vtkmodules.vtkIOImage import vtkPNGWriter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from xray_view import xray_view

plugin, path, out = sys.argv[1:4]
if len(sys.argv) > 4:
    Connect("localhost", int(sys.argv[4]))
    LoadPlugin(plugin, remote=True, ns=globals())
LoadPlugin(plugin, remote=False, ns=globals())
ranks = servermanager.ActiveConnection.GetNumberOfDataPartitions()
start = time.time()
if path.endswith((".nii", ".nii.gz")):
    reader = NIfTIImageReader(FileName=path)
elif path.endswith(".vti"):
    reader = XMLImageDataReader(FileName=[path])
elif path.endswith("_sparse.vdb"):
    reader = OpenVDBSparseReader(FileName=path)
else:
    reader = OpenVDBReader(FileName=path)
# The pyramid filter in parallel: piece 0 holds the whole pyramid, the other pieces are empty.
pyramid_points = -1
if not path.endswith("_sparse.vdb"):
    pyramid = SplineWaveletPyramid(Input=reader)
    pyramid.NumberOfLevels = 2
    pyramid.UpdatePipeline()
    pyramid_points = pyramid.GetDataInformation().GetNumberOfPoints()
    Delete(pyramid)
size = 200
view, display, _ = xray_view(reader, size)
display.SplatInteractiveLevel = 2
view.CameraParallelProjection = 1
view.ResetCamera()
view.CameraPosition = [view.CameraFocalPoint[0] + 3, view.CameraFocalPoint[1] - 2, view.CameraFocalPoint[2] + 4]
view.ResetCamera()


def grab(name):
    # The composited frame as the user sees it (after IceT), without rendering again.
    g = vtkWindowToImageFilter()
    g.SetInput(view.GetRenderWindow())
    g.ReadFrontBufferOff()
    g.ShouldRerenderOff()
    g.Update()
    w = vtkPNGWriter()
    w.SetInputConnection(g.GetOutputPort())
    w.SetFileName(out + "_" + name + ".png")
    w.Write()


camera = view.GetActiveCamera()
info = {"ranks": ranks, "pyramid_points": pyramid_points, "focal_point": camera.GetFocalPoint(), "position": camera.GetPosition(),
        "view_up": camera.GetViewUp(), "parallel_scale": camera.GetParallelScale()}
display.SplatProjectionFileName = out + "_still.vti"
Render(view)
info["still_seconds"] = time.time() - start
display.UpdatePropertyInformation()
info["still_level"] = display.GetPropertyValue("SplatLastLevel")
grab("still")
# ParaView's default interactive image reduction (2 with several ranks; none with one): IceT
# renders a quarter of the window under its own projection, the mapper must place the image there.
view.InteractiveRender()
grab("reduced")
view.ImageReductionFactor = 1
display.SplatProjectionFileName = out + "_moving.vti"
t = time.time()
view.InteractiveRender()
info["moving_seconds"] = time.time() - t
display.UpdatePropertyInformation()
info["moving_level"] = display.GetPropertyValue("SplatLastLevel")
info["moving_interactive"] = display.GetPropertyValue("SplatLastInteractive")
grab("moving")
json.dump(info, open(out + ".json", "w"))
print("ranks %d: still level %d in %.2f s, interactive level %d in %.2f s" % (
    ranks, info["still_level"], info["still_seconds"], info["moving_level"], info["moving_seconds"]))
