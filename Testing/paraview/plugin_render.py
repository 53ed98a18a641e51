# pvbatch script of ParaView.plugin (run by test_plugin.sh): loads the plugin, reads a .vdb with
# OpenVDBReader, runs SplineWaveletPyramid, shows the volume as "Wavelet Splat X-ray" with a
# parallel camera on a black background, and writes the screenshot, the reader's output and the
# camera (for `wsplat render` of the same view).
# usage: pvbatch plugin_render.py PLUGIN.so INPUT.vdb OUTDIR SPARSE.vdb
import json, os, sys

from paraview.simple import *
from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from xray_view import xray_view

plugin, vdb, out, sparse_vdb = sys.argv[1:5]
LoadPlugin(plugin, remote=False, ns=globals())
reader = OpenVDBReader(FileName=vdb)
reader.UpdatePipeline()
SaveData(os.path.join(out, "reader.vti"), proxy=reader)
sparse = OpenVDBSparseReader(FileName=sparse_vdb)
sparse.UpdatePipeline()
sparse_info = sparse.GetDataInformation()
b = sparse_info.GetBounds()
box_points = (b[1] - b[0] + 1) * (b[3] - b[2] + 1) * (b[5] - b[4] + 1)
pyramid = SplineWaveletPyramid(Input=reader)
pyramid.NumberOfLevels = 2
pyramid.UpdatePipeline()
levels = pyramid.GetDataInformation().GetNumberOfPoints()

size = 200
view, display, types = xray_view(reader, size)
view.CameraParallelProjection = 1
view.ResetCamera()
Render(view)
SaveScreenshot(os.path.join(out, "paraview.png"), view, ImageResolution=[size, size])


def grab():
    g = vtkWindowToImageFilter()
    g.SetInput(view.GetRenderWindow())
    g.ReadFrontBufferOff()
    g.ShouldRerenderOff()
    g.Update()
    a = g.GetOutput().GetPointData().GetScalars()
    return [a.GetValue(i) for i in range(a.GetNumberOfValues())]


# ParaView's interactive render (what camera dragging does) draws the interactive level, a still
# render the requested level again.
display.SplatInteractiveLevel = 2
Render(view)
still = grab()
view.InteractiveRender()
moving = grab()
Render(view)
again = grab()
interactive_diff = max(abs(a - b) for a, b in zip(still, moving))
still_diff = max(abs(a - b) for a, b in zip(still, again))
camera = view.GetActiveCamera()
json.dump({"direction": camera.GetDirectionOfProjection(), "up": camera.GetViewUp(),
           "focal_point": camera.GetFocalPoint(), "parallel_scale": camera.GetParallelScale(), "size": size,
           "representations": [str(x) for x in types], "representation": str(display.Representation).strip("\x27"),
           "pyramid_points": levels, "sparse_points": sparse_info.GetNumberOfPoints(),
           "sparse_type": sparse_info.GetDataSetTypeAsString(), "box_points": box_points,
           "interactive_diff": interactive_diff, "still_diff": still_diff}, open(os.path.join(out, "paraview.json"), "w"))
# A perspective camera (ParaView's default): the cone beam of the same view, for `wsplat render
# --camera-distance`.
display.SplatInteractiveLevel = -1
view.CameraParallelProjection = 0
view.ResetCamera()
Render(view)
SaveScreenshot(os.path.join(out, "paraview_perspective.png"), view, ImageResolution=[size, size])
camera = view.GetActiveCamera()
json.dump({"direction": camera.GetDirectionOfProjection(), "up": camera.GetViewUp(),
           "focal_point": camera.GetFocalPoint(), "position": camera.GetPosition(),
           "view_angle": camera.GetViewAngle(), "size": size}, open(os.path.join(out, "perspective.json"), "w"))
# A file that is not OpenVDB: errors in ParaView's output, no crash (pvbatch would exit non-zero).
bad = os.path.join(out, "bad.vdb")
open(bad, "w").write("not a vdb\n")
broken = OpenVDBReader(FileName=bad)
broken.UpdatePipeline()
SplineWaveletPyramid(Input=broken).UpdatePipeline()
print("wrote", out)
