"""ParaView GUI script (paraview --script=...): the MNI template (uncompressed .nii, ParaView's
NIfTI reader plugin) as a Wavelet Splat X-ray. scripts/paraview_gui_screenshot.sh captures the
GUI under Xvfb (docs/paraview_gui.png)."""
import glob, os

from paraview.simple import *

top = os.environ.get("WSPLAT_SOURCE_DIR", ".")
build = os.environ.get("WSPLAT_BUILD_DIR", os.path.join(top, "build"))
LoadPlugin(glob.glob(os.path.join(build, "paraview/lib/paraview-*/plugins/WaveletSplatPlugin/WaveletSplatPlugin.so"))[0],
           remote=False, ns=globals())
for c in glob.glob("/usr/lib/*/paraview-*/plugins/AnalyzeNIfTIReaderWriter/AnalyzeNIfTIReaderWriter.so"):
    LoadPlugin(c, remote=False, ns=globals())
source = NIfTIVolumereader(FileName=os.environ["WSPLAT_NII"])
RenameSource("mni152_t1_1mm.nii", source)
view = GetActiveViewOrCreate("RenderView")
display = Show(source, view)
display.SetRepresentationType("Wavelet Splat X-ray")
ColorBy(display, ("POINTS", "NIfTIImage"))
GetColorTransferFunction("NIfTIImage").ApplyPreset("Grayscale", True)
display.SplatErrorBudget = 1e-3
view.CameraPosition = [98, -400, 94]
view.CameraFocalPoint = [98, 116, 94]
view.CameraViewUp = [0, 0, 1]
view.CameraParallelProjection = 1
view.ResetCamera()
Render()
