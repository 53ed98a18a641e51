"""ParaView example: a NIfTI volume and an OpenVDB grid side by side as X-rays, through the
WaveletSplat plugin ("Wavelet Splat X-ray" representation), in two parallel-projection views.

    PYTHONPATH=build/paraview/python/usr/lib/python3/dist-packages \\
      xvfb-run -a pvbatch Examples/ParaView/xray_nifti_and_vdb.py \\
      build/paraview/lib/paraview-5.11/plugins/WaveletSplatPlugin/WaveletSplatPlugin.so \\
      Testing/Data/mni152_t1_1mm.nii.gz cloud.vdb xrays.png

The NIfTI file goes through the plugin's NIfTIImageReader (VTK's vtkNIFTIImageReader: .nii and
.nii.gz, parallel-safe). In the ParaView GUI: Tools > Manage
Plugins > Load New... (or PV_PLUGIN_PATH), open the files,
and pick "Wavelet Splat X-ray" in the representation menu. (`build/bin/MakeTestVDB cloud.vdb`
writes a .vdb.)
"""
import sys

from paraview.simple import *

plugin, nifti, vdb, out = sys.argv[1:5]
LoadPlugin(plugin, remote=False, ns=globals())

layout = CreateLayout("X-rays")
views = []
for path in (nifti, vdb):
    if path.endswith(".vdb"):
        source = OpenVDBReader(FileName=path)
    elif path.endswith((".nii", ".nii.gz")):
        source = NIfTIImageReader(FileName=path)
    else:
        source = OpenDataFile(path)
    view = CreateRenderView()
    AssignViewToLayout(view=view, layout=layout)
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0, 0, 0]
    display = Show(source, view)
    display.SetRepresentationType("Wavelet Splat X-ray")
    array = source.PointData.keys()[0]
    ColorBy(display, ("POINTS", array))
    GetColorTransferFunction(array).ApplyPreset("Grayscale", True)
    # Still renders: the cheapest level and grid step within 1e-3; while dragging: within 1e-2.
    display.SplatErrorBudget = 1e-3
    display.SplatInteractiveErrorBudget = 1e-2
    view.CameraParallelProjection = 1
    view.ResetCamera()
    views.append(view)
SaveScreenshot(out, layout, ImageResolution=[1000, 500])
print("wrote", out)
