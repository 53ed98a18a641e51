"""The pvbatch tests' view: a square render view on black, `source` shown as "Wavelet Splat X-ray"
coloured by its first point array with the Grayscale preset (ParaView hides a volume that is not
coloured by an array). Returns (view, display, available representation types)."""
from paraview.simple import ColorBy, CreateRenderView, GetColorTransferFunction, Show


def xray_view(source, size):
    view = CreateRenderView()
    view.ViewSize = [size, size]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0, 0, 0]
    display = Show(source, view)
    types = [str(x) for x in display.GetProperty("Representation").Available]
    display.SetRepresentationType("Wavelet Splat X-ray")
    array = source.PointData.keys()[0]
    ColorBy(display, ("POINTS", array))
    GetColorTransferFunction(array).ApplyPreset("Grayscale", True)
    return view, display, types
